"""Work-precision of the integrators on three problems built on the seed's 6-DOF arm (Table 8.2),
1 s of the ch. 8 motion (PD control with gravity compensation and velocity feed-forward, every
joint 0.5 rad in 1 s on the 2nd-degree curve), small-deformation model:

  seed_arm        the arm as published;
  stiff_x100      every stiffness (K_t, K_r) x 100, the damping unchanged (modes 10x faster and
                  10x less damped: the lightly damped structural stiffness of a stiffer robot);
  hertz_backlash  a backlash of 5e-5 rad on every joint with the Hertz tooth-contact law (the
                  contacts open and close during the motion).

Error = max over 1 ms outputs of |tool position - reference| (m), the reference computed by CVODE
at rtol 1e-11 (atol 1e-15). Every method is swept: CVODE (BDF up to order 5, and capped at order
2), ARKODE's explicit Dormand-Prince 5(4) (erk), its L-stable ESDIRK 4(3) (dirk; with rtol, and
with the accuracy stated as a tool-position tolerance of 10 rtol m), method "auto" over the same
tolerances, and fixed-step RK4 at the largest steps that run (found
by bisection on the step: the best a user tuning RK4 by hand can do). Wall times are the
integrator's own (no Python in the loop), best of 5 runs (3 above 50 ms, 1 above 0.5 s). Targets: on every problem the fastest
adaptive or auto run reaching 1e-6 m is >= 2x faster than the fastest RK4 reaching it, and auto
is within 1.3x of the best method. NumPy's BLAS is held to one thread.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before NumPy loads its BLAS
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import flexdyn  # noqa: E402
from flexdyn.experiments import _common as C  # noqa: E402
from flexdyn.experiments.seed_ch8 import Q0, DQ, T_MOVE  # noqa: E402

TARGET_ERROR = 1e-6  # m
PROBLEMS = ("seed_arm", "stiff_x100", "hertz_backlash")
HERTZ_GAP = 5e-5  # rad

# the adaptive families: (label, options) -> swept over RTOLS, atol = 1e-4 rtol (positions)
FAMILIES = [
    ("auto", dict(method="auto")),
    ("auto tool_tolerance", dict(method="auto")),
    ("cvode", dict(method="cvode")),
    ("cvode order<=2", dict(method="cvode", max_order=2)),
    ("erk DP5(4)", dict(method="erk", table="DORMAND_PRINCE_7_4_5")),
    ("dirk ESDIRK4(3)", dict(method="dirk", table="ARK436L2SA_DIRK_6_3_4")),
    ("dirk tool_tolerance", dict(method="dirk")),
]
RTOLS = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 1e-6, 1e-7]
RTOLS_QUICK = [1e-3, 1e-5]


def problem(name):
    """The small-deformation model of problem `name` and its start state x0: the static deflection
    at Q0 (for the backlash problem, that of the arm without backlash: the Hertz law's contact
    stiffness vanishes at the gap's edge, where Newton's static solve cannot start)."""
    if name == "hertz_backlash":
        _, base = C.seed_arm("8.2")
        x0 = flexdyn.static_deflection(base, Q0).q
        cm, _ = C.seed_arm("8.2")
        params = {}
        for j in cm.compliant_joints:
            p = cm.params(j)
            k_r = float(p.K_r[2, 2])
            p.backlash = HERTZ_GAP
            p.backlash_law = "hertz"
            # the Hertz law's incremental stiffness at a penetration of one gap equals the spring's
            p.hertz_stiffness = k_r / (1.5 * np.sqrt(HERTZ_GAP))
            p.hunt_crossley = p.hertz_stiffness * float(p.B_r[2, 2]) / k_r
            params[j] = p
        cm = flexdyn.CompliantModel(cm.rigid, params)
        return flexdyn.SmallDeformationModel(cm), x0
    cm, sm = C.seed_arm("8.2")
    if name == "stiff_x100":
        params = {}
        for j in cm.compliant_joints:
            p = cm.params(j)
            p.K_t = 100 * p.K_t
            p.K_r = 100 * p.K_r
            params[j] = p
        sm = flexdyn.SmallDeformationModel(flexdyn.CompliantModel(cm.rigid, params))
    return sm, flexdyn.static_deflection(sm, Q0).q


class Runner:
    """Runs one problem's simulations and measures their tool error against the reference."""

    def __init__(self, sm, x0, T):
        self.sm = sm
        self.t = np.linspace(0.0, T, int(round(T / 1e-3)) + 1)
        traj = flexdyn.PointToPointTrajectory(Q0, Q0 + DQ, T_MOVE, "second_degree")
        self.pd = flexdyn.PDController(sm, traj, gravity_compensation=True, velocity_feedforward=True)
        self.x0 = x0
        self.xd0 = np.zeros(sm.nx)
        ref = flexdyn.simulate(sm, self.x0, self.xd0, self.t, self.pd, method="cvode", rtol=1e-11, atol=1e-15)
        self.ref_tool = C.tool_poses(sm, ref.q)[0]
        self.ref_stats = ref.stats

    def run(self, label, family, kw, repeats=5):
        row = {"label": label, "family": family, **{k: v for k, v in kw.items()}}
        times, res = [], None
        for k in range(repeats):
            if k > 0 and times[0] > 0.5:  # a slow run is not a contender: once is enough
                break
            if k > 2 and times[0] > 0.05:  # three of the others
                break
            try:
                res = flexdyn.simulate(self.sm, self.x0, self.xd0, self.t, self.pd, **kw)
            except flexdyn.SimulationError as e:  # e.g. an explicit method beyond its stability limit
                row["failed"] = str(e)
                return row
            times.append(res.stats.wall_time)
        tool = C.tool_poses(self.sm, res.q)[0]
        err = float(np.linalg.norm(tool - self.ref_tool, axis=1).max())
        if not np.isfinite(err) or err > 1.0:
            row["failed"] = f"unstable (tool error {err:.3g} m)"
            return row
        row.update(error_m=err, wall_time_s=float(min(times)), steps=res.stats.steps,
                   rhs_evals=res.stats.rhs_evals, jacobian_evals=res.stats.jacobian_evals,
                   ran=res.stats.method, reason=res.stats.method_reason)
        return row


def rk4_search(runner, prog, h_hi, quick):
    """Fixed-step RK4 from h_hi down by factors of 1.5 until a run reaches TARGET_ERROR, then
    bisection (in log h) between the last failing and the first passing step."""
    rows, h, passed, failed = [], h_hi, None, None
    while h > h_hi / 200:
        row = runner.run(f"RK4 {1e3 * h:.3g} ms", "rk4", dict(method="rk4", step=h))
        rows.append(row)
        prog.step(row["label"])
        if row.get("error_m", np.inf) <= TARGET_ERROR:
            passed = h
            break
        failed = h
        h /= 1.5
    for _ in range(0 if (quick or passed is None or failed is None) else 3):
        mid = float(np.sqrt(passed * failed))
        row = runner.run(f"RK4 {1e3 * mid:.3g} ms", "rk4", dict(method="rk4", step=mid))
        rows.append(row)
        prog.step(row["label"])
        if row.get("error_m", np.inf) <= TARGET_ERROR:
            passed = mid
        else:
            failed = mid
    # and two smaller steps, for the curve
    for f in ((2, 4) if not quick else ()):
        if passed:
            row = runner.run(f"RK4 {1e3 * passed / f:.3g} ms", "rk4", dict(method="rk4", step=passed / f))
            rows.append(row)
            prog.step(row["label"])
    return rows, passed, failed


def fastest(rows, family=None):
    good = [r for r in rows if r.get("error_m", np.inf) <= TARGET_ERROR and (family is None or r["family"] == family)]
    return min(good, key=lambda r: r["wall_time_s"]) if good else None


def study(name, T, quick, prog):
    runner = Runner(*problem(name), T)
    prog.step(f"{name}: reference")
    rows = []
    for family, kw in FAMILIES:
        for rtol in (RTOLS_QUICK if quick else RTOLS):
            if family.endswith("tool_tolerance"):
                row = runner.run(f"{family} {10 * rtol:g} m", family, dict(kw, tool_tolerance=10 * rtol))
            else:
                row = runner.run(f"{family} rtol {rtol:g}", family, dict(kw, rtol=rtol, atol=1e-4 * rtol))
            rows.append(row)
            prog.step(f"{name}: {row['label']}")
    h_hi = 3e-3 if name != "stiff_x100" else 4e-4
    rk_rows, h_pass, h_fail = rk4_search(runner, prog, h_hi, quick)
    rows += rk_rows
    best_rk4 = fastest(rows, "rk4")
    adaptive = [r for r in rows if r["family"] != "rk4"]
    best = fastest(adaptive)
    best_auto = min([r for r in (fastest(rows, "auto"), fastest(rows, "auto tool_tolerance")) if r],
                    key=lambda r: r["wall_time_s"], default=None)
    out = {"problem": name, "runs": rows, "reference_steps": runner.ref_stats.steps,
           "rk4_largest_step_reaching_target_s": h_pass, "rk4_smallest_step_failing_s": h_fail,
           "fastest_rk4": best_rk4 and best_rk4["label"], "fastest_adaptive": best and best["label"],
           "fastest_auto": best_auto and best_auto["label"]}
    if best and best_rk4:
        out["speedup_vs_rk4"] = best_rk4["wall_time_s"] / best["wall_time_s"]
    if best_auto and best:
        out["auto_over_best"] = best_auto["wall_time_s"] / best["wall_time_s"]
    if best_auto and best_rk4:
        out["auto_speedup_vs_rk4"] = best_rk4["wall_time_s"] / best_auto["wall_time_s"]
    return out


def plot(results, out, written, T):
    plt = C.pyplot()
    fig, axes = plt.subplots(1, len(results), figsize=(6 * len(results), 5), squeeze=False)
    styles = {"auto": "k*-", "auto tool_tolerance": "k*:", "cvode": "o-", "cvode order<=2": "v-", "erk DP5(4)": "s-",
              "dirk ESDIRK4(3)": "^-", "dirk tool_tolerance": "D-", "rk4": "x--"}
    for ax, res in zip(axes[0], results):
        for family, style in styles.items():
            pts = sorted(((r["error_m"], r["wall_time_s"]) for r in res["runs"]
                          if r["family"] == family and "error_m" in r), key=lambda p: -p[0])
            if pts:
                ax.loglog([p[0] for p in pts], [1e3 * p[1] for p in pts], style, label=family, ms=5)
        ax.axvline(TARGET_ERROR, color="grey", ls=":", lw=1)
        ax.set(xlabel="max tool position error (m)", ylabel="wall time (ms)", title=res["problem"])
        ax.grid(alpha=0.3, which="both")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"Work-precision, seed arm (small-deformation model), {T:g} s of the ch. 8 motion")
    fig.tight_layout()
    C.save(fig, out, "work_precision.png", written)


def main():
    args, out = C.parse_args(__doc__, "out/work_precision")
    T = 0.3 if args.quick else 1.0
    problems = PROBLEMS[:1] if args.quick else PROBLEMS
    n_runs = len(FAMILIES) * len(RTOLS_QUICK if args.quick else RTOLS) + 12
    prog = C.Progress(len(problems) * (n_runs + 1), "work-precision")
    results = [study(name, T, args.quick, prog) for name in problems]
    prog.done()
    written = []
    plot(results, out, written, T)
    summary = {"model": "models/seed_elbow_6dof.urdf (Table 8.2), small-deformation mode",
               "simulated_time_s": T, "reference": "CVODE rtol 1e-11, atol 1e-15",
               "error": "max over 1 ms outputs of |tool position - reference| (m)",
               "target_error_m": TARGET_ERROR, "target_speedup_vs_rk4": 2.0, "target_auto_over_best": 1.3,
               "wall_time": "the integrator's own, best of 5 runs (3 above 50 ms, 1 above 0.5 s)", "problems": results, "plots": written}
    for res in results:
        print(f"{res['problem']}: fastest reaching {TARGET_ERROR:g} m: {res['fastest_adaptive']}; "
              f"RK4 {res['fastest_rk4']}; auto {res['fastest_auto']}; speed-up vs RK4 "
              f"{res.get('speedup_vs_rk4', float('nan')):.2f}x, auto / best {res.get('auto_over_best', float('nan')):.2f}")
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
