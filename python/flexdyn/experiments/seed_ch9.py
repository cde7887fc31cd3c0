"""Seed ch. 9 (Figs 9.9-9.12): the 3-DOF closed-link manipulator of Table 9.4 (5 links, joints 1-3
active with rotors, 4-6 passive, a parallelogram closed by joint 6) under the seed's per-joint PD
law moves its three motors 0.5 rad in 0.5 s (2nd-degree acceleration curve). Every joint is a
6-DOF spring-dashpot and every link a free body (the compliant closed-link model of seed ch. 9,
link poses as the state), integrated by CVODE; the rigid-loop model gives the reference
kinematics (the end-effector position for given motor angles, by loop assembly).

- Fig 9.9: end-effector positioning error |h - h_d| (h_d: rigid kinematics at the desired angles).
- Fig 9.10 (caption lost in the seed): the part of the error the motor sensors cannot see,
  h - h_s per axis (h_s: rigid kinematics at the measured rotor angles theta / N).
- Fig 9.11: the error estimated from the actuator-axis sensors, |h_s - h_d|.
- Fig 9.12: joint-side motor torques N k_m u for (a) the soft, strongly damped arm and (b) the
  stiff, lightly damped arm of Table 9.5.

PD law u = k_p (N q_d - theta) - k_v theta_dot (torque k_m u), gains of Table 9.4 (Table 9.5 for
Fig 9.12). Before the motion the arm settles for T_SETTLE under gravity at the start posture, so
the curves show the motion's effect, not the release of an undeformed arm.
"""
import numpy as np

import flexdyn
from flexdyn.experiments import _common as C

DQ, T_MOVE = 0.5, 0.5
Q0 = np.zeros(3)  # motors 1-3 (rad): upper arm and rod vertical, crank back, forearm forward
T_SETTLE = 0.3


class Arm:
    """A Table 9.4 / 9.5 arm: the compliant graph, its rigid-loop model and end-effector kinematics."""

    def __init__(self, file):
        self.model = flexdyn.load_closed_link_urdf(flexdyn.models_dir() / file)
        self.rigid = flexdyn.RigidLoopModel(self.model)
        self.data = flexdyn.RigidLoopData(self.rigid)
        self.ee = self.rigid.frame[self.model.frame_index("end_effector")]
        self.N = np.array([j.params.gear_ratio for j in self.model.joints if j.active])
        self.km = np.array([j.params.motor_constant for j in self.model.joints if j.active])
        self._q = np.zeros(self.rigid.nq)

    def rigid_configuration(self, motors):
        q = self._q.copy()
        q[self.rigid.actuated] = motors
        self._q = flexdyn.assemble(self.rigid, self.data, q).q  # continuation from the last solution
        return self._q

    def rigid_tool(self, motors):
        """End-effector position of the rigid arm at motor-side joint angles (one row per time)."""
        out = []
        for m in np.atleast_2d(motors):
            q = self.rigid_configuration(m)
            d = self.rigid.tree.create_data()
            flexdyn.forward_kinematics(self.rigid.tree, d, q)
            out.append(flexdyn.frame_placement(self.rigid.tree, d, self.ee)[:3, 3])
        return np.array(out)

    def tool(self, Q):
        """End-effector position of the compliant arm for the configurations q in the rows of Q."""
        v0 = np.zeros(self.model.nv)
        return np.array([flexdyn.closed_link_frame_placement(self.model, flexdyn.unpack_closed_link_state(self.model, q, v0),
                                                             "end_effector")[:3, 3] for q in Q])

    def settled_state(self, rtol):
        """(q, v) of the arm released undeformed at Q0 and held there by the PD law for T_SETTLE."""
        q = self.rigid_configuration(Q0)
        x0 = flexdyn.undeformed_closed_link_state(self.rigid, self.data, q)
        hold = flexdyn.PointToPointTrajectory(Q0, Q0, 1.0, "second_degree")
        pd = flexdyn.PDController(self.model, hold)
        r = flexdyn.simulate(self.model, x0, np.array([0.0, T_SETTLE]), pd, rtol=rtol, atol=rtol * 1e-3)
        return r.q[-1], r.v[-1]

    def run(self, t, rtol=1e-7):
        traj = flexdyn.PointToPointTrajectory(Q0, Q0 + DQ, T_MOVE, "second_degree")
        pd = flexdyn.PDController(self.model, traj)
        q0, v0 = self.settled_state(rtol)
        res = flexdyn.simulate(self.model, q0, v0, t, pd, rtol=rtol, atol=rtol * 1e-3)
        return traj, res

    def rotor_angles(self, Q):
        """Motor-side angles theta / N from the configurations q in the rows of Q."""
        nl, nr = self.model.nlinks, self.model.nrotors
        return Q[:, 7 * nl:7 * nl + nr] / self.N


def main():
    args, out = C.parse_args(__doc__, "out/seed_ch9")
    t_end = 0.6 if args.quick else 1.0
    t = np.linspace(0.0, t_end, 121 if args.quick else 501)
    prog = C.Progress(4, "seed ch. 9")
    plt = C.pyplot()
    written = []

    arm = Arm("seed_closed_link_3dof.urdf")
    traj, res = arm.run(t)
    prog.step("Table 9.4 arm")
    desired = np.array([traj(tk)[0] for tk in t])
    h = arm.tool(res.q)
    h_d = arm.rigid_tool(desired)
    h_s = arm.rigid_tool(arm.rotor_angles(res.q))
    e_act = 1e3 * np.linalg.norm(h - h_d, axis=1)
    e_sen = 1e3 * np.linalg.norm(h_s - h_d, axis=1)
    prog.step("kinematics")

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, e_act)
    ax.set(xlabel="time (s)", ylabel="positioning error |h - h_d| (mm)",
           title="Fig 9.9: end-effector positioning error (Table 9.4)")
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig9_9_positioning_error.png", written)

    fig, ax = plt.subplots(figsize=(7, 4))
    for k, lab in ((0, "x"), (1, "y"), (2, "z")):
        ax.plot(t, 1e3 * (h - h_s)[:, k], label=lab)
    ax.set(xlabel="time (s)", ylabel="h - h_sensors (mm)",
           title="Fig 9.10: deformation error the actuator sensors cannot see")
    ax.legend()
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig9_10_unseen_error.png", written)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, e_act, label="actual |h - h_d|")
    ax.plot(t, e_sen, "--", label="estimated from actuator-axis sensors |h_s - h_d|")
    ax.set(xlabel="time (s)", ylabel="positioning error (mm)",
           title="Fig 9.11: error estimated by the actuator-axis sensors")
    ax.legend()
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig9_11_sensor_estimated_error.png", written)

    variants, torques = {}, {}
    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    for ax, (key, file, title) in zip(axes, [
            ("soft", "seed_closed_link_3dof_soft.urdf", "(a) small stiffness, large damping"),
            ("stiff", "seed_closed_link_3dof_stiff.urdf", "(b) large stiffness, small damping")]):
        v = Arm(file)
        _, rv = v.run(t)
        tau = torques[key] = rv.u * v.km * v.N
        for j in range(3):
            ax.plot(t, tau[:, j] / 100, label=f"joint {j + 1}")
        ax.set(ylabel="torque (x 100 N m)", title=title)
        ax.grid(alpha=0.3)
        ax.legend()
        hv = v.tool(rv.q)
        variants[key] = {"model": f"models/{file}", "max_torque_Nm": np.abs(tau).max(axis=0),
                         "max_torque_rate_ripple_Nm": np.abs(np.diff(tau, 2, axis=0)).max(axis=0),
                         "max_positioning_error_mm": float(1e3 * np.linalg.norm(hv - v.rigid_tool(desired), axis=1).max()),
                         "cvode_steps": rv.stats.steps}
        prog.step(key)
    for j in range(3):
        axes[2].plot(t, torques["soft"][:, j] - torques["stiff"][:, j], label=f"joint {j + 1}")
    axes[2].set(ylabel="(a) - (b) (N m)", title="the elastic part: soft minus stiff arm")
    axes[2].grid(alpha=0.3)
    axes[2].legend()
    axes[0].set_title("Fig 9.12: torque curves under various joint elasticity\n" + axes[0].get_title())
    axes[-1].set_xlabel("time (s)")
    C.save(fig, out, "fig9_12_torque_soft_vs_stiff.png", written)
    prog.done()

    summary = {
        "model": "models/seed_closed_link_3dof.urdf (Table 9.4); Table 9.5 variants for Fig 9.12",
        "motion": {"q0_rad": Q0, "dq_rad": DQ, "duration_s": T_MOVE, "profile": "second_degree",
                   "settle_s": T_SETTLE, "t_end_s": float(t[-1])},
        "controller": "PD on rotor angles u = k_p (N q_d - theta) - k_v theta_dot, torque k_m u",
        "integrator": {"method": "cvode", "rtol": 1e-7, "stats": C.stats_dict(res.stats)},
        "max_actual_error_mm": float(e_act.max()),
        "max_sensor_estimated_error_mm": float(e_sen.max()),
        "max_unseen_error_mm": float(1e3 * np.linalg.norm(h - h_s, axis=1).max()),
        "final_actual_error_mm": float(e_act[-1]),
        "variants": variants,
        "max_torque_difference_soft_minus_stiff_Nm": np.abs(torques["soft"] - torques["stiff"]).max(axis=0),
        "plots": written,
    }
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
