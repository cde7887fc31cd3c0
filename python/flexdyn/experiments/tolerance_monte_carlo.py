"""Monte-Carlo of manufacturing tolerances (not in the seeds; issue 19's example of flexdyn.sweep):
the seed's Table 8.2 arm makes the ch. 8 motion (every joint 0.5 rad in 1 s under the per-joint
PD law with gravity feed-forward) with each joint's stiffness off its nominal value by a factor
drawn uniformly in [0.8, 1.2] and a backlash drawn uniformly in [0, 5e-4] rad per joint. Each
case is one small-deformation simulation; flexdyn.sweep runs them on a process pool, with each
case's draw from the sweep's seed, so the numbers are the same on any back end.

- histograms of the tool's largest deviation from the nominal arm's path (what the tolerances
  do), and of its largest error against the desired path (tracking lag included) and at the end;
- the deviation against the mean backlash and the mean stiffness factor;
- the worst cases' deviation over time, with their parameters.
"""
import numpy as np

import flexdyn
from flexdyn.experiments import _common as C
from flexdyn.experiments.seed_ch8 import DQ, Q0, T_END, T_MOVE

N_JOINTS = 6
STIFFNESS_RANGE = (0.8, 1.2)
BACKLASH_RANGE = (0.0, 5e-4)


def design(n, seed):
    """The sweep's cases: k1..k6 (stiffness factors) and b1..b6 (backlash, rad)."""
    laws = {f"k{j + 1}": ("uniform",) + STIFFNESS_RANGE for j in range(N_JOINTS)}
    laws.update({f"b{j + 1}": ("uniform",) + BACKLASH_RANGE for j in range(N_JOINTS)})
    return flexdyn.random_design(laws, n, seed=seed)


def arm(factors, backlash):
    """The seed arm with joint j's springs (and its dampers by sqrt) scaled and its backlash set."""
    cm, _ = C.seed_arm("8.2")
    params = {}
    for j, name in enumerate(cm.compliant_joints):
        p = cm.params(name)
        p.K_t = np.asarray(p.K_t) * factors[j]
        p.K_r = np.asarray(p.K_r) * factors[j]
        p.B_t = np.asarray(p.B_t) * np.sqrt(factors[j])
        p.B_r = np.asarray(p.B_r) * np.sqrt(factors[j])
        p.backlash = float(backlash[j])
        params[name] = p
    return flexdyn.SmallDeformationModel(flexdyn.CompliantModel(cm.rigid, params))


def tool_error_case(t_end=T_END, outputs=151, **case):
    """One case of the sweep: the tool's error (mm) along the motion."""
    factors = [case[f"k{j + 1}"] for j in range(N_JOINTS)]
    backlash = [case[f"b{j + 1}"] for j in range(N_JOINTS)]
    sm = arm(factors, backlash)
    t = np.linspace(0.0, t_end, outputs)
    traj = flexdyn.PointToPointTrajectory(Q0, Q0 + DQ, T_MOVE, "second_degree")
    pd = flexdyn.PDController(sm, traj, gravity_compensation=True, velocity_feedforward=True)
    x0 = flexdyn.static_deflection(sm, Q0).q
    res = flexdyn.simulate(sm, x0, np.zeros(sm.nx), t, pd, rtol=1e-6, atol=1e-9)
    actual, _, _ = C.tool_poses(sm, res.q)
    error = 1e3 * np.linalg.norm(actual - C.desired_tool_positions(sm, traj, t), axis=1)
    return {"max_error_mm": float(error.max()), "final_error_mm": float(error[-1]), "steps": res.stats.steps,
            "error_mm": error, "tool_path_m": actual}


def main():
    args, out = C.parse_args(__doc__, "out/tolerance_monte_carlo", extra=lambda ap: (
        ap.add_argument("--cases", type=int, default=None, help="number of Monte-Carlo cases (default 120)"),
        ap.add_argument("--workers", type=int, default=None, help="processes (default: one per core)"),
        ap.add_argument("--seed", type=int, default=2026)))
    n = args.cases or (6 if args.quick else 120)
    t_end = 0.4 if args.quick else T_END
    plt = C.pyplot()
    written = []
    nominal = tool_error_case(t_end, **{f"k{j + 1}": 1.0 for j in range(N_JOINTS)},
                              **{f"b{j + 1}": 0.0 for j in range(N_JOINTS)})
    cases = design(n, args.seed)
    cases["t_end"] = t_end
    df = flexdyn.sweep(tool_error_case, cases, workers=args.workers, progress=True, seed=args.seed)
    ok = df[df["error"].isna()].copy()
    if len(ok) == 0:
        raise SystemExit(f"every case failed; the first: {df['error'].iloc[0]}")
    deviation = {c: 1e3 * np.linalg.norm(np.asarray(p) - nominal["tool_path_m"], axis=1) for c, p in ok["tool_path_m"].items()}
    ok["max_deviation_mm"] = [float(deviation[c].max()) for c in ok.index]
    ok["final_deviation_mm"] = [float(deviation[c][-1]) for c in ok.index]
    kcols = [f"k{j + 1}" for j in range(N_JOINTS)]
    bcols = [f"b{j + 1}" for j in range(N_JOINTS)]
    mean_b = 1e3 * ok[bcols].mean(axis=1)
    mean_k = ok[kcols].mean(axis=1)

    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    panels = [("max_deviation_mm", "largest deviation from the nominal path", None),
              ("max_error_mm", "largest error against the desired path", nominal["max_error_mm"]),
              ("final_error_mm", "error at the end", nominal["final_error_mm"])]
    for ax, (col, title, ref) in zip(axes, panels):
        ax.hist(ok[col], bins=min(30, max(5, len(ok) // 4)), color="C0", alpha=0.8)
        if ref is not None:
            ax.axvline(ref, color="k", ls="--", label=f"nominal arm {ref:.3f} mm")
            ax.legend()
        ax.set(xlabel="mm", ylabel="cases", title=f"{title}\n({len(ok)} cases)")
    C.save(fig, out, "tool_error_histograms.png", written)

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    axes[0].scatter(mean_b, ok["max_deviation_mm"], s=12)
    axes[0].set(xlabel="mean backlash (mrad)", ylabel="largest deviation from the nominal path (mm)")
    axes[1].scatter(mean_k, ok["max_deviation_mm"], s=12, color="C1")
    axes[1].set(xlabel="mean stiffness factor")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("what drives the error")
    C.save(fig, out, "tool_error_vs_tolerances.png", written)

    worst = ok.sort_values("max_deviation_mm", ascending=False).head(5)
    t = np.linspace(0.0, t_end, len(nominal["error_mm"]))
    fig, ax = plt.subplots(figsize=(8, 4))
    for case, row in worst.iterrows():
        ax.plot(t, deviation[case], label=f"case {case}: mean b {1e3 * row[bcols].mean():.2f} mrad, "
                                           f"k {row[kcols].min():.2f}-{row[kcols].max():.2f}")
    ax.set(xlabel="time (s)", ylabel="deviation from the nominal path (mm)", title="the worst cases")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    C.save(fig, out, "worst_cases.png", written)

    summary = {
        "model": "models/seed_elbow_6dof.urdf (Table 8.2), small-deformation mode, the ch. 8 PD motion",
        "tolerances": {"stiffness_factor": STIFFNESS_RANGE, "backlash_rad": BACKLASH_RANGE,
                       "distribution": "uniform, independent per joint"},
        "cases": n, "failed": int(len(df) - len(ok)), "seed": args.seed, "t_end_s": t_end,
        "nominal": {k: nominal[k] for k in ("max_error_mm", "final_error_mm")},
        "max_deviation_mm": {"mean": float(ok["max_deviation_mm"].mean()),
                             "p95": float(ok["max_deviation_mm"].quantile(0.95)),
                             "max": float(ok["max_deviation_mm"].max())},
        "max_error_mm": {"mean": float(ok["max_error_mm"].mean()), "p95": float(ok["max_error_mm"].quantile(0.95)),
                         "max": float(ok["max_error_mm"].max())},
        "final_error_mm": {"mean": float(ok["final_error_mm"].mean()),
                           "p95": float(ok["final_error_mm"].quantile(0.95)), "max": float(ok["final_error_mm"].max())},
        "correlation_max_deviation_with_mean_backlash": float(np.corrcoef(mean_b, ok["max_deviation_mm"])[0, 1])
        if len(ok) > 2 else None,
        "worst_cases": [{"case": int(c), **{k: float(r[k]) for k in kcols + bcols + ["max_deviation_mm", "max_error_mm"]}}
                        for c, r in worst.iterrows()],
        "sweep_wall_time_s": float(df["wall_time"].sum()),
        "plots": written,
    }
    C.write_summary(out, summary, written)
    print(f"{len(ok)} cases: the tolerances move the tool up to {summary['max_deviation_mm']['max']:.3f} mm off the "
          f"nominal arm's path (95th percentile {summary['max_deviation_mm']['p95']:.3f} mm); largest error against "
          f"the desired path {summary['max_error_mm']['max']:.2f} mm (nominal arm {nominal['max_error_mm']:.2f} mm)")


if __name__ == "__main__":
    main()
