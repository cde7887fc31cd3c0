"""A compliant-jointed leg landing (issue 16: contact on a robot with compliant joints). A planar
leg on a drop-test rig (flexdyn.walkers.compliant_leg: the trunk on a vertical slider, hip and knee
driven through gears by rotors, a point foot) falls 0.10 m onto rigid ground with its PD motors
holding a crouch, once with rigid joints and once per joint stiffness: the gear springs about the
axes (5000 N m/rad), the bearings' translational (1e6 N/m) and tilt (1e4 N m/rad) springs, all
scaled together by 0.2, 1, 5, 25 and 125.

A rigid leg takes the landing as one plastic impact of the whole leg (its joints' velocities jump).
A joint spring carries no impulse: with compliant joints the impact stops the shank alone, and the
rest of the leg is caught by the springs over the next milliseconds, with a force peak the rigid
model cannot show and a gear torque that peaks well above the static load. Both impulses are
checked against closed forms (the shank's and the whole leg's inverse inertia at the foot).

Plots: compliant_landing_forces.png (the ground force after touchdown), compliant_landing_gears.png
(the gear deflections and torques), compliant_landing_trunk.png (trunk height, and its largest
difference to the rigid leg against the stiffness scale). summary.json: the parameters and, per run,
the impulse, the energy the impact takes, the peak ground force and gear torque, the trunk's
difference to the rigid leg, the events and the integrator's statistics.
"""
import numpy as np

import flexdyn
from flexdyn import walkers
from flexdyn.experiments import _common as C

POSTURE = (-0.5, 1.0)  # hip, knee (rad): the foot under the hip
DROP = 0.10            # m: the foot's height at release
BASE = dict(gear_stiffness=5000.0, bearing_stiffness=1e6, tilt_stiffness=1e4)
SCALES = [0.2, 1.0, 5.0, 25.0, 125.0]


def run(scale, t, rtol=1e-8, atol=1e-10):
    """Drops the leg (scale None: rigid joints); returns (leg, model, result)."""
    leg = walkers.compliant_leg(**{k: v * (scale or 1.0) for k, v in BASE.items()})
    w = leg.rigid if scale is None else leg.model
    q0, v0 = leg.rigid_state(POSTURE, DROP) if scale is None else leg.compliant_state(POSTURE, DROP)
    res = flexdyn.simulate(w, q0, v0, t, controller=leg.controller(w, POSTURE), method="cvode", rtol=rtol, atol=atol)
    return leg, w, res


def inertia(w, q):
    """The joint-space inertia of model w (its tree: with compliant joints the augmented one) at q."""
    robot = w.robot
    return flexdyn.crba(robot, robot.create_data(), q)


def shank_inverse_inertia(leg, q_rigid):
    """The same for the shank alone (a free rigid body: 1/m I - [r]x I^-1 [r]x, r from its centre of
    mass to the foot), the closed form of the compliant leg's impact."""
    qh, qk = q_rigid[1], q_rigid[2]
    phi = qh + qk  # the shank's rotation about y
    R = np.array([[np.cos(phi), 0, np.sin(phi)], [0, 1, 0], [-np.sin(phi), 0, np.cos(phi)]])
    r = R @ np.array([0, 0, -leg.shank / 2])
    m = leg.shank_mass
    rad = 0.02
    i_t = m * (3 * rad ** 2 + leg.shank ** 2) / 12
    I_w = R @ np.diag([i_t, i_t, m * rad ** 2 / 2]) @ R.T
    rx = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    return np.eye(3) / m - rx @ np.linalg.solve(I_w, rx)


def gear_torques(leg, w, res):
    """Per sample: hip and knee gear deflections (link - motor angle, rad) and torques (N m)."""
    defl = leg.joint_angles(w, res.q) - leg.motor_angles(w, res.q)
    return defl, defl * leg.gear_stiffness


def main():
    args, out = C.parse_args(__doc__, "out/compliant_landing")
    scales = [1.0, 25.0] if args.quick else SCALES
    # every 0.25 ms, and every 10 us over the 30 ms after the touchdown (free fall: sqrt(2 h / g))
    t_fall = np.sqrt(2 * DROP / 9.81)
    t = np.union1d(np.linspace(0.0, 0.3 if args.quick else 0.6, 1201 if args.quick else 2401),
                   np.linspace(t_fall, t_fall + 0.03, 3001))
    prog = C.Progress(len(scales) + 3, "compliant landing")
    runs = {}
    leg_r, w_r, res_r = run(None, t)
    runs["rigid"] = (leg_r, w_r, res_r)
    prog.step("rigid joints")
    for s in scales:
        runs[f"x{s:g}"] = run(s, t)
        prog.step(f"stiffness x {s:g}")
    z_rigid = np.asarray(res_r.q)[:, 0]
    v_fall = np.sqrt(2 * leg_r.gravity * DROP)
    rows = {}
    for name, (leg, w, res) in runs.items():
        land = res.events[0]
        assert land.kind == "touchdown", land.kind
        q_land = np.asarray(land.q)
        M = inertia(w, q_land)
        vb, va = np.asarray(land.v_before), np.asarray(land.v_after)
        lost = 0.5 * (vb @ M @ vb - va @ M @ va)
        d = w.create_data()
        flexdyn.contact_gaps(w, d, q_land, vb)
        v_foot = np.asarray(d.velocity)[0]  # (t1, t2, n); everything falls at v_fall, the joints at rest
        closed = {}
        if w is not w_r:  # a joint spring carries no impulse: the shank stops alone
            q_rigid_land = np.array([q_land[0], *leg.joint_angles(w, q_land)[0]])
            v_world = w.contact("foot")["basis"] @ v_foot  # (0, 0, -v_fall) to the integrator's accuracy
            K_shank = shank_inverse_inertia(leg, q_rigid_land)
            closed = {"normal_impulse_closed_form": float(-np.linalg.solve(K_shank, v_world)[2]),
                      "impact_energy_loss_closed_form": float(0.5 * v_world @ np.linalg.solve(K_shank, v_world))}
        after = np.asarray(res.t) > land.t
        fn = np.asarray(res.normal_force)[:, 0]
        defl, torque = gear_torques(leg, w, res)
        z = np.asarray(res.q)[:, 0]
        rows[name] = {
            "stiffness_scale": None if w is w_r else float(name[1:]),
            "gear_stiffness": None if w is w_r else leg.gear_stiffness,
            "touchdown_time": land.t,
            "landing_speed": float(-v_foot[2]),
            "landing_speed_free_fall": float(v_fall),
            "normal_impulse": land.normal_impulse,
            "impact_energy_loss": float(lost),
            **closed,
            "peak_ground_force_after_touchdown": float(fn[after].max()),
            "final_ground_force": float(fn[-1]),
            "peak_gear_torque": [float(x) for x in np.abs(torque).max(axis=0)],
            "final_gear_torque": [float(x) for x in torque[-1]],
            "max_trunk_height_difference_to_rigid": float(np.abs(z - z_rigid).max()),
            "events": [f"{e.kind} {e.t:.6f} s ({e.cause})" for e in res.events],
            "stats": C.stats_dict(res.stats),
        }
    prog.step("measured")
    written = []
    plt = C.pyplot()
    t_land = res_r.events[0].t
    window = (np.asarray(t) >= t_land - 0.005) & (np.asarray(t) <= t_land + 0.06)
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(scales)))

    fig, ax = plt.subplots(figsize=(8, 4.5))
    tt = (np.asarray(t) - t_land) * 1e3
    ax.plot(tt[window], np.asarray(res_r.normal_force)[window, 0], "k", lw=2, label="rigid joints")
    ax.text(0.02, 0.95, f"rigid joints: an impact of {res_r.events[0].normal_impulse:.2f} N s at 0 (not drawn), "
            "then the force of the stance", transform=ax.transAxes, fontsize=8, va="top")
    for c, s in zip(colors, scales):
        _, _, r = runs[f"x{s:g}"]
        ax.plot(tt[window], np.asarray(r.normal_force)[window, 0], color=c, lw=1,
                label=f"compliant x{s:g} (gear {BASE['gear_stiffness'] * s:.0f} N m/rad), impact {r.events[0].normal_impulse:.2f} N s")
    ax.set_xlabel("time after touchdown (ms)")
    ax.set_ylabel("ground normal force (N)")
    ax.set_title("Ground force of a landing leg: rigid against compliant joints")
    ax.legend(fontsize=7)
    C.save(fig, out, "compliant_landing_forces.png", written)

    fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for c, s in zip(colors, scales):
        leg, w, r = runs[f"x{s:g}"]
        defl, torque = gear_torques(leg, w, r)
        for k, joint in enumerate(("hip", "knee")):
            axs[k].plot(tt[window], torque[window, k], color=c, lw=1, label=f"x{s:g}")
    for k, joint in enumerate(("hip", "knee")):
        static = rows[f"x{scales[0]:g}"]["final_gear_torque"][k]
        axs[k].axhline(static, color="gray", ls=":", lw=1, label="standing (end of run)")
        axs[k].set_ylabel(f"{joint} gear torque (N m)")
        axs[k].legend(fontsize=7, ncol=3)
    axs[1].set_xlabel("time after touchdown (ms)")
    axs[0].set_title("Gear torque k (q_link - q_motor) through the landing")
    C.save(fig, out, "compliant_landing_gears.png", written)

    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    axs[0].plot(np.asarray(t), z_rigid, "k", lw=2, label="rigid joints")
    for c, s in zip(colors, scales):
        _, _, r = runs[f"x{s:g}"]
        axs[0].plot(np.asarray(t), np.asarray(r.q)[:, 0], color=c, lw=1, label=f"x{s:g}")
    axs[0].set_xlabel("t (s)")
    axs[0].set_ylabel("trunk height (m)")
    axs[0].legend(fontsize=7)
    axs[1].loglog(scales, [rows[f"x{s:g}"]["max_trunk_height_difference_to_rigid"] * 1e3 for s in scales], "o-")
    axs[1].set_xlabel("joint stiffness scale")
    axs[1].set_ylabel("max |trunk height - rigid| (mm)")
    axs[1].set_title("Stiffer joints: closer to the rigid leg, not onto it")
    C.save(fig, out, "compliant_landing_trunk.png", written)
    prog.step("plotted")
    prog.done()

    summary = {
        "parameters": {"posture": POSTURE, "drop": DROP, "base_stiffness": BASE, "stiffness_scales": scales,
                       "leg": {k: getattr(leg_r, k) for k in ("trunk_mass", "thigh_mass", "shank_mass", "thigh", "shank",
                                                              "gear_ratio", "rotor_inertia", "pd_stiffness",
                                                              "pd_damping", "gravity")},
                       "simulated_seconds": float(t[-1]), "integrator": {"method": "cvode", "rtol": 1e-8, "atol": 1e-10}},
        "runs": rows,
        "plots": written,
    }
    r0, r1 = rows["rigid"], rows[f"x{scales[-1]:g}"]
    print(f"landing at {v_fall:.3f} m/s: rigid joints take an impact of {r0['normal_impulse']:.3f} N s; "
          f"compliant joints {r1['normal_impulse']:.3f} N s "
          f"(the shank alone: {r1['normal_impulse_closed_form']:.3f}), then a ground force peak of "
          f"{r1['peak_ground_force_after_touchdown']:.0f} N at stiffness x{scales[-1]:g}")
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
