"""Jacobian performance measures of the planar 2-DOF arm (models/planar_2r.urdf, l1 = 1 m,
l2 = 0.5 m, moving in the xz plane), after the figure families of seed ch. 2-4:

- measures along a straight radial tool path through the stretched-arm singular point
  (Fig 2.11 family): Yoshikawa, inverse condition, harmonic-mean index, the stochastic singularity
  measure for the uniform density and for the deviation family;
- E_s at a near-singular pose against the deviation magnitude g for several nominal directions
  (Figs 2.8-2.10 family);
- contour maps of the Yoshikawa measure and of the inverse condition number over joint space and
  over the task plane (Figs 3.4-3.8 family);
- kinematic and dynamic manipulability ellipsoids along the path (Figs 3.x, 4.x families).

and, for the seed's 6-DOF elbow-type arm (models/seed_elbow_6dof.urdf, rigid), the measures along
a joint-space sweep past its stretched-elbow singularity (the wrist offsets keep the smallest singular
value at 6 mm/rad there, so the exact E_s stays 0 and the damped one peaks) and contour maps over the elbow and
shoulder angles (the 6-DOF figures of ch. 3).

The parallel-driven 2-DOF and 3-DOF arms and the redundant arm's optimum are in parallel_arms.py.
"""
import numpy as np

import flexdyn
from flexdyn.experiments import _common as C

L1, L2 = 1.0, 0.5
XZ = [0, 2]


def ik(x, z, elbow=1.0):
    """Elbow-up inverse kinematics of the arm (rotations about y: x = l1 c1 + l2 c12, z = -(l1 s1 + l2 s12))."""
    r2 = x * x + z * z
    c2 = np.clip((r2 - L1 ** 2 - L2 ** 2) / (2 * L1 * L2), -1.0, 1.0)
    q2 = elbow * np.arccos(c2)
    q1 = np.arctan2(-z, x) - np.arctan2(L2 * np.sin(q2), L1 + L2 * np.cos(q2))
    return np.array([q1, q2])


def main():
    args, out = C.parse_args(__doc__, "out/manipulability")
    m = flexdyn.load_urdf(flexdyn.models_dir() / "planar_2r.urdf")
    d = m.create_data()
    n_path = 60 if args.quick else 400
    n_grid = 25 if args.quick else 121
    prog = C.Progress(7, "manipulability")
    plt = C.pyplot()
    written = []

    def jac(q):
        return flexdyn.task_jacobian(m, d, q, "tool", task=XZ)

    # check the closed form on the way: the tool position of ik() and w = l1 l2 |sin q2|
    q_chk = ik(0.9, -0.6)
    flexdyn.forward_kinematics(m, d, q_chk)
    tool = flexdyn.frame_placement(m, d, "tool")[:3, 3]
    ik_error = float(np.hypot(tool[0] - 0.9, tool[2] + 0.6))

    # 1. a radial path through the stretched-arm singularity at r = l1 + l2 (angle -30 degrees)
    s = np.linspace(0.7, L1 + L2, n_path)
    ang = np.deg2rad(-30)
    Q = np.array([ik(r * np.cos(ang), r * np.sin(ang)) for r in s])
    measures = {k: np.array([flexdyn.manipulability(jac(q), kind=k) for q in Q])
                for k in ("yoshikawa", "inverse_condition", "harmonic_mean")}
    radial = np.array([np.cos(ang), np.sin(ang)])
    es_uniform = np.array([flexdyn.stochastic_singularity_measure(jac(q)) for q in Q])
    es_radial = np.array([flexdyn.stochastic_singularity_measure(jac(q), density=("deviation", 2.0, radial)) for q in Q])
    es_dls = {lam: np.array([flexdyn.stochastic_singularity_measure(jac(q), damping=lam) for q in Q]) for lam in (0.05, 0.15)}
    es_dls_radial = np.array([flexdyn.stochastic_singularity_measure(jac(q), density=("deviation", 2.0, radial),
                                                                     damping=0.15) for q in Q])
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for k, v in measures.items():
        axes[0].plot(s, v, label=k.replace("_", " "))
    axes[0].set(ylabel="measure", title="Fig 2.11 family: measures along a radial path to the singular point")
    axes[0].legend()
    axes[1].plot(s, es_uniform, "k:", label="E_s, uniform, exact pseudo-inverse (a step at the singularity)")
    for lam, v in es_dls.items():
        axes[1].plot(s, v, label=f"E_s, uniform, damped least squares λ = {lam}")
    axes[1].plot(s, es_dls_radial, label="E_s, deviation g = 2 towards the radial direction, λ = 0.15")
    axes[1].set(xlabel="tool distance from the base (m); singular at 1.5", ylabel="E_s")
    axes[1].legend()
    for ax in axes:
        ax.grid(alpha=0.3)
    C.save(fig, out, "fig2_11_measures_along_path.png", written)
    prog.step("path")

    # 2. E_s near the singularity against the deviation magnitude, for several nominal directions
    q_near = ik(1.49 * np.cos(ang), 1.49 * np.sin(ang))
    Jn = jac(q_near)
    lam = 0.15
    gs = np.linspace(0, 8, 17 if args.quick else 41)
    fig, ax = plt.subplots(figsize=(7, 4))
    es_dev = {}
    for phi_deg in (0, 30, 60, 90):
        phi = np.deg2rad(phi_deg) + ang
        e = np.array([np.cos(phi), np.sin(phi)])
        es_dev[phi_deg] = [flexdyn.stochastic_singularity_measure(Jn, density=("deviation", g, e), damping=lam)
                           for g in gs]
        ax.plot(gs, es_dev[phi_deg], label=f"φ = {phi_deg}° from the radial direction")
    ax.set(xlabel="deviation magnitude g", ylabel="E_s",
           title="Figs 2.8-2.10 family: E_s (λ = 0.15) at r = 1.49 m under direction densities")
    ax.legend()
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig2_10_stochastic_measure_deviation.png", written)
    prog.step("deviation family")

    # 3. contour maps over joint space and over the task plane
    q1s = np.linspace(-np.pi, np.pi, n_grid)
    q2s = np.linspace(-np.pi, np.pi, n_grid)
    W = np.array([[flexdyn.manipulability(jac([a, b])) for a in q1s] for b in q2s])
    IC = np.array([[flexdyn.manipulability(jac([a, b]), kind="inverse_condition") for a in q1s] for b in q2s])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, Z, lab in ((axes[0], W, "Yoshikawa w (m²)"), (axes[1], IC, "inverse condition")):
        cs = ax.contourf(q1s, q2s, Z, 20)
        fig.colorbar(cs, ax=ax, label=lab)
        ax.set(xlabel="q1 (rad)", ylabel="q2 (rad)")
    axes[0].set_title("Fig 3.4 family: over joint space")
    C.save(fig, out, "fig3_4_contours_joint_space.png", written)
    xs = np.linspace(-1.6, 1.6, n_grid)
    WT = np.full((n_grid, n_grid), np.nan)
    for i, z in enumerate(xs):
        for j, x in enumerate(xs):
            r = np.hypot(x, z)
            if L1 - L2 <= r <= L1 + L2:
                WT[i, j] = flexdyn.manipulability(jac(ik(x, z)), kind="inverse_condition")
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    cs = ax.contourf(xs, xs, WT, 20)
    fig.colorbar(cs, ax=ax, label="inverse condition (elbow up)")
    ax.set(xlabel="x (m)", ylabel="z (m)", aspect="equal", title="Fig 3.6 family: over the task plane")
    C.save(fig, out, "fig3_6_contours_task_space.png", written)
    prog.step("contours")

    # 4. kinematic and dynamic ellipsoids along the path
    fig, ax = plt.subplots(figsize=(7, 5))
    for r in np.linspace(0.8, 1.45, 5):
        q = ik(r * np.cos(ang), r * np.sin(ang))
        flexdyn.forward_kinematics(m, d, q)
        p = flexdyn.frame_placement(m, d, "tool")[:3, 3][XZ]
        C.plot_ellipse(ax, p, flexdyn.manipulability_ellipsoid(jac(q)), 0.3, "C0")
        C.plot_ellipse(ax, p, flexdyn.dynamic_manipulability(m, d, q, frame="tool", task=XZ), 0.3, "C1")
        ax.plot(*p, "k.")
    ax.plot([], [], "C0", label="kinematic (0.3 x J q_dot, |q_dot| <= 1)")
    ax.plot([], [], "C1", label="dynamic (0.3 x J M^-1 tau, |tau| <= 1)")
    ax.set(xlabel="x (m)", ylabel="z (m)", aspect="equal", title="Manipulability ellipsoids along the path")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig3_8_ellipsoids.png", written)
    prog.step("ellipsoids")

    # 5. the seed's 6-DOF elbow-type arm: a sweep of the elbow through its stretched singularity
    arm = flexdyn.load_urdf(flexdyn.models_dir() / "seed_elbow_6dof.urdf")
    ad = arm.create_data()
    base = np.array([0.0, -0.6, 1.2, 0.0, 0.5, 0.0])

    def arm_jac(q, task="translational"):
        return flexdyn.task_jacobian(arm, ad, q, "tool", task, 0.5)

    def smin(q3):
        q = base.copy()
        q[2] = q3
        return np.linalg.svd(arm_jac(q), compute_uv=False)[-1]

    grid3 = np.linspace(-0.4, 0.4, 801)
    q3_sing = float(grid3[np.argmin([smin(x) for x in grid3])])
    sweep = np.linspace(1.2, q3_sing - 0.4, n_path)
    arm_meas = {k: [] for k in ("yoshikawa", "inverse_condition", "harmonic_mean")}
    arm_es, arm_es_dls, arm_full = [], [], []
    for x in sweep:
        q = base.copy()
        q[2] = x
        J = arm_jac(q)
        for k in arm_meas:
            arm_meas[k].append(flexdyn.manipulability(J, k))
        arm_es.append(flexdyn.stochastic_singularity_measure(J))
        arm_es_dls.append(flexdyn.stochastic_singularity_measure(J, damping=0.05))
        arm_full.append(flexdyn.manipulability(arm_jac(q, "full"), "inverse_condition"))
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for k, v in arm_meas.items():
        axes[0].plot(sweep, np.array(v) / max(v), label=f"{k} (translational, / max)")
    axes[0].plot(sweep, arm_full, "--", label="inverse condition (full, L = 0.5 m)")
    axes[0].axvline(q3_sing, color="0.5", ls=":")
    axes[0].set(ylabel="measure", title=f"Seed 6-DOF arm: elbow swept past its stretched near-singularity (s_min = {1e3 * smin(q3_sing):.0f} mm/rad)")
    axes[0].legend(fontsize=7)
    axes[1].plot(sweep, arm_es, label="E_s, uniform (exact pseudo-inverse)")
    axes[1].plot(sweep, arm_es_dls, label="E_s, damped least squares (lambda = 0.05 m)")
    axes[1].axvline(q3_sing, color="0.5", ls=":", label="elbow angle of the smallest s_min")
    axes[1].set(xlabel="elbow angle q3 (rad)", ylabel="E_s")
    axes[1].legend(fontsize=7)
    for ax in axes:
        ax.grid(alpha=0.3)
    C.save(fig, out, "fig3_9_6dof_measures_sweep.png", written)
    prog.step("6-DOF sweep")

    g2 = np.linspace(-1.5, 1.5, n_grid)
    g3 = np.linspace(-2.5, 2.5, n_grid)
    def shoulder_elbow(x2, x3):
        q = base.copy()
        q[1], q[2] = x2, x3
        return q

    W6, IC6 = C.measure_grid(g2, g3, shoulder_elbow,
                             [lambda q: flexdyn.manipulability(arm_jac(q)),
                              lambda q: flexdyn.manipulability(arm_jac(q, "full"), "inverse_condition")])
    fig = C.contour_pair(g2, g3, [(W6, "translational Yoshikawa w (m^3)"),
                                  (IC6, "inverse condition, full space (L = 0.5 m)")],
                         "shoulder q2 (rad)", "elbow q3 (rad)",
                         "Seed 6-DOF arm: measures over joint space (q1 = q4 = q6 = 0, q5 = 0.5)")
    C.save(fig, out, "fig3_10_6dof_contours.png", written)
    prog.step("6-DOF contours")
    prog.done()

    summary = {
        "model": "models/planar_2r.urdf (l1 = 1 m, l2 = 0.5 m, xz plane)",
        "ik_check_error_m": ik_error,
        "path": {"angle_deg": -30, "r_m": [float(s[0]), float(s[-1])]},
        "at_singularity": {k: float(v[-1]) for k, v in measures.items()},
        "E_s_uniform_at_singularity": float(es_uniform[-1]),
        "E_s_uniform_away": float(es_uniform[0]),
        "E_s_deviation_radial_at_singularity": float(es_radial[-1]),
        "max_abs_yoshikawa_minus_closed_form": float(np.abs(measures["yoshikawa"] - L1 * L2 * np.abs(np.sin(Q[:, 1]))).max()),
        "E_s_near_singular_vs_g": {str(k): v for k, v in es_dev.items()},
        "six_dof": {"model": "models/seed_elbow_6dof.urdf", "singular_elbow_rad": q3_sing,
                    "min_singular_at_it": float(smin(q3_sing)), "E_s_at_singular": float(np.interp(q3_sing, sweep[::-1], np.array(arm_es)[::-1])),
                    "E_s_damped_max": float(max(arm_es_dls)), "max_translational_yoshikawa_m3": float(W6.max())},
        "plots": written,
    }
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
