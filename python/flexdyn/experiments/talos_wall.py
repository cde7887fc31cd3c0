"""Seed 003 (issue 16): a floating-base humanoid from a URDF against a wall. Talos (example-robot-data's
talos_full_v2.urdf, 93 kg, nv = 50) stands in its half-sitting posture, soles flat on the ground
(two 6-D contacts), its arms brought forward until both grippers touch a wall 0.50 m ahead (two
point contacts, mu = 0.7, against the plane x = 0.50). Its joints are held by PD servos (K_P 2000
N m/rad, K_D 40 N m s/rad, the rotors' reflected inertia 0.1 kg m^2 as armature) with a
contact-consistent gravity feed-forward (the joint torques that hold the start posture with the
soles carrying the weight). The manoeuvre: hold (0-0.3 s), push the wall (0.3-1.3 s: the arms'
targets move the grippers 5 cm into it), push off (1.3-2.0 s: the targets move them 15 cm back, and
the hands leave the wall), stand (to 2.5 s). Every contact's force is reported, the soles' centres
of pressure from their wrenches.

The seed's wall flip (a running approach, a foot on the wall at 1.0 body weight on average and 2.3
at peak, the body rotating over) is out of reach of joint servos on a posture; talos_flip attempts
it with the dual-mass model's motion mapped onto Talos. What this run shows: a 50-dof humanoid in four simultaneous contacts (18 rows), the wall forces a push produces, the
hands' lift-off found as events, and the statics checked (the wall's push balanced by the soles'
friction, the weight by the soles and the hands' friction).

Needs the example-robot-data wheel (pip install example-robot-data), a test and benchmark
reference only. Plots: talos_wall_forces.png (wall and sole forces against time, in body weights),
talos_wall_cop.png (the soles' centres of pressure against their extent). summary.json: the
parameters, the peak and final forces, the lift-off times and the statics' residuals.
"""
import re
import sys

import numpy as np

import flexdyn
from flexdyn.experiments import _common as C
from flexdyn.reference_data import example_robot_data_dir

WALL_X = 0.50
HANDS = {"left": "gripper_left_base_link", "right": "gripper_right_base_link"}
GRIP = {"left": np.array([WALL_X, 0.30, 1.05]), "right": np.array([WALL_X, -0.30, 1.05])}
PHASES = dict(hold=0.3, push=1.3, off=2.0, end=2.5)  # s: the ends of the phases
PUSH, PULL = 0.05, -0.15  # m: the grippers' targets into (+) and away from (-) the wall
GAINS = dict(kp=2000.0, kd=40.0, armature=0.1)
SOLE_HALF_LENGTH = 0.10  # m: Talos' sole reaches about +-0.10 m ahead of and behind its frame


def talos():
    """(Model, half-sitting q) of Talos, the soles on z = 0; SystemExit when example-robot-data is missing."""
    root = example_robot_data_dir()
    if root is None:
        sys.exit("talos_wall: needs the example-robot-data wheel (pip install example-robot-data)")
    m = flexdyn.load_urdf_string((root / "talos_data/robots/talos_full_v2.urdf").read_text(), floating_base=True)
    srdf = (root / "talos_data/srdf/talos.srdf").read_text()
    block = srdf[srdf.index('<group_state name="half_sitting"'):]
    block = block[:block.index("</group_state>")]
    q = flexdyn.neutral(m)
    for name, val in re.findall(r'<joint name="([^"]+)" value="([^"]+)"', block):
        if name == "root_joint":
            q[:7] = [float(x) for x in val.split()]
        else:
            q[m.idx_q[m.joint_id(name) - 1]] = float(val)
    d = m.create_data()
    flexdyn.forward_kinematics(m, d, q)
    q[2] -= flexdyn.frame_placement(m, d, "left_sole_link")[2, 3]
    return m, q


def grip_position(m, d, q, side):
    flexdyn.forward_kinematics(m, d, q)
    return flexdyn.frame_placement(m, d, HANDS[side])[:3, 3]


def reach(m, q0, targets, iters=200):
    """q0 with each arm's shoulder (joints 1, 2) and elbow (4) moved so that its gripper is at its
    target (damped Gauss-Newton on finite differences)."""
    d = m.create_data()
    q = q0.copy()
    for side, target in targets.items():
        js = [m.idx_q[m.joint_id(f"arm_{side}_{k}_joint") - 1] for k in (1, 2, 4)]
        for _ in range(iters):
            e = target - grip_position(m, d, q, side)
            if np.linalg.norm(e) < 1e-11:
                break
            J = np.zeros((3, 3))
            for c, jq in enumerate(js):
                qp = q.copy()
                qp[jq] += 1e-7
                J[:, c] = (grip_position(m, d, qp, side) - grip_position(m, d, q, side)) / 1e-7
            dq = np.linalg.lstsq(J, e, rcond=None)[0]
            q[js] += dq * min(1.0, 0.1 / np.linalg.norm(dq))
    return q


def gravity_feedforward(cm, q):
    """Joint torques holding q at rest with the soles (contacts 0 and 1, stuck) carrying the weight:
    g = S^T tau + J^T lambda, the base rows g_b = J_b^T lambda solved for the least-norm lambda."""
    robot = cm.robot
    g = flexdyn.rnea(robot, robot.create_data(), q, np.zeros(robot.nv), np.zeros(robot.nv))
    J, _, _ = flexdyn.contact_rows(cm, cm.create_data(), q, np.zeros(robot.nv), ["stick", "stick", "open", "open"])
    lam = np.linalg.lstsq(J[:, :6].T, g[:6], rcond=None)[0]
    tau = g - J.T @ lam
    assert np.abs(tau[:6]).max() < 1e-8 * max(1.0, np.abs(g).max())
    return tau


def sole_cop(cm, q, v, u):
    """Per sole: its centre of pressure along x (m, from its frame) from the contact wrench, at (q, v, u)."""
    cd = cm.create_data()
    modes = ["stick"] * 4
    gaps = flexdyn.contact_gaps(cm, cd, q, v)
    for k in (2, 3):
        if gaps[k] > 1e-6:
            modes[k] = "open"
    try:
        flexdyn.contact_forward_dynamics(cm, cd, q, v, u, modes)
    except flexdyn.Error:
        return np.full(2, np.nan)
    lam = np.asarray(cd.lambda_)
    out = []
    for k in (0, 1):  # the wrench (force; moment) on the sole in its frame: x_cop = -M_y / F_z
        f, mom = lam[6 * k:6 * k + 3], lam[6 * k + 3:6 * k + 6]
        out.append(-mom[1] / f[2] if f[2] > 0 else np.nan)
    return np.array(out)


def main():
    args, out = C.parse_args(__doc__, "out/talos_wall")
    m, q_stand = talos()
    q0 = reach(m, q_stand, GRIP)
    q_push = reach(m, q0, {s: p + [PUSH, 0, 0] for s, p in GRIP.items()})
    q_off = reach(m, q0, {s: p + [PULL, 0, 0] for s, p in GRIP.items()})
    m.armature = np.concatenate([np.zeros(6), np.full(m.nv - 6, GAINS["armature"])])
    cm = flexdyn.ContactModel(m)
    for side in ("left", "right"):
        cm.add_contact(f"{side}_sole", f"{side}_sole_link", type="flat", friction=1.0)
    for side in ("left", "right"):
        cm.add_contact(f"{side}_hand", HANDS[side], normal=[-1, 0, 0], offset=-WALL_X, friction=0.7)
    weight = sum(m.body_mass(i) for i in range(1, m.njoints)) * 9.81
    ff = gravity_feedforward(cm, q0)
    segs = [flexdyn.PointToPointTrajectory(q0[7:], q0[7:], PHASES["hold"]),
            flexdyn.PointToPointTrajectory(q0[7:], q_push[7:], PHASES["push"] - PHASES["hold"]),
            flexdyn.PointToPointTrajectory(q_push[7:], q_off[7:], PHASES["off"] - PHASES["push"])]
    starts = [0.0, PHASES["hold"], PHASES["push"]]

    def desired(t):
        k = 2 if t >= PHASES["push"] else (1 if t >= PHASES["hold"] else 0)
        p = segs[k](min(t - starts[k], 10.0))
        return np.asarray(p[0]), np.asarray(p[1])

    def controller(t, q, v):
        qd, vd = desired(t)
        u = ff.copy()
        u[6:] += GAINS["kp"] * (qd - q[7:]) + GAINS["kd"] * (vd - v[6:])
        return u

    t = np.linspace(0.0, PHASES["end"], 126 if args.quick else 251)
    prog = C.Progress(3, "talos wall")
    res = flexdyn.simulate(cm, q0, np.zeros(m.nv), t, controller, method="cvode", rtol=1e-7, atol=1e-9)
    prog.step("simulated")
    q, v, u = np.asarray(res.q), np.asarray(res.v), np.asarray(res.u)
    fn, ft = np.asarray(res.normal_force), np.asarray(res.tangential_force)
    cop = np.array([sole_cop(cm, q[i], v[i], u[i]) for i in range(len(t))])
    prog.step("forces")
    # the statics at the end of the push (everything slow): horizontal and vertical force balance
    i_push = int(np.searchsorted(t, PHASES["push"] - 1e-9))
    wall = fn[i_push, 2:].sum()                      # the wall pushes along -x
    soles_x = ft[i_push, 0] + ft[i_push, 2]          # the soles' friction along +x (t1 = x)
    # the hands' friction on the wall, its vertical part from the wall plane's basis [t1 t2 n]
    B = np.asarray(cm.contact("left_hand")["basis"])
    hands_z = sum(ft[i_push, 2 * k] * B[2, 0] + ft[i_push, 2 * k + 1] * B[2, 1] for k in (2, 3))
    vertical = fn[i_push, 0] + fn[i_push, 1] + hands_z
    lifts = [e.t for e in res.events if e.kind == "lift_off" and e.contact_name.endswith("hand")]
    lifts_off = [x for x in lifts if x > PHASES["push"]]
    written = []
    plt = C.pyplot()
    fig, axs = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for k, name in enumerate(("left hand", "right hand")):
        axs[0].plot(t, fn[:, 2 + k] / weight, lw=1.2, label=f"{name}: wall normal force")
    axs[0].set_ylabel("force / body weight")
    axs[0].legend(fontsize=8)
    for k, name in enumerate(("left sole", "right sole")):
        axs[1].plot(t, fn[:, k] / weight, lw=1.2, label=f"{name}: normal force")
    axs[1].set_ylabel("force / body weight")
    axs[1].set_xlabel("t (s)")
    axs[1].legend(fontsize=8)
    for a in axs:
        for x in PHASES.values():
            a.axvline(x, color="gray", ls=":", lw=0.8)
    axs[0].set_title("Talos pushing a wall and pushing off (hold | push | push off | stand)")
    C.save(fig, out, "talos_wall_forces.png", written)
    fig, ax = plt.subplots(figsize=(9, 3.5))
    for k, name in enumerate(("left sole", "right sole")):
        ax.plot(t, cop[:, k] * 100, lw=1.2, label=name)
    ax.axhspan(-SOLE_HALF_LENGTH * 100, SOLE_HALF_LENGTH * 100, color="0.9", label="the sole (about)")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("centre of pressure x (cm)")
    ax.legend(fontsize=8)
    C.save(fig, out, "talos_wall_cop.png", written)
    prog.step("plotted")
    prog.done()
    summary = {
        "parameters": {"robot": "talos_data/robots/talos_full_v2.urdf (example-robot-data)", "wall_x": WALL_X,
                       "grip_targets": {s: p.tolist() for s, p in GRIP.items()}, "phases": PHASES,
                       "push": PUSH, "pull": PULL, "gains": GAINS, "hand_friction": 0.7, "sole_friction": 1.0,
                       "integrator": {"method": "cvode", "rtol": 1e-7, "atol": 1e-9}},
        "body_weight_N": weight,
        "peak_wall_force_bw": float(fn[:, 2:].sum(axis=1).max() / weight),
        "wall_force_end_of_push_bw": float(wall / weight),
        "statics_end_of_push": {"wall_push_N": float(wall), "soles_friction_x_N": float(soles_x),
                                "vertical_support_over_weight": float(vertical / weight)},
        "hand_lift_off_times_after_push": lifts_off,
        "sole_cop_range_m": [float(np.nanmin(cop)), float(np.nanmax(cop))],
        "cop_inside_soles": bool(np.nanmax(np.abs(cop)) < SOLE_HALF_LENGTH),
        "cop_outside_soles_from_s": float(t[np.nonzero(np.abs(cop).max(axis=1) >= SOLE_HALF_LENGTH)[0][0]])
        if np.nanmax(np.abs(cop)) >= SOLE_HALF_LENGTH else None,
        "events": [f"{e.kind} {e.contact_name} {e.t:.4f} s ({e.cause})" for e in res.events],
        "stats": C.stats_dict(res.stats),
        "flip": "attempted by flexdyn.experiments.talos_flip",
        "plots": written,
    }
    print(f"Talos pushes the wall with up to {summary['peak_wall_force_bw']:.2f} body weights "
          f"({wall:.0f} N at the end of the push, balanced by {soles_x:.0f} N of sole friction); "
          f"hands leave the wall at {', '.join(f'{x:.3f}' for x in lifts_off) or 'never'} s")
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
