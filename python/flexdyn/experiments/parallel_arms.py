"""Parallel-driven planar arms (models/parallel_2dof.urdf, models/parallel_3dof.urdf), after the
figure families of seed ch. 4 (Figs 4.4-4.12): every motor sits on the base and sets the
absolute angle of one link through parallelograms, so the measures are taken in the motors'
coordinates (J_a = J G, M_a = G^T M G; analysis/closed_chain_manipulability.hpp).

- kinematic and dynamic manipulability ellipsoids of the 2-DOF arm over its workspace
  (Fig 4.4 family), drawn on the arm;
- contour maps of the kinematic and the dynamic measure over the motor angles (Fig 4.6 family);
- the redundant 3-DOF arm: the measure along the self-motion at a fixed end-effector point, and
  the optimum configurations for the kinematic and the dynamic measure (Figs 4.10-4.12 family).
"""
import numpy as np

import flexdyn
from flexdyn.experiments import _common as C

XZ = [0, 2]


class ParallelArm:
    def __init__(self, file):
        self.graph = flexdyn.load_closed_link_urdf(flexdyn.models_dir() / file)
        self.rm = flexdyn.RigidLoopModel(self.graph)
        self.d = flexdyn.RigidLoopData(self.rm)
        self.na = len(self.rm.actuated)

    def guess(self, motors):
        """A configuration on the parallelogram branch for motor angles (the rods parallel the links)."""
        q = np.zeros(self.rm.nq)
        m = list(motors) + [0.0] * (3 - len(motors))
        values = {"motor1": m[0], "motor2": m[1], "crank2_rod2": m[0] - m[1], "elbow": m[1] + np.pi - m[0],
                  "motor3": m[2], "crank3_rod3": m[0] - m[2], "bell_pivot": m[2] - m[0],
                  "bell_rod4": m[1] + np.pi - m[2], "wrist": m[2] - m[1] - np.pi}
        for name, v in values.items():
            if name in self.graph.joint_names and self.rm.dof(name) >= 0:
                q[self.rm.dof(name)] = v
        return q

    def configuration(self, motors):
        return flexdyn.assemble(self.rm, self.d, self.guess(motors)).q

    def tool(self, q):
        t = self.rm.tree
        d = t.create_data()
        flexdyn.forward_kinematics(t, d, q)
        return flexdyn.frame_placement(t, d, self.rm.frame[self.graph.frame_index("end_effector")])[:3, 3][XZ]

    def segments(self, q):
        """Line segments (x, z) of every link between its joint points, for drawing."""
        x = flexdyn.undeformed_closed_link_state(self.rm, self.d, q)
        points = {}
        for j, jt in enumerate(self.graph.joints):
            F = np.asarray(jt.frame_ir)
            p = F[:3, 3] if jt.ir == 0 else np.asarray(x.r[jt.ir]) + np.asarray(x.R[jt.ir]) @ F[:3, 3]
            points[j] = p[XZ]
        segs = []
        for i in range(1, self.graph.nlinks + 1):
            js = list(self.graph.plus[i]) + list(self.graph.minus[i])
            pts = [points[j] for j in js]
            for f in self.graph.frames:  # the end-effector on its link
                if f.link == i:
                    pts.append((np.asarray(x.r[i]) + np.asarray(x.R[i]) @ np.asarray(f.placement)[:3, 3])[XZ])
            for a in range(len(pts)):
                for b in range(a + 1, len(pts)):
                    segs.append((pts[a], pts[b]))
        return segs


def draw_arm(ax, arm, q, color="0.3", lw=1.5):
    for a, b in arm.segments(q):
        ax.plot([a[0], b[0]], [a[1], b[1]], color=color, lw=lw)
    p = arm.tool(q)
    ax.plot(p[0], p[1], "o", color=color, ms=4)


def main():
    args, out = C.parse_args(__doc__, "out/parallel_arms")
    n_grid = 21 if args.quick else 81
    n_self = 61 if args.quick else 241
    prog = C.Progress(4, "parallel arms")
    plt = C.pyplot()
    written = []

    # 1. ellipsoids of the 2-DOF arm
    arm2 = ParallelArm("parallel_2dof.urdf")
    fig, ax = plt.subplots(figsize=(7, 6))
    postures = [(0.5, 2.2), (0.9, 2.6), (1.3, 3.0), (0.7, 3.3), (1.1, 2.0)]
    for k, mot in enumerate(postures):
        q = arm2.configuration(mot)
        draw_arm(ax, arm2, q, color="0.6" if k else "0.2", lw=1.0)
        p = arm2.tool(q)
        J = flexdyn.task_jacobian(arm2.rm, arm2.d, q, task=XZ)
        C.plot_ellipse(ax, p, flexdyn.manipulability_ellipsoid(J), 0.15, "C0")
        C.plot_ellipse(ax, p, flexdyn.dynamic_manipulability(arm2.rm, arm2.d, q, task=XZ), 0.02, "C1")
    ax.plot([], [], "C0", label="kinematic: 0.15 x J_a q_a_dot, |q_a_dot| <= 1")
    ax.plot([], [], "C1", label="dynamic: 0.02 x J_a M_a^-1 u, |u| <= 1 N m")
    ax.set(xlabel="x (m)", ylabel="z (m)", aspect="equal",
           title="Parallel-driven 2-DOF arm: manipulability ellipsoids (Fig 4.4 family)")
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig4_4_parallel_2dof_ellipsoids.png", written)
    prog.step("ellipsoids")

    # 2. contours over the motor angles
    m1 = np.linspace(-0.2, 1.8, n_grid)
    rel = np.linspace(0.15, np.pi - 0.15, n_grid)  # elbow angle m2 + pi - m1 (0 and pi: singular)
    W, WD = C.measure_grid(
        m1, rel, lambda t1, r: arm2.configuration((t1, t1 + r - np.pi)),
        [lambda q: flexdyn.manipulability(flexdyn.task_jacobian(arm2.rm, arm2.d, q, task=XZ)),
         lambda q: flexdyn.dynamic_manipulability(arm2.rm, arm2.d, q, task=XZ)["measure"]])
    fig = C.contour_pair(m1, rel, [(W, "kinematic w = sqrt(det J_a J_a^T) (m^2)"),
                                   (WD, "dynamic w_d (m^2/s^2 per (N m)^2)")],
                         "motor 1 (rad)", "elbow angle m2 + pi - m1 (rad)",
                         "Parallel-driven 2-DOF arm: measures over the motor angles (Fig 4.6 family)")
    C.save(fig, out, "fig4_6_parallel_2dof_contours.png", written)
    prog.step("contours")

    # 3. the redundant 3-DOF arm: measure along the self-motion, optimum configurations
    arm3 = ParallelArm("parallel_3dof.urdf")
    L1, L2, L3 = 0.5, 0.4, 0.25
    q0 = arm3.configuration((1.0, 2.9, 0.9))
    target = arm3.tool(q0)
    branch = np.sign(np.sin((2.9 + np.pi) - 1.0))
    hands = np.linspace(-np.pi, np.pi, n_self)
    w_self, wd_self, valid = [], [], []
    for h in hands:
        wrist = target - L3 * np.array([np.cos(h), np.sin(h)])
        r = np.linalg.norm(wrist)
        c = (r * r - L1 * L1 - L2 * L2) / (2 * L1 * L2)
        if abs(c) >= 0.999:
            w_self.append(np.nan); wd_self.append(np.nan); valid.append(False)
            continue
        e = branch * np.arccos(c)
        a1 = np.arctan2(wrist[1], wrist[0]) - np.arctan2(L2 * np.sin(e), L1 + L2 * np.cos(e))
        q = arm3.configuration((a1, a1 + e - np.pi, h))
        w_self.append(flexdyn.manipulability(flexdyn.task_jacobian(arm3.rm, arm3.d, q, task=XZ)))
        wd_self.append(flexdyn.dynamic_manipulability(arm3.rm, arm3.d, q, task=XZ)["measure"])
        valid.append(True)
    w_self, wd_self = np.array(w_self), np.array(wd_self)
    kin = flexdyn.optimize_redundant_configuration(arm3.rm, arm3.d, q0, task=XZ)
    dyn = flexdyn.optimize_redundant_configuration(arm3.rm, arm3.d, q0, task=XZ, dynamic=True)
    hand_of = lambda q: q[arm3.rm.actuated[2]]
    prog.step("self-motion and optima")

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    ax = axes[0]
    ax.plot(hands, w_self / np.nanmax(w_self), label="kinematic w (normalised)")
    ax.plot(hands, wd_self / np.nanmax(wd_self), label="dynamic w_d (normalised)")
    for res, col, lab in ((kin, "C0", "optimum, kinematic"), (dyn, "C1", "optimum, dynamic")):
        ref = np.nanmax(w_self) if col == "C0" else np.nanmax(wd_self)
        ax.plot(np.angle(np.exp(1j * hand_of(res["q"]))), res["measure"] / ref, "o", color=col, label=lab)
    ax.axvline(np.angle(np.exp(1j * hand_of(q0))), color="0.5", ls=":", label="start")
    ax.set(xlabel="hand angle (rad) along the self-motion", ylabel="measure / its maximum",
           title="Redundant 3-DOF arm at a fixed point")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax = axes[1]
    draw_arm(ax, arm3, q0, color="0.6", lw=1.0)
    draw_arm(ax, arm3, kin["q"], color="C0")
    draw_arm(ax, arm3, dyn["q"], color="C1")
    ax.plot(*target, "k*", ms=10)
    ax.plot([], [], color="0.6", label="start")
    ax.plot([], [], "C0", label="kinematic optimum")
    ax.plot([], [], "C1", label="dynamic optimum")
    ax.set(xlabel="x (m)", ylabel="z (m)", aspect="equal", title="Optimum configurations (Figs 4.10-4.12 family)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig4_10_redundant_3dof_optimum.png", written)
    prog.step("plots")
    prog.done()

    best_k = float(np.nanmax(w_self))
    best_d = float(np.nanmax(wd_self))
    summary = {
        "models": ["models/parallel_2dof.urdf", "models/parallel_3dof.urdf"],
        "task": "x, z position of the end effector",
        "contours": {"max_kinematic_m2": float(W.max()), "max_dynamic": float(WD.max())},
        "redundant_3dof": {
            "target_xz_m": target,
            "start_measure": kin["initial_measure"],
            "kinematic_optimum": {"measure": kin["measure"], "iterations": kin["iterations"],
                                  "projected_gradient": kin["projected_gradient"],
                                  "sampled_max_on_branch": best_k, "motors_rad": kin["q"][arm3.rm.actuated]},
            "dynamic_optimum": {"measure": dyn["measure"], "iterations": dyn["iterations"],
                                "projected_gradient": dyn["projected_gradient"],
                                "sampled_max_on_branch": best_d, "motors_rad": dyn["q"][arm3.rm.actuated]},
        },
        "plots": written,
    }
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
