"""Seed ch. 8 (Figs 8.5-8.8): the Table 8.2 arm under the seed's per-joint PD control (Fig 8.4)
moves every joint 0.5 rad in 1 s on the 2nd-degree acceleration curve; forward dynamics of the
small-deformation model integrated by CVODE.

- Fig 8.5: actual positioning error of the tool versus the error the joint-angle sensors report.
- Fig 8.6: the part the sensors cannot see (actual - sensed tool position), per axis.
- Fig 8.7: link-side motor torque of the compliant arm versus the rigid arm's torque.
- Fig 8.8: joint-2 torque with backlash 0, 5e-5, 2e-4 and 5e-4 rad on every joint.
- (not in the seed) the same motion integrated on the exact finite-rotation model
  (simulate on sm.compliant): its tool error beside the small-deformation model's, and their difference.
- (not in the seed) motion_deformation_x100.html: the motion in 3-D with the joint deformations
  magnified 100 times (flexdyn.viz; a self-contained page that opens in any browser).

PD law u = k_m (k_p N (q_d - q) + k_v N (q_dot_d - q_dot)) on motor-side angles (SPEC §1.4 (r))
with the rigid arm's gravity torques at q_d as feed-forward. The seed's reconstructed law damps
-k_v N q_dot alone; with the Table 8.2 gains that arm lags its reference by k_v / k_p ~ 0.6 s and
sags under gravity without the feed-forward: both effects are reported in summary.json, and the
plots use the feed-forward version so that the deformation effects are visible. The rigid model of
Fig 8.7 is the same arm with every stiffness x 1e4 under the same controller (the rigid limit,
converging like 1/K).
"""
import numpy as np

import flexdyn
from flexdyn.experiments import _common as C

Q0 = np.array([0.0, -0.6, 1.2, 0.0, 0.5, 0.0])  # start configuration (rad), an elbow-up pose
DQ, T_MOVE, T_END = 0.5, 1.0, 1.5


def run(sm, q0, t, rtol=1e-8, gravity_compensation=True, velocity_feedforward=True):
    traj = flexdyn.PointToPointTrajectory(q0, q0 + DQ, T_MOVE, "second_degree")
    pd = flexdyn.PDController(sm, traj, gravity_compensation=gravity_compensation,
                              velocity_feedforward=velocity_feedforward)
    x0 = flexdyn.static_deflection(sm, q0).q
    res = flexdyn.simulate(sm, x0, np.zeros(sm.nx), t, pd, rtol=rtol, atol=rtol * 1e-3)
    return traj, res


def backlash_case(backlash, t_end, outputs):
    """Fig 8.8's case (a flexdyn.sweep case): link-side torques with `backlash` on every joint."""
    _, smb = C.seed_arm("8.2", backlash=backlash)
    _, rb = run(smb, Q0, np.linspace(0.0, t_end, outputs))
    return {"tau": rb.u * C.gear_ratios(smb), "steps": rb.stats.steps}


def stiffer(p, factor):
    p.K_t = np.asarray(p.K_t) * factor
    p.K_r = np.asarray(p.K_r) * factor
    p.B_t = np.asarray(p.B_t) * np.sqrt(factor)
    p.B_r = np.asarray(p.B_r) * np.sqrt(factor)
    return p


def main():
    args, out = C.parse_args(__doc__, "out/seed_ch8")
    t = np.linspace(0.0, 0.4 if args.quick else T_END, 201 if args.quick else 1501)
    backlashes = [0.0, 5e-5, 2e-4, 5e-4]
    prog = C.Progress(4, "seed ch. 8")
    plt = C.pyplot()
    written = []
    cm, sm = C.seed_arm("8.2")
    N = C.gear_ratios(sm)

    # static error under gravity with the plain PD law (no feed-forward)
    t_static = np.array([0.0, 0.5 if args.quick else 2.0])
    _, plain = run(sm, Q0, t_static, gravity_compensation=False, velocity_feedforward=False)
    static_error = float(np.abs(plain.q[-1, 0::7] - Q0).max())
    traj_s, seed_law = run(sm, Q0, t, velocity_feedforward=False)
    lag_error = float(1e3 * np.linalg.norm(C.tool_poses(sm, seed_law.q)[0] - C.desired_tool_positions(sm, traj_s, t),
                                           axis=1).max())
    prog.step("the seed's law: static sag and lag")

    traj, res = run(sm, Q0, t)
    prog.step("PD with gravity feed-forward")
    actual, sensed, orient = C.tool_poses(sm, res.q)
    desired = C.desired_tool_positions(sm, traj, t)
    e_act = 1e3 * np.linalg.norm(actual - desired, axis=1)
    e_sen = 1e3 * np.linalg.norm(sensed - desired, axis=1)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, e_act, label="actual |h - h_d|")
    ax.plot(t, e_sen, "--", label="estimated from joint sensors |ĥ - h_d|")
    ax.set(xlabel="time (s)", ylabel="tool positioning error (mm)", title="Fig 8.5: actual vs sensor-estimated error")
    ax.legend()
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig8_5_positioning_error.png", written)

    fig, ax = plt.subplots(figsize=(7, 4))
    for k, lab in enumerate("xyz"):
        ax.plot(t, 1e3 * (actual - sensed)[:, k], label=f"{lab}")
    ax.set(xlabel="time (s)", ylabel="actual - sensed tool position (mm)",
           title="Fig 8.6: deformation error the sensors miss")
    ax.legend()
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig8_6_deformation_error.png", written)
    animations = []  # the motion in 3-D, deformation x 100 (flexdyn.viz; opens in a browser)
    C.animation(sm, res, out, "motion_deformation_x100.html", animations, deformation_scale=100.0)

    # the exact finite-rotation model under the same controller
    # (one CompliantModel object for the controller and simulate: sm.compliant is a new copy each time)
    cm_exact = sm.compliant
    pd_exact = flexdyn.PDController(cm_exact, traj, gravity_compensation=True, velocity_feedforward=True)
    x0 = flexdyn.static_deflection(sm, Q0).q
    qe, ve = flexdyn.small_to_exact_state(sm, x0, np.zeros(sm.nx))
    exact = flexdyn.simulate(cm_exact, qe, ve, t, pd_exact, rtol=1e-8, atol=1e-11)
    actual_exact = np.array([flexdyn.end_effector_error(cm_exact, q, "tool")["actual"][:3, 3]
                             for q in exact.q])
    e_exact = 1e3 * np.linalg.norm(actual_exact - desired, axis=1)
    model_gap_um = 1e6 * np.linalg.norm(actual_exact - actual, axis=1)
    prog.step("the exact model")
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    axes[0].plot(t, e_act, label="small-deformation model")
    axes[0].plot(t, e_exact, "--", label="exact model (simulate on sm.compliant)")
    axes[0].set(ylabel="tool positioning error (mm)", title="The ch. 8 motion on both formulations")
    axes[0].legend()
    axes[1].plot(t, model_gap_um)
    axes[1].set(xlabel="time (s)", ylabel="|tool exact - tool small| (µm)")
    for ax in axes:
        ax.grid(alpha=0.3)
    C.save(fig, out, "exact_vs_small_model.png", written)

    tau_c = res.u * N
    cm_r = flexdyn.CompliantModel(cm.rigid, {j: stiffer(cm.params(j), 1e4) for j in cm.compliant_joints})
    _, rigid = run(flexdyn.SmallDeformationModel(cm_r), Q0, t)
    tau_r = rigid.u * N
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for j, ax in enumerate(axes):
        ax.plot(t, tau_c[:, j], label="compliant (N u)")
        ax.plot(t, tau_r[:, j], "--", label="rigid model (stiffness x 1e4)")
        ax.set(ylabel=f"joint {j + 1} (N m)")
        ax.grid(alpha=0.3)
    axes[0].set_title("Fig 8.7: link-side torque, compliant vs rigid model")
    axes[0].legend()
    axes[-1].set_xlabel("time (s)")
    C.save(fig, out, "fig8_7_torque_compliant_vs_rigid.png", written)

    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    backlash_summary = {}
    prog.step("backlash sweep")
    cases = flexdyn.sweep(backlash_case, {"backlash": backlashes, "t_end": [float(t[-1])], "outputs": [len(t)]},
                          progress=False)
    for _, row in cases.iterrows():
        if isinstance(row["error"], str):
            raise RuntimeError(f"backlash {row['backlash']:g}: {row['error']}")
        b, tau = row["backlash"], row["tau"]
        for j, ax in enumerate(axes):
            ax.plot(t, tau[:, j], label=f"backlash {b:g} rad")
        backlash_summary[f"{b:g}"] = {"max_torque_Nm": np.abs(tau).max(axis=0)[:3],
                                      "cvode_steps": row["steps"],
                                      "max_torque_ripple_vs_no_backlash_Nm": np.abs(tau - tau_c).max(axis=0)[:3]}
    axes[0].set(ylabel="joint 1 torque (N m)", title="Fig 8.8: torque under backlash (every joint)")
    axes[1].set(xlabel="time (s)", ylabel="joint 2 torque (N m)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend()
    C.save(fig, out, "fig8_8_torque_backlash.png", written)
    prog.done()

    summary = {
        "model": "models/seed_elbow_6dof.urdf (Table 8.2), small-deformation mode",
        "motion": {"q0_rad": Q0, "dq_rad": DQ, "duration_s": T_MOVE, "profile": "second_degree", "t_end_s": float(t[-1])},
        "controller": "PD on motor-side angles, Table 8.2 gains, rigid gravity and velocity feed-forward",
        "seed_law_max_tracking_error_mm": lag_error,
        "integrator": {"method": "cvode", "rtol": 1e-8, "stats": C.stats_dict(res.stats)},
        "static_error_without_feedforward_rad": static_error,
        "max_actual_error_mm": float(e_act.max()),
        "max_sensed_error_mm": float(e_sen.max()),
        "max_unseen_deformation_error_mm": float(1e3 * np.linalg.norm(actual - sensed, axis=1).max()),
        "final_actual_error_mm": float(e_act[-1]),
        "max_torque_difference_compliant_minus_rigid_Nm": np.abs(tau_c - tau_r).max(axis=0),
        "exact_model": {"max_actual_error_mm": float(e_exact.max()),
                        "max_tool_difference_exact_minus_small_um": float(model_gap_um.max()),
                        "stats": C.stats_dict(exact.stats)},
        "backlash": backlash_summary,
        "plots": written,
        "animations": animations,
    }
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
