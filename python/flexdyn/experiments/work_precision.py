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
tolerances, fixed-step generalized-alpha (rho_infinity 0.8) at the largest step reaching the target,
and fixed-step RK4 at the largest steps that run (found by bisection on the step: the best a user
tuning RK4 by hand can do). Wall times are the
integrator's own (no Python in the loop), best of 5 runs (3 above 50 ms, 1 above 0.5 s). Targets: on every problem the fastest
adaptive or auto run reaching 1e-6 m is >= 2x faster than the fastest RK4 reaching it, and auto
is within 1.3x of the best method. NumPy's BLAS is held to one thread.
"""
import json
import os
import subprocess

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before NumPy loads its BLAS
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import flexdyn  # noqa: E402
from flexdyn.experiments import _common as C  # noqa: E402
from flexdyn.experiments.seed_ch8 import Q0, DQ, T_MOVE  # noqa: E402

TARGET_ERROR = 1e-6  # m
PROBLEMS = ("seed_arm", "stiff_x100", "hertz_backlash")
HERTZ_GAP = 5e-5  # rad
GALPHA_RHO = 0.8  # generalized-alpha's spectral radius at infinite frequency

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
    """Runs one problem's simulations and measures their tool error against the reference. The
    model is a SmallDeformationModel (x0: its state) or a CompliantModel (x0: its configuration)."""

    def __init__(self, sm, x0, T):
        self.sm = sm
        self.t = np.linspace(0.0, T, int(round(T / 1e-3)) + 1)
        traj = flexdyn.PointToPointTrajectory(Q0, Q0 + DQ, T_MOVE, "second_degree")
        self.pd = flexdyn.PDController(sm, traj, gravity_compensation=True, velocity_feedforward=True)
        self.x0 = x0
        self.xd0 = np.zeros(sm.nv)
        ref = flexdyn.simulate(sm, self.x0, self.xd0, self.t, self.pd, method="cvode", rtol=1e-11, atol=1e-15)
        self.ref_tool = self.tool(ref.q)
        self.ref_stats = ref.stats

    def tool(self, X):
        if isinstance(self.sm, flexdyn.SmallDeformationModel):
            return C.tool_poses(self.sm, X)[0]
        return np.array([flexdyn.end_effector_error(self.sm, q, "tool")["actual"][:3, 3] for q in X])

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
        tool = self.tool(res.q)
        err = float(np.linalg.norm(tool - self.ref_tool, axis=1).max())
        if not np.isfinite(err) or err > 1.0:
            row["failed"] = f"unstable (tool error {err:.3g} m)"
            return row
        row.update(error_m=err, wall_time_s=float(min(times)), steps=res.stats.steps,
                   rhs_evals=res.stats.rhs_evals, jacobian_evals=res.stats.jacobian_evals,
                   ran=res.stats.method, reason=res.stats.method_reason)
        return row


def rk4_search(runner, prog, h_hi, quick, family="rk4", label="RK4", kw=None):
    """Fixed-step RK4 (or the fixed-step method kw) from h_hi down by factors of 1.5 until a run
    reaches TARGET_ERROR, then bisection (in log h) between the last failing and the first passing step."""
    kw = kw or dict(method="rk4")
    rows, h, passed, failed = [], h_hi, None, None
    while h > h_hi / 200:
        row = runner.run(f"{label} {1e3 * h:.3g} ms", family, dict(kw, step=h))
        rows.append(row)
        prog.step(row["label"])
        if row.get("error_m", np.inf) <= TARGET_ERROR:
            passed = h
            break
        failed = h
        h /= 1.5
    for _ in range(0 if (quick or passed is None or failed is None) else 3):
        mid = float(np.sqrt(passed * failed))
        row = runner.run(f"{label} {1e3 * mid:.3g} ms", family, dict(kw, step=mid))
        rows.append(row)
        prog.step(row["label"])
        if row.get("error_m", np.inf) <= TARGET_ERROR:
            passed = mid
        else:
            failed = mid
    # and two smaller steps, for the curve
    for f in ((2, 4) if not quick else ()):
        if passed:
            row = runner.run(f"{label} {1e3 * passed / f:.3g} ms", family, dict(kw, step=passed / f))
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
    # generalized-alpha (fixed step, second order, rho_infinity 0.8): implicit, so its step is set
    # by accuracy alone; the same search from 4 ms
    ga_rows, _, _ = rk4_search(runner, prog, 4e-3, quick, "generalized-alpha", "generalized-alpha",
                               dict(method="generalized_alpha", rho_infinity=GALPHA_RHO))
    rows += ga_rows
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


def mujoco_peer(bench, out, T, quick, prog):
    """MuJoCo's integrators on the seed arm as MJCF (compliant_arm_mjcf), timed by the C++ runner
    bench/mujoco_peer.cpp (flexdyn_bench_mujoco, built by `make bench` when the mujoco wheel is
    installed), each against its own converged reference (RK4 at 0.01 ms); and how far MuJoCo's motion
    is from flexdyn's exact and small-deformation models' (the same start state: the exact model's
    static deflection, which MuJoCo's model holds to second order in the deformation)."""
    from flexdyn.experiments._mujoco_model import compliant_arm_mjcf, mujoco_qpos

    cm, sm = C.seed_arm("8.2")
    q_exact = flexdyn.static_deflection(cm, Q0).q
    mjcf = out / "seed_arm_mujoco.xml"
    mjcf.write_text(compliant_arm_mjcf(cm, qpos0=mujoco_qpos(cm, q_exact)))
    runs_json = out / "mujoco_runs.json"
    cmd = [str(bench), "--mjcf", str(mjcf), "--urdf", str(flexdyn.models_dir() / "seed_elbow_6dof.urdf"),
           "--q0", ",".join(f"{x:.17g}" for x in Q0), "--dq", f"{DQ:.17g}", "--tmove", f"{T_MOVE:.17g}",
           "--T", f"{T:g}", "--json", str(runs_json)] + (["--quick"] if quick else [])
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{bench} failed ({proc.returncode}):\n{proc.stderr}")
    res = json.loads(runs_json.read_text())
    prog.step("mujoco peer")
    # the motion against flexdyn's: the models' converged references at the same 1 ms outputs
    mj_tool = np.asarray(res["reference_tool"])
    exact = Runner(cm, q_exact, T)
    small = Runner(sm, flexdyn.static_deflection(sm, Q0).q, T)
    ex_tool, sd_tool = exact.ref_tool, small.ref_tool
    assert len(exact.t) == len(mj_tool) and np.allclose(exact.t, res["reference_times"], atol=1e-9)
    prog.step("mujoco peer: model difference")
    # flexdyn on the same physics as MuJoCo's model: the exact compliant model
    exact_rows = []
    for family, kw, values in (("exact auto", dict(method="auto"), (1e-3, 1e-4, 1e-5)),
                               ("exact dirk", dict(method="dirk"), (3e-3, 1e-3, 1e-4)),
                               ("exact cvode", dict(method="cvode"), (1e-3, 1e-4, 1e-5))):
        for rtol in values[:1] if quick else values:
            exact_rows.append(exact.run(f"flexdyn {family} rtol {rtol:g}", f"flexdyn {family}",
                                        dict(kw, rtol=rtol, atol=1e-4 * rtol)))
    for h in ((1.4e-3,) if quick else (1.45e-3, 1.4e-3, 1e-3)):
        exact_rows.append(exact.run(f"flexdyn exact RK4 {1e3 * h:.3g} ms", "flexdyn exact rk4", dict(method="rk4", step=h)))
    prog.step("mujoco peer: flexdyn's exact model")
    rows = []
    for r in res["runs"]:
        row = {"label": f"MuJoCo {r['integrator']} {1e3 * r['step_s']:.3g} ms", "family": f"mujoco {r['integrator']}",
               "step_s": r["step_s"], "steps": r["steps"], "control_evals": r["control_evals"]}
        if r["finite"] and r["error_m"] < 1.0:
            row.update(error_m=r["error_m"], wall_time_s=r["wall_time_s"])
        else:
            row["failed"] = "unstable"
        rows.append(row)
    best = fastest(rows)
    # the families that do not reach the target at the steps run: their observed order from the two
    # smallest steps, and the step and wall time (steps x time per step) that order predicts for it
    extrapolated = {}
    for family in sorted({r["family"] for r in rows}):
        ok = sorted((r for r in rows if r["family"] == family and "error_m" in r), key=lambda r: r["step_s"])
        if len(ok) >= 2 and not fastest(ok):
            a, b = ok[0], ok[1]
            order = np.log(b["error_m"] / a["error_m"]) / np.log(b["step_s"] / a["step_s"])
            h = a["step_s"] * (TARGET_ERROR / a["error_m"]) ** (1.0 / order)
            extrapolated[family] = {"observed_order": float(order), "step_s": float(h),
                                    "wall_time_s": float(a["wall_time_s"] * a["step_s"] / h)}
    return {"mujoco_version": res["mujoco_version"], "nq": res["nq"], "nv": res["nv"], "mjcf": mjcf.name,
            "reference": f"MuJoCo RK4 at {1e3 * res['reference_step_s']:g} ms, {res['reference_check_m']:.2g} m from RK4 "
                         "at twice that step",
            "runs": rows, "fastest_mujoco": best and best["label"], "extrapolated_to_target": extrapolated,
            "flexdyn_exact_runs": exact_rows, "fastest_flexdyn_exact": fastest(exact_rows) and fastest(exact_rows)["label"],
            "fastest_flexdyn_exact_wall_time_s": fastest(exact_rows) and fastest(exact_rows)["wall_time_s"],
            "fastest_mujoco_wall_time_s": best and best["wall_time_s"],
            "motion_difference_to_exact_m": float(np.linalg.norm(mj_tool - ex_tool, axis=1).max()),
            "motion_difference_to_small_deformation_m": float(np.linalg.norm(mj_tool - sd_tool, axis=1).max()),
            "exact_to_small_deformation_m": float(np.linalg.norm(ex_tool - sd_tool, axis=1).max())}


def _curve(ax, rows, family, style, label=None):
    pts = sorted(((r["error_m"], r["wall_time_s"]) for r in rows if r["family"] == family and "error_m" in r),
                 key=lambda p: -p[0])
    if pts:
        ax.loglog([p[0] for p in pts], [1e3 * p[1] for p in pts], style, label=label or family, ms=5)


def plot(results, out, written, T, mujoco=None):
    """One panel per problem; with the MuJoCo peer a fourth: MuJoCo's integrators against flexdyn's
    exact model (the same physics) and the small-deformation model's best families."""
    plt = C.pyplot()
    n = len(results) + (1 if mujoco else 0)
    fig, axes = plt.subplots(1, n, figsize=(6 * n, 5.5), squeeze=False)
    styles = {"auto": "k*-", "auto tool_tolerance": "k*:", "cvode": "o-", "cvode order<=2": "v-", "erk DP5(4)": "s-",
              "dirk ESDIRK4(3)": "^-", "dirk tool_tolerance": "D-", "generalized-alpha": "+--", "rk4": "x--"}
    for ax, res in zip(axes[0], results):
        for family, style in styles.items():
            _curve(ax, res["runs"], family, style)
        ax.set_title(res["problem"] + " (small-deformation model)")
    if mujoco:
        ax = axes[0][-1]
        peer = mujoco["runs"] + mujoco["flexdyn_exact_runs"]
        for family, style, color in (("mujoco rk4", "P--", "tab:red"), ("mujoco implicitfast", "h--", "tab:olive"),
                                     ("mujoco implicit", "<--", "tab:gray"), ("mujoco euler", ">--", "tab:brown"),
                                     ("flexdyn exact auto", "*-", "black"), ("flexdyn exact dirk", "^-", "tab:purple"),
                                     ("flexdyn exact cvode", "o-", "tab:orange"), ("flexdyn exact rk4", "x-", "tab:pink")):
            pts = sorted(((r["error_m"], r["wall_time_s"]) for r in peer if r["family"] == family and "error_m" in r),
                         key=lambda p: -p[0])
            if pts:
                ax.loglog([p[0] for p in pts], [1e3 * p[1] for p in pts], style, color=color, label=family, ms=5)
        for family, style in (("dirk tool_tolerance", "D:"), ("rk4", "x:")):
            _curve(ax, results[0]["runs"], family, style, f"flexdyn small-deformation {family}")
        ax.set_title(f"seed arm: MuJoCo {mujoco['mujoco_version']} and flexdyn")
    for ax in axes[0]:
        ax.axvline(TARGET_ERROR, color="grey", ls=":", lw=1)
        ax.set(xlabel="max tool position error (m)", ylabel="wall time (ms)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7, loc="upper right")
    fig.suptitle(f"Work-precision, {T:g} s of the ch. 8 motion, each run against its own model's converged reference",
                 fontsize=11)
    fig.tight_layout()
    C.save(fig, out, "work_precision.png", written)


def main():
    def extra(ap):
        ap.add_argument("--mujoco-bench", metavar="PATH", default=os.environ.get("FLEXDYN_MUJOCO_BENCH"),
                        help="flexdyn_bench_mujoco (built by `make bench` with the mujoco wheel installed): adds "
                             "MuJoCo's integrators on the seed arm as a peer (default: $FLEXDYN_MUJOCO_BENCH)")

    args, out = C.parse_args(__doc__, "out/work_precision", extra)
    T = 0.3 if args.quick else 1.0
    problems = PROBLEMS[:1] if args.quick else PROBLEMS
    n_runs = len(FAMILIES) * len(RTOLS_QUICK if args.quick else RTOLS) + 24
    prog = C.Progress(len(problems) * (n_runs + 1) + (3 if args.mujoco_bench else 0), "work-precision")
    results = [study(name, T, args.quick, prog) for name in problems]
    mujoco = mujoco_peer(args.mujoco_bench, out, T, args.quick, prog) if args.mujoco_bench else None
    if mujoco and mujoco["fastest_mujoco"] and results[0].get("fastest_adaptive"):
        best = fastest(results[0]["runs"])  # any flexdyn run, its RK4 included
        mujoco["fastest_flexdyn"] = best["label"]
        mujoco["speedup_vs_fastest_mujoco"] = mujoco["fastest_mujoco_wall_time_s"] / best["wall_time_s"]
        if mujoco["fastest_flexdyn_exact"]:  # the same physics in both engines
            mujoco["exact_speedup_vs_fastest_mujoco"] = (mujoco["fastest_mujoco_wall_time_s"] /
                                                         mujoco["fastest_flexdyn_exact_wall_time_s"])
    prog.done()
    written = []
    plot(results, out, written, T, mujoco)
    summary = {"model": "models/seed_elbow_6dof.urdf (Table 8.2), small-deformation mode",
               "simulated_time_s": T, "reference": "CVODE rtol 1e-11, atol 1e-15",
               "error": "max over 1 ms outputs of |tool position - reference| (m)",
               "target_error_m": TARGET_ERROR, "target_speedup_vs_rk4": 2.0, "target_auto_over_best": 1.3,
               "wall_time": "the integrator's own, best of 5 runs (3 above 50 ms, 1 above 0.5 s)", "problems": results, "plots": written,
               "mujoco": mujoco or "not run (give --mujoco-bench PATH to flexdyn_bench_mujoco)"}
    for res in results:
        print(f"{res['problem']}: fastest reaching {TARGET_ERROR:g} m: {res['fastest_adaptive']}; "
              f"RK4 {res['fastest_rk4']}; auto {res['fastest_auto']}; speed-up vs RK4 "
              f"{res.get('speedup_vs_rk4', float('nan')):.2f}x, auto / best {res.get('auto_over_best', float('nan')):.2f}")
    if mujoco:
        print(f"MuJoCo {mujoco['mujoco_version']} on the seed arm: fastest reaching {TARGET_ERROR:g} m: "
              f"{mujoco['fastest_mujoco']}; flexdyn's fastest is {mujoco.get('speedup_vs_fastest_mujoco', float('nan')):.2f}x "
              f"faster; on the same (exact) model {mujoco.get('exact_speedup_vs_fastest_mujoco', float('nan')):.2f}x "
              f"({mujoco['fastest_flexdyn_exact']}); motion difference to flexdyn's exact model "
              f"{mujoco['motion_difference_to_exact_m']:.2g} m")
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
