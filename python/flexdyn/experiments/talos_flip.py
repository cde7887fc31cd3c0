"""Seed 003 (issue 16): Talos attempts the wall flip. The dual-mass model's flip (wall_flip, which
lands upright) is mapped onto Talos (example-robot-data's talos_full_v2.urdf, 93 kg, nv = 50) in its
sagittal plane and tracked through Talos' own dynamics, to see how far a real humanoid's body gets
with that motion and what it lacks.

The mapping: the dual-mass waist is Talos' hip pitch axis, its upper body Talos' pelvis (with torso,
arms and head held in the half-sitting posture), its leg of length l the hip-to-ankle line of the
right leg (l times the straight leg's 0.705 m, bent at the knee by the law of cosines), its foot point
the right ankle. On the wall the right sole is pressed flat against it (a 6-D flat contact, the sole's
equivalent moment of seed §3.2.3 included) and the ankle turns so that the leg follows the dual-mass
leg's angle theta(t) from its simulation; the pelvis then turns as the dual-mass trunk does. The left
leg copies the right with its hip 0.4 rad further extended (it trails, off the wall). In flight both
legs track the dual-mass tuck and opening (feet square to the legs), the hip pitch held inside
[-2.0, 0.6] rad (Talos' range is [-2.1, 0.7]; the dual-mass tuck folds the trunk onto the legs, 3.2
rad). Every one of Talos' 44 joints is tracked by output following through the constrained dynamics
(K_P 400 s^-2, critically damped; ideal actuators: no torque limit), the wall's flat contact lifts
off when its normal force reaches zero, the feet land as point contacts; the run ends when both feet
are down (or a joint's tracking fails). The approach, touchdown height and wall friction are the
dual-mass flip's (walkers.WallFlipPlan, mu = 1.585).

Reported: the wall's force and moment (its centre of pressure on the sole), the lift-off, the
pelvis' pitch against the dual-mass trunk's, the turn reached when a foot touches the ground, the
head's height then, the joint torques against Talos' effort limits, and what is missing. Checked:
over the flight the angular momentum about the centre of mass (from the base rows of M v) stays
constant and the centre of mass falls at g; over the stance the wall's impulse equals the change of
momentum less gravity's.

Needs the example-robot-data wheel (pip install example-robot-data), a test and benchmark reference
only. Plots: talos_flip_stick.png (the sagittal stick figure every 40 ms), talos_flip_pitch.png
(pelvis pitch and dual-mass trunk angle, angular momentum), talos_flip_forces.png (wall force in body
weights, centre of pressure), talos_flip_torques.png (peak joint torque over the effort limit).
summary.json: the parameters, the figures above and the checks.
"""
import re
from types import SimpleNamespace

import numpy as np

import flexdyn
from flexdyn import walkers
from flexdyn.experiments import _common as C
from flexdyn.experiments import wall_flip as WF
from flexdyn.experiments.talos_wall import talos

THIGH, SHANK = 0.38, 0.325        # m: Talos' hip-knee and knee-ankle distances (talos_full_v2.urdf)
HIP_RANGE = (-2.0, 0.6)           # rad: the hip pitch tracked inside Talos' [-2.1, 0.7]
LEFT_OFFSET = 0.4                 # rad: the trailing left leg's hip, more extended than the right's
GAIN = 400.0                      # K_P (s^-2); K_D = 2 sqrt(K_P)
SOLE = {"x": (-0.10, 0.10), "y": (-0.065, 0.065)}  # m: about the extent of Talos' sole around its frame
HEAD_RADIUS = 0.15                # m: the head's reach around head_2_link's origin (its contact with the ground)
KNOT = 0.005                      # s: the desired joint trajectories' spline knots
LEGS = [f"leg_{s}_{j}_joint" for s in ("left", "right") for j in range(1, 7)] + ["torso_1_joint", "torso_2_joint"]


def knee(l):
    """(knee angle, the hip-ankle line's angle from the thigh) for a hip-ankle distance l (THIGH + SHANK) (at most 0.99 of it)."""
    d = min(l, 0.99) * (THIGH + SHANK)
    k = np.arccos(np.clip((d * d - THIGH ** 2 - SHANK ** 2) / (2 * THIGH * SHANK), -1.0, 1.0))
    return k, np.arctan2(SHANK * np.sin(k), THIGH + SHANK * np.cos(k))


def _soft_clip(x, lo, hi, w=0.1):
    """x held inside [lo, hi] smoothly (softplus corners w wide): a hard clip would put kinks in the
    desired trajectory, and the tracking would answer them with torque spikes."""
    y = lo + w * np.logaddexp(0.0, (x - lo) / w)
    return hi - w * np.logaddexp(0.0, (hi - y) / w)


def _set_leg(m, q, side, hip, knee_angle, ankle):
    for j, val in ((1, 0.0), (2, 0.0), (3, hip), (4, knee_angle), (5, ankle), (6, 0.0)):
        q[m.idx_q[m.joint_id(f"leg_{side}_{j}_joint") - 1]] = val


def posture(m, q_ref, l, psi):
    """q_ref with both legs set for the dual-mass leg length l and waist angle psi, the soles square
    to the legs: the hip pitch -psi less the knee's angle, held in HIP_RANGE (the left's LEFT_OFFSET
    further extended)."""
    q = q_ref.copy()
    k, alpha = knee(l)
    hip = -psi - alpha
    _set_leg(m, q, "right", _soft_clip(hip, *HIP_RANGE), k, alpha - k)
    _set_leg(m, q, "left", _soft_clip(hip + LEFT_OFFSET, *HIP_RANGE), k, alpha - k)
    return q


def column(m, joint):
    """The joint's column of S (its entry of u and of v less the base's 6)."""
    return m.idx_v[m.joint_id(joint) - 1] - 6


def _spline(times, rows):
    return flexdyn.SplineTrajectory(np.asarray(times), np.asarray(rows))


def joint_trajectories(m, q_ref, w, dual):
    """The desired joint coordinates (q[7:]) of the phases, (knots, rows), timed from each phase's start: the
    dual-mass flip's simulated (l, psi) mapped by posture(), 'wall' from its touchdown, 'flight' from
    its lift-off, 'landing' from its landing (held after its end)."""
    t, qd = np.asarray(dual.t), np.asarray(dual.q)
    lift, land = WF.phase_times(dual)
    land = t[-1] if land is None else land

    def from_(t0, length):
        knots = np.arange(0.0, length, KNOT)
        rows = [posture(m, q_ref, np.interp(t0 + s, t, qd[:, w.LEG]), np.interp(t0 + s, t, qd[:, w.WAIST]))[7:] for s in knots]
        return knots, np.array(rows)

    return {"wall": from_(0.0, 0.6), "flight": from_(lift, 1.0), "landing": from_(land, 0.5)}


def contact_model(m, wall_x, friction):
    cm = flexdyn.ContactModel(m)
    cm.add_contact("wall", "right_sole_link", type="flat", normal=[-1, 0, 0], offset=-wall_x, friction=friction)
    cm.add_contact("ground_right", "right_sole_link", normal=[0, 0, 1], friction=1.0)
    cm.add_contact("ground_left", "left_sole_link", normal=[0, 0, 1], friction=1.0)
    cm.add_contact("head", "head_2_link", normal=[0, 0, 1], offset=HEAD_RADIUS, friction=1.0)
    return cm


def controller(cm, trajectories):
    """Output following of every joint, except on the wall the right ankle's pitch: it is left free
    (no torque), so the body pivots about the ankle like the dual mass about its foot point and the
    sole presses on the wall without a moment about the ankle's axis."""
    m = cm.robot
    nj = m.nv - 6
    S = np.zeros((m.nv, nj))
    S[6:] = np.eye(nj)
    ankle = column(m, "leg_right_5_joint")
    on_wall = [j for j in range(nj) if j != ankle]
    knots, rows = trajectories["wall"]
    wall = _spline(knots, rows[:, on_wall])
    flight, landing = _spline(*trajectories["flight"]), _spline(*trajectories["landing"])
    phases = [flexdyn.OutputPhase("wall", ["wall"], S.T[on_wall], wall, inputs=on_wall),
              flexdyn.OutputPhase("flight", [], S.T.copy(), flight),
              flexdyn.OutputPhase("land_right", ["ground_right"], S.T.copy(), landing),
              flexdyn.OutputPhase("land_left", ["ground_left"], S.T.copy(), landing)]
    kp = np.full(nj, GAIN)
    return flexdyn.OutputFollowingController(cm, S, phases, kp=kp, kd=2 * np.sqrt(kp))


def _quat_y(a):
    return np.array([0.0, np.sin(a / 2), 0.0, np.cos(a / 2)])


def _rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def start_state(m, q_ref, plan, wall_x, trajectories):
    """(q0, v0): Talos at the dual-mass touchdown, the pelvis pitched as its trunk (theta + psi), the
    right sole flat on the wall (its z axis along -x: the ankle turned from square to the leg) at the
    plan's foot height, moving at the approach and rise speeds."""
    theta = -plan.body_angle
    pitch = theta + plan.waist_angle
    q = q_ref.copy()
    q[7:] = trajectories["wall"][1][0]
    iq = {j: m.idx_q[m.joint_id(f"leg_right_{j}_joint") - 1] for j in (3, 4, 5)}
    q[iq[5]] = -np.pi / 2 - pitch - q[iq[3]] - q[iq[4]]  # the sole's pitch: pelvis + hip + knee + ankle
    q[:3], q[3:7] = 0.0, _quat_y(pitch)
    d = m.create_data()
    flexdyn.forward_kinematics(m, d, q)
    p = flexdyn.frame_placement(m, d, "right_sole_link")[:3, 3]
    q[0], q[2] = wall_x - p[0], plan.foot_height - p[2]
    v = np.zeros(m.nv)
    v[:3] = _rot_y(pitch).T @ np.array([plan.approach_speed, 0.0, plan.rise])  # the free flyer's v is local
    return q, v


def centroidal(m, q, v):
    """(centre of mass, linear momentum, angular momentum about the centre of mass), world axes,
    from the base rows of M(q) v (the whole body's spatial momentum at the base frame, its axes) and
    the centre of mass in the base frame from M's linear-angular block m [c]x."""
    M = np.asarray(flexdyn.crba(m, m.create_data(), q))
    M = np.triu(M) + np.triu(M, 1).T
    mass = M[0, 0]
    mc = M[3:6, 0:3] / mass  # m [c]x / m
    c = np.array([mc[2, 1], mc[0, 2], mc[1, 0]])
    h = M[:6] @ v
    d = m.create_data()
    flexdyn.forward_kinematics(m, d, q)
    X = flexdyn.frame_placement(m, d, "base_link")  # the free flyer's frame
    R, x = X[:3, :3], X[:3, 3]
    return x + R @ c, R @ h[:3], R @ (h[3:6] - np.cross(c, h[:3]))


def pelvis_pitch(q):
    """The pelvis' rotation about +y (rad, unwrapped over the samples; Talos stays in its sagittal plane)."""
    return np.unwrap(2 * np.arctan2(q[:, 4], q[:, 6]))


def run(plan=None, t_end=1.0, dt=1e-3, effort_limits=False):
    """(model, contact model, result, dual-mass (walker, result, desired), stop message or None). A
    run that stops with a SimulationError (both feet down: no phase for that) is run again up to 2 ms
    before the stop. effort_limits: the joint torques clipped to Talos' (the URDF's effort limits,
    flexdyn.SaturatedController)."""
    plan = plan or walkers.WallFlipPlan()
    w, dual, desired, _ = WF.flip(plan)
    m, q_ref = talos()
    cm = contact_model(m, WF.CHOSEN["wall_x"], WF.CHOSEN["friction"])
    traj = joint_trajectories(m, q_ref, w, dual)
    q0, v0 = start_state(m, q_ref, plan, WF.CHOSEN["wall_x"], traj)
    stop = None
    for _ in range(2):
        t = np.arange(0.0, t_end + dt / 2, dt)
        try:
            ctrl = controller(cm, traj)
            if effort_limits:
                ctrl = flexdyn.SaturatedController(ctrl, np.asarray(m.effort_limit))  # the base's entries: inf
            res = flexdyn.simulate(cm, q0, v0, t, controller=ctrl, method="cvode", rtol=1e-7, atol=1e-9)
            return m, cm, res, (w, dual, desired), stop
        except flexdyn.SimulationError as e:
            found = re.search(r"at t = ([0-9.e+-]+) s", str(e))
            if stop is not None or found is None:
                raise
            stop, t_end = str(e), float(found.group(1)) - 2 * dt
    raise AssertionError("unreachable")


def wall_wrench(cm, res, stance):
    """Per stance sample: the wall's wrench on the sole in the sole's axes (force; moment), and its
    force in world axes."""
    m = cm.robot
    cd, d = cm.create_data(), m.create_data()
    q, v, u = np.asarray(res.q), np.asarray(res.v), np.asarray(res.u)
    out, world = [], []
    for k in np.flatnonzero(stance):
        flexdyn.contact_forward_dynamics(cm, cd, q[k], v[k], u[k], ["stick"] + ["open"] * (cm.ncontacts - 1))
        out.append(np.asarray(cd.lambda_)[:6].copy())
        flexdyn.forward_kinematics(m, d, q[k])
        world.append(flexdyn.frame_placement(m, d, "right_sole_link")[:3, :3] @ out[-1][:3])
    return np.array(out).reshape(-1, 6), np.array(world).reshape(-1, 3)


def analyse(m, cm, res, dual_run, stop=None):
    """The attempt's figures (a dict). stop: run()'s message when the run ended at a touchdown that
    has no phase (both feet, or the head): the landing is then the last sample, 2 ms before."""
    w, dual, _ = dual_run
    t, q, v, u = np.asarray(res.t), np.asarray(res.q), np.asarray(res.v), np.asarray(res.u)
    N = np.asarray(res.normal_force)
    mass = sum(m.body_mass(i) for i in range(1, m.njoints))
    bw = mass * 9.81
    lift = next((e.t for e in res.events if e.kind == "lift_off" and e.contact_name == "wall"), None)
    land = next((e for e in res.events if e.kind == "touchdown" and e.contact_name != "wall"), None)
    out = {"body_weight_N": bw, "lift_off": lift,
           "wall_touchdowns": sum(1 for e in res.events if e.kind == "touchdown" and e.contact_name == "wall")}
    stance = (t <= (lift if lift is not None else t[-1])) & (N[:, 0] > 0)
    W, F = wall_wrench(cm, res, stance)
    fz = W[:, 2]
    out["wall_force_mean_bw"] = float(fz.mean() / bw)
    out["wall_force_peak_bw"] = float(fz.max() / bw)
    # friction and centre of pressure where the wall presses with more than a quarter of the weight
    # (they are ratios to the normal force: near the lift-off they grow without bound)
    firm = fz > 0.25 * bw
    ratio = np.hypot(W[:, 0], W[:, 1]) / fz
    out["wall_friction_over_normal_max"] = float(ratio[firm].max())
    over = np.flatnonzero(firm & (ratio > WF.CHOSEN["friction"]))
    out["wall_friction_above_mu_from"] = float(t[stance][over[0]]) if len(over) else None
    Wf = W[firm]
    cop = np.column_stack([-Wf[:, 4] / Wf[:, 2], Wf[:, 3] / Wf[:, 2]])  # x = -M_y / F_z, y = M_x / F_z (sole axes)
    out["centre_of_pressure_x_range"] = [float(cop[:, 0].min()), float(cop[:, 0].max())]
    out["centre_of_pressure_y_range"] = [float(cop[:, 1].min()), float(cop[:, 1].max())]
    out["centre_of_pressure_on_sole"] = bool(SOLE["x"][0] <= cop[:, 0].min() and cop[:, 0].max() <= SOLE["x"][1]
                                             and SOLE["y"][0] <= cop[:, 1].min() and cop[:, 1].max() <= SOLE["y"][1])
    pitch = pelvis_pitch(q)
    out["pelvis_pitch_touchdown_deg"] = float(np.degrees(pitch[0]))
    d = m.create_data()
    at_stop = land is None and stop is not None and "no phase has the closed contacts" in stop
    if at_stop:
        closed = re.search(r"closed contacts \{([^}]*)\}", stop).group(1).replace("'", "")
        land = SimpleNamespace(t=float(t[-1]), q=q[-1], contact_name=closed, cause="the run's last sample: " + stop[:60] + "...")
    if land is not None:
        ql = np.asarray(land.q)
        i = int(np.searchsorted(t, land.t)) - 1  # the last sample before the touchdown: unwrap from it
        pl = pitch[i] + (2 * np.arctan2(ql[4], ql[6]) - pitch[i] + np.pi) % (2 * np.pi) - np.pi
        flexdyn.forward_kinematics(m, d, ql)
        out["landing"] = {"time": land.t, "contact": land.contact_name, "cause": land.cause,
                          "pelvis_pitch_deg": float(np.degrees(pl)), "turn_deg": float(np.degrees(pl - pitch[0])),
                          "head_height": float(flexdyn.frame_placement(m, d, "head_2_link")[2, 3]),
                          "pelvis_height": float(ql[2]), "at_stop": at_stop}
    # the dual mass's turn at its own landing, for comparison
    a_dual = WF.analyse(w, dual)
    out["dual_mass_turn_deg"] = a_dual["landing_state"]["turn_deg"]
    out["dual_mass_lift_off"] = a_dual["lift_off"]
    # joint torques against the effort limits (u: one per joint, in joint order)
    limit = np.asarray(m.effort_limit)[6:]
    U = np.abs(u[:, 6:])
    on = t <= (lift if lift is not None else t[-1])
    peak = U.max(axis=0)
    names = m.joint_names[1:]
    legs = [column(m, n) for n in LEGS]
    out["torque_peak_over_limit_wall"] = float((U[on].max(axis=0) / limit)[legs].max())
    out["torque_peak_over_limit_flight"] = float((U[~on].max(axis=0) / limit)[legs].max()) if (~on).any() else None
    ratio = peak / limit
    worst = np.argsort(-ratio)[:6]
    out["torque_over_limit"] = {names[j]: {"peak_Nm": float(peak[j]), "limit_Nm": float(limit[j]), "ratio": float(ratio[j])}
                                for j in worst}
    out["torque_over_limit_max"] = float(ratio.max())
    out["joints_over_limit"] = int((ratio > 1).sum())
    # the flight: angular momentum about the centre of mass kept, the centre falls at g
    end = land.t if land is not None else t[-1]
    fl = np.flatnonzero((t > lift + 1e-9) & (t < end - 1e-9)) if lift is not None else np.array([], int)
    if len(fl) > 10:
        cen = [centroidal(m, q[k], v[k]) for k in fl]
        H = np.array([c[2] for c in cen])
        z = np.array([c[0][2] for c in cen])
        tf = t[fl] - t[fl][0]
        fit = np.polyfit(tf, z, 2)
        H0 = H[0]
        out["flight"] = {"angular_momentum_takeoff": H0.tolist(), "angular_momentum_y": float(H0[1]),
                         "angular_momentum_relative_drift": float(np.abs(H - H0).max() / np.linalg.norm(H0)),
                         "centre_of_mass_vertical_acceleration": float(2 * fit[0]),
                         "duration": float(tf[-1])}
        # over the stance: the wall's impulse (world axes) against the momentum change less gravity's
        i0, i1 = 0, int(np.flatnonzero(t <= lift)[-1])
        touch = res.events[0]
        _, p_after, _ = centroidal(m, np.asarray(touch.q), np.asarray(touch.v_after))
        _, p_lift, _ = centroidal(m, q[i1], v[i1])
        ts = t[stance]
        trap = getattr(np, "trapezoid", None) or np.trapz
        J = np.array([trap(F[:, j], ts) for j in range(3)])
        expected = p_lift - p_after - np.array([0.0, 0.0, -bw * (t[i1] - t[i0])])
        out["stance_impulse_relative_error"] = float(np.linalg.norm(J - expected) / np.linalg.norm(expected))
    return out


def limited_summary(m, res, stop):
    """The figures of the run with Talos' effort limits (run(effort_limits=True)): its contact
    events, the pelvis' pitch range, how often the legs and torso are at a limit, why it stopped."""
    t, q, u = np.asarray(res.t), np.asarray(res.q), np.asarray(res.u)
    pitch = np.degrees(pelvis_pitch(q))
    legs = [column(m, n) for n in LEGS]
    limit = np.asarray(m.effort_limit)[6:][legs]
    at_limit = np.abs(u[:, 6:][:, legs]) >= limit * (1 - 1e-12)
    return {"wall_touchdowns": [e.t for e in res.events if e.kind == "touchdown" and e.contact_name == "wall"],
            "wall_lift_offs": [e.t for e in res.events if e.kind == "lift_off" and e.contact_name == "wall"],
            "pelvis_pitch_range_deg": [float(pitch.min()), float(pitch.max())],
            "pelvis_pitch_end_deg": float(pitch[-1]), "end_time": float(t[-1]),
            "fraction_of_samples_a_leg_or_torso_joint_at_its_limit": float(at_limit.any(axis=1).mean()),
            "stopped": stop, "events": [f"{e.kind} {e.contact_name} {e.t:.4f} s ({e.cause})" for e in res.events]}


PARTS = {"head": "head", "ground_right": "right foot", "ground_left": "left foot"}
STICK = {"right leg": ["leg_right_3_link", "leg_right_4_link", "leg_right_5_link", "right_sole_link"],
         "left leg": ["leg_left_3_link", "leg_left_4_link", "leg_left_5_link", "left_sole_link"],
         "trunk": ["leg_right_3_link", "base_link", "torso_2_link", "head_2_link"],
         "arm": ["arm_right_1_link", "arm_right_4_link", "arm_right_7_link"]}


def stick_diagram(ax, m, res, end, wall_x, every=0.04):
    t, q = np.asarray(res.t), np.asarray(res.q)
    d = m.create_data()
    idx = list(range(0, int(np.searchsorted(t, end + 1e-9)), max(1, int(round(every / (t[1] - t[0]))))))
    cmap = C.pyplot().cm.viridis
    for n, k in enumerate(idx):
        col = cmap(n / max(1, len(idx) - 1))
        flexdyn.forward_kinematics(m, d, q[k])
        for part, frames in STICK.items():
            p = np.array([flexdyn.frame_placement(m, d, f)[:3, 3] for f in frames])
            ax.plot(p[:, 0], p[:, 2], color=col, lw=2.5 if part == "trunk" else 1.3, alpha=0.6 if part == "left leg" else 1.0)
        ax.plot(*flexdyn.frame_placement(m, d, "head_2_link")[[0, 2], 3], "o", color=col, ms=4)
    C.wall_and_ground(ax, wall_x)


def main():
    args, out = C.parse_args(__doc__, "out/talos_flip")
    prog = C.Progress(4, "talos flip")
    m, cm, res, dual_run, stop = run()
    prog.step("simulated")
    _, _, res_lim, _, stop_lim = run(effort_limits=True)
    limited = limited_summary(m, res_lim, stop_lim)
    prog.step("with Talos' effort limits")
    a = analyse(m, cm, res, dual_run, stop)
    a["stopped"] = stop
    prog.step("analysed")
    w, dual, _ = dual_run
    t, q, u = np.asarray(res.t), np.asarray(res.q), np.asarray(res.u)
    lift, land = a["lift_off"], a.get("landing")
    end = land["time"] if land else t[-1]
    written = []
    plt = C.pyplot()
    fig, ax = plt.subplots(figsize=(8, 6))
    stick_diagram(ax, m, res, end, WF.CHOSEN["wall_x"])
    ax.set_title(f"Talos' wall flip attempt, every 40 ms: turned {land['turn_deg']:.0f} deg when its {PARTS.get(land['contact'], land['contact'])} reaches the ground"
                 if land else "Talos' wall flip attempt, every 40 ms", fontsize=10)
    C.save(fig, out, "talos_flip_stick.png", written)

    fig, axs = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    td, qd = np.asarray(dual.t), np.asarray(dual.q)
    axs[0].plot(t, np.degrees(pelvis_pitch(q)), lw=1.5, label="Talos: pelvis pitch")
    axs[0].plot(np.asarray(res_lim.t), np.degrees(pelvis_pitch(np.asarray(res_lim.q))), lw=1.5,
                label="Talos with its effort limits (until the run stops)")
    axs[0].plot(td, np.degrees(qd[:, w.THETA] + qd[:, w.WAIST]), lw=1.2, ls="--", label="dual mass: trunk angle")
    axs[0].set_ylabel("angle (deg)")
    axs[0].legend(fontsize=8)
    H = [centroidal(m, q[k], np.asarray(res.v)[k])[2][1] for k in range(len(t))]
    axs[1].plot(t, H, lw=1.5, label="Talos")
    axs[1].plot(td, [w.angular_momentum(qd[k], np.asarray(dual.v)[k]) for k in range(len(td))], lw=1.2, ls="--", label="dual mass")
    axs[1].set_ylabel("angular momentum about\nthe centre of mass (kg m^2/s)")
    axs[1].set_xlabel("t (s)")
    axs[1].legend(fontsize=8)
    for x in (lift, end):
        if x is not None:
            for ax in axs:
                ax.axvline(x, color="gray", ls=":", lw=0.8)
    C.save(fig, out, "talos_flip_pitch.png", written)

    N = np.asarray(res.normal_force)
    stance = (t <= (lift if lift is not None else t[-1])) & (N[:, 0] > 0)
    W, _ = wall_wrench(cm, res, stance)
    fig, axs = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ts = t[stance]
    axs[0].plot(ts, W[:, 2] / a["body_weight_N"], lw=1.5, label="normal force")
    axs[0].plot(ts, np.hypot(W[:, 0], W[:, 1]) / a["body_weight_N"], lw=1.2, label="friction force")
    lo, hi = WF.SEED["wall_force_mean_bw"][0], WF.SEED["wall_force_peak_max_bw"]
    axs[0].axhline(lo, color="gray", ls=":", lw=0.8, label="the seed: mean 1.02, largest peak 2.29")
    axs[0].axhline(hi, color="gray", ls=":", lw=0.8)
    axs[0].set_ylabel("wall force / body weight")
    axs[0].legend(fontsize=8)
    firm = W[:, 2] > 0.25 * a["body_weight_N"]  # as analyse(): the ratios grow without bound near the lift-off
    axs[1].plot(ts[firm], -W[firm, 4] / W[firm, 2] * 100, lw=1.5, label="along the sole (x, up the wall)")
    axs[1].plot(ts[firm], W[firm, 3] / W[firm, 2] * 100, lw=1.2, label="across (y)")
    axs[1].axhspan(SOLE["x"][0] * 100, SOLE["x"][1] * 100, color="0.9", label="the sole along (about)")
    for y in SOLE["y"]:
        axs[1].axhline(y * 100, color="tab:orange", ls=":", lw=0.8)
    axs[1].set_ylabel("centre of pressure (cm)\n(normal force > 1/4 weight)")
    axs[1].set_xlabel("t (s)")
    axs[1].legend(fontsize=8)
    axs[0].set_title("Talos' right sole on the wall")
    C.save(fig, out, "talos_flip_forces.png", written)

    limit = np.asarray(m.effort_limit)[6:]
    peak = np.abs(u[:, 6:]).max(axis=0)
    sel = [column(m, n) for n in LEGS]
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.bar(range(len(sel)), peak[sel] / limit[sel])
    ax.axhline(1.0, color="r", lw=1)
    ax.set_xticks(range(len(sel)))
    ax.set_xticklabels([n.replace("_joint", "") for n in LEGS], rotation=60, fontsize=7)
    ax.set_ylabel("peak torque / effort limit")
    ax.set_xlabel("leg joints 1-6: hip yaw, roll, pitch, knee, ankle pitch, roll (the right ankle pitch is free on the wall)",
                  fontsize=8)
    ax.set_yscale("log")
    ax.set_title("Torques the flip needs against Talos' actuators (legs and torso)")
    C.save(fig, out, "talos_flip_torques.png", written)
    prog.step("plotted")
    prog.done()
    missing = [f"torque: on the wall up to {a['torque_peak_over_limit_wall']:.1f}x the legs' and torso's effort limits "
               f"({a['joints_over_limit']} joints above theirs at some time; the flight's start, where the tracking catches up "
               f"with the dual mass's tuck, up to {a['torque_peak_over_limit_flight']:.0f}x)",
               f"friction: the wall's friction reaches {a['wall_friction_over_normal_max']:.2f} times its normal force"
               + (f" (above mu = {WF.CHOSEN['friction']} from {a['wall_friction_above_mu_from']:.3f} s: a sole would slip)"
                  if a["wall_friction_above_mu_from"] is not None else ""),
               f"the sole: the centre of pressure reaches {100 * min(a['centre_of_pressure_x_range']):.0f} cm along and "
               f"{100 * max(a['centre_of_pressure_y_range']):.0f} cm across (the sole: about +-10 and +-6.5 cm)"
               + ("" if a["centre_of_pressure_on_sole"] else ": the flat contact holds a sole a real foot would roll off"),
               f"hip flexion: the dual-mass tuck folds the trunk onto the legs (waist {walkers.WallFlipPlan().waist_tuck:.2f} rad), "
               f"Talos' hip stops at 2.1 rad (tracked to {-HIP_RANGE[0]:.1f}): its body stays long, its pitch inertia large, "
               f"and it turns slowly with more angular momentum than the dual mass has",
               "a plan for Talos' own body (here the dual-mass plan, mapped); a whole-body planner would search it",
               f"with its effort limits (the same plan, the torques clipped) the trunk cannot be thrown back: the pelvis "
               f"pitches forward to {limited['pelvis_pitch_range_deg'][1]:.0f} deg, into the wall, and the foot strikes the "
               f"wall again ({len(limited['wall_touchdowns'])} touchdowns in {limited['end_time']:.2f} s)"]
    summary = {"parameters": {"robot": "talos_data/robots/talos_full_v2.urdf (example-robot-data)",
                              "plan": WF.CHOSEN["plan"], "wall_x": WF.CHOSEN["wall_x"], "wall_friction": WF.CHOSEN["friction"],
                              "ground_friction": 1.0, "gain_kp": GAIN, "hip_range_tracked": HIP_RANGE,
                              "left_hip_offset": LEFT_OFFSET, "thigh": THIGH, "shank": SHANK, "knot": KNOT,
                              "integrator": {"method": "cvode", "rtol": 1e-7, "atol": 1e-9}},
               **a, "missing": missing, "with_effort_limits": limited, "events": [f"{e.kind} {e.contact_name} {e.t:.4f} s ({e.cause})" for e in res.events],
               "stats": C.stats_dict(res.stats), "plots": written}
    if land:
        print(f"Talos leaves the wall at {lift:.3f} s (the dual mass at {a['dual_mass_lift_off']:.3f} s) and has turned "
              f"{land['turn_deg']:.0f} deg when its {PARTS.get(land['contact'], land['contact'])} touches the ground at {land['time']:.3f} s "
              f"(the dual mass lands after {a['dual_mass_turn_deg']:.0f} deg), head {land['head_height']:.2f} m up; "
              f"torques up to {a['torque_over_limit_max']:.1f}x Talos' limits")
    print(f"With Talos' effort limits its pelvis pitches forward to {limited['pelvis_pitch_range_deg'][1]:.0f} deg "
          f"(into the wall) and the run stops at {limited['end_time']:.3f} s"
          + (f": {stop_lim[:120]}..." if stop_lim else ""))
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
