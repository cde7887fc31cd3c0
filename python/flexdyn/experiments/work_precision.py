"""Work-precision of the integrators on the seed's 6-DOF arm (Table 8.2) over 1 s of the ch. 8
motion (PD control, every joint 0.5 rad in 1 s on the 2nd-degree curve): wall time versus the
end-effector position error against a reference computed by CVODE at rtol 1e-12, for CVODE
(BDF, autodiff band Jacobian, reduced block-banded Newton solver) at several tolerances (atol = 1e-4 rtol), RK4 at 0.05 ms and other steps, and
Newmark-beta at 1 ms and 0.05 ms. The seed used RK4 at 0.05 ms and Newmark-beta at 1 ms.
Target: CVODE reaches 1e-6 m at least 10x faster than RK4 at 0.05 ms.
Wall times are the median of 3 runs of the C++ integration (no Python in the loop). NumPy's
BLAS is held to one thread, so that its idle worker threads do not compete with the timed runs.
"""
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before NumPy loads its BLAS
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import flexdyn  # noqa: E402
from flexdyn.experiments import _common as C  # noqa: E402
from flexdyn.experiments.seed_ch8 import Q0, DQ, T_MOVE  # noqa: E402


def main():
    args, out = C.parse_args(__doc__, "out/work_precision")
    _, sm = C.seed_arm("8.2")
    T = 0.3 if args.quick else 1.0
    t = np.linspace(0.0, T, int(round(T / 1e-3)) + 1)
    traj = flexdyn.PointToPointTrajectory(Q0, Q0 + DQ, T_MOVE, "second_degree")
    pd = flexdyn.PDController(sm, traj, gravity_compensation=True, velocity_feedforward=True)
    x0 = flexdyn.static_deflection(sm, Q0).q
    xd0 = np.zeros(sm.nx)
    runs = [("cvode", dict(rtol=r, atol=r * 1e-4), f"CVODE rtol {r:g}") for r in
            ([1e-4, 1e-6, 1e-8] if args.quick else
              [1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 3e-5, 2e-5, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10])]
    runs += [("rk4", dict(step=h), f"RK4 {1e3 * h:g} ms") for h in
             ([5e-5, 2e-4] if args.quick else [5e-5, 1e-4, 2e-4, 4e-4])]
    runs += [("newmark", dict(step=h), f"Newmark {1e3 * h:g} ms") for h in
             ([1e-3, 5e-5] if args.quick else [1e-3, 5e-4, 2e-4, 5e-5])]
    prog = C.Progress(len(runs) + 1, "work-precision")
    ref = flexdyn.simulate(sm, x0, xd0, t, pd, rtol=1e-12, atol=1e-15)
    ref_tool = C.tool_poses(sm, ref.q)[0]
    prog.step("reference")
    rows = []
    for method, kw, label in runs:
        times, res = [], None
        for _ in range(3):
            try:
                res = flexdyn.simulate(sm, x0, xd0, t, pd, method=method, **kw)
            except flexdyn.SimulationError as e:  # e.g. an explicit method beyond its stability limit
                res = None
                err_msg = str(e)
                break
            times.append(res.stats.wall_time)
        if res is None:
            rows.append({"label": label, "method": method, **kw, "failed": err_msg})
        else:
            tool = C.tool_poses(sm, res.q)[0]
            err = float(np.linalg.norm(tool - ref_tool, axis=1).max())
            if not np.isfinite(err) or err > 1.0:
                err = float("inf")
            rows.append({"label": label, "method": method, **kw, "error_m": err,
                         "wall_time_s": float(np.median(times)), "steps": res.stats.steps,
                         "rhs_evals": res.stats.rhs_evals, "jacobian_evals": res.stats.jacobian_evals})
        prog.step(label)
    prog.done()

    rk_ref = next((r for r in rows if r["method"] == "rk4" and r.get("step") == 5e-5 and "error_m" in r), None)
    good_cvode = [r for r in rows if r["method"] == "cvode" and r.get("error_m", np.inf) <= 1e-6]
    fastest = min(good_cvode, key=lambda r: r["wall_time_s"]) if good_cvode else None
    speedup = rk_ref["wall_time_s"] / fastest["wall_time_s"] if (rk_ref and fastest) else None

    plt = C.pyplot()
    written = []
    fig, ax = plt.subplots(figsize=(7, 5))
    for method, marker in (("cvode", "o-"), ("rk4", "s-"), ("newmark", "^-")):
        pts = [(r["error_m"], r["wall_time_s"], r["label"]) for r in rows
               if r["method"] == method and np.isfinite(r.get("error_m", np.inf))]
        if pts:
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], marker, label=method)
            for e, w, lab in pts:
                ax.annotate(lab.split(" ", 1)[1], (e, w), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axvline(1e-6, color="grey", ls=":", lw=1)
    ax.set(xlabel="max end-effector position error (m)", ylabel="wall time (s)",
           title=f"Work-precision, seed arm, {T:g} s of the ch. 8 motion")
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    C.save(fig, out, "work_precision.png", written)
    summary = {"model": "models/seed_elbow_6dof.urdf (Table 8.2), small-deformation mode",
               "simulated_time_s": T, "reference": "CVODE rtol 1e-12, atol 1e-15",
               "error": "max over 1 ms outputs of |tool position - reference| (m)",
               "runs": rows,
               "cvode_fastest_at_1e-6": fastest["label"] if fastest else None,
               "speedup_vs_rk4_0.05ms": speedup, "target_speedup": 10, "plots": written}
    print("\n".join(f"{r['label']:<22} " + (f"error {r['error_m']:.2e} m, {1e3 * r['wall_time_s']:.1f} ms, {r['steps']} steps"
                                            if "error_m" in r else f"failed: {r['failed'][:60]}") for r in rows))
    if speedup:
        print(f"CVODE at <= 1e-6 m ({fastest['label']}) is {speedup:.1f}x faster than RK4 at 0.05 ms")
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
