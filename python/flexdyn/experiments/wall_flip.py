"""Seed 003 §3 (Figs 3-1 to 3-11): the wall flip of the dual-mass model. A runner (lower body:
the legs, of variable length; upper body: trunk, arms and head; joined at the waist) plants its
foot on a wall, pushes off while throwing its trunk back, turns a backward somersault in the air
and lands on its foot. The motion sequence is tracked by output following of the leg length and the
waist angle through the constrained dynamics of the current contact (seed eqs 3.12-3.19: with
the foot on the wall the body angle is unactuated, eq 3.18, and the inputs come from eq 3.19),
the wall and the ground are unilateral contacts with Coulomb friction, the touchdowns are plastic
impacts with the leg and waist locked, the lift-off is where the wall's normal force reaches zero.

The seed's model parameters and its tracked trajectories are lost in the OCR; its measurements
survive (Tables 2-7 to 2-9: wall contact 0.26 s, landing 0.78 s after the touchdown, mean wall
normal force 1.02 +- 0.24 body weights over the successful flips, peak 1.75 +- 0.22, the largest
2.29; waist angle 63.6 deg at the touchdown, -16.1 deg at the lift-off). The body, the friction and
the motion sequence here are CHOSEN (docs/contact.md#the-wall-flip-of-the-dual-mass-model): the
sequence by a random search for a flip that lands upright with wall forces in the seed's range.

Runs: the flip; the same plan at approach speeds 0.8-1.6 m/s, wall friction 1.0-2.0 and with a
sole's equivalent moment on the wall (seed §3.2.3: -80 to 80 N m over the first 0.1 s of the
stance, its centre of pressure checked to stay on the sole; which of them still flip); angular momentum about the centre of mass and the centre's parabola over the flight
(no external moment there: the engine's dynamics checked), and the wall's impulse against the
centre of mass's change of momentum over the stance.

Plots: wall_flip_stick.png (stick diagram), wall_flip_forces.png (the wall's normal and friction
force in body weights against the seed's band, the waist moment against the seed's peak and the
leg force),
wall_flip_tracking.png (leg length and waist angle, desired and simulated; the seed's body and
waist angles at its key instants), wall_flip_sweep.png (rotation at landing and wall force against
the approach speed, the friction and the sole's moment). summary.json: the parameters, the phases, the forces, the
landing, the checks and the sweeps.
"""
import dataclasses
import re

import numpy as np

import flexdyn
from flexdyn import walkers
from flexdyn.experiments import _common as C

SEED = dict(wall_contact_time=0.2634, landing_time=0.7717, wall_force_mean_bw=(1.02, 0.24), wall_force_peak_bw=(1.75, 0.22),
            wall_force_peak_max_bw=2.29, approach_speed=(1.0, 1.6), waist_angle_touchdown_deg=63.63,
            waist_angle_takeoff_deg=-16.14, body_angle_touchdown_deg=81.98, body_angle_takeoff_deg=81.25,
            waist_moment_peak=2260.71)  # §4.1: its dual-mass simulation's waist moment, against Atlas' 2000-3000 N m
# Table 2-7 (successful flips, mean): time from the touchdown (s), body angle (deg), waist angle (deg)
SEED_KEY_INSTANTS = [(0.0, 81.98, 63.63), (0.1134, 73.63, 33.40), (0.2634, 81.25, -16.14)]
SOLE_TIME = 0.1  # the sole moment sweep's hump (s from the touchdown)
CHOSEN = dict(friction=1.585, wall_x=1.0, gravity=9.81, plan=dataclasses.asdict(walkers.WallFlipPlan()),
              body="walkers.dual_mass defaults: 60 kg (trunk 35, thigh 16, shank 9)",
              success="one touch of the wall, then lands on its foot with the trunk within 0.5 rad of upright after "
                      "a full backward turn, no other part below the ground before, the sole's centre of pressure "
                      "(when it has a moment) on the sole")


def flip(plan=None, friction=None, t_end=0.8, dt=1e-3, **options):
    """Runs the flip (options: simulate's); returns (walker, result, desired trajectories by phase,
    None or the SimulationError that ended the run early). A run that stops with a SimulationError
    (modes that no longer settle once the runner is down: the landing is not the seed's study) is
    run again up to 2 ms before the stop, so that what came before is kept."""
    plan = plan or walkers.WallFlipPlan()
    w = walkers.dual_mass(friction=CHOSEN["friction"] if friction is None else friction, wall_x=CHOSEN["wall_x"],
                          gravity=CHOSEN["gravity"])
    q0, v0 = walkers.wall_flip_start(w, plan)
    opts = {"method": "cvode", "rtol": 1e-9, "atol": 1e-10, **options}
    stop = None
    for _ in range(2):
        ctrl, desired = walkers.wall_flip_controller(w, plan)
        t = np.arange(0.0, t_end + dt / 2, dt)
        try:
            return w, flexdyn.simulate(w.model, q0, v0, t, controller=ctrl, **opts), desired, stop
        except flexdyn.SimulationError as e:
            m = re.search(r"at t = ([0-9.e+-]+) s", str(e))
            if stop is not None or m is None or float(m.group(1)) < 10 * dt:
                raise
            stop, t_end = str(e), float(m.group(1)) - 2 * dt
    raise AssertionError("unreachable")


def phase_times(res):
    """(wall lift-off, ground touchdown) times, None where they do not happen."""
    lift = next((e.t for e in res.events if e.kind == "lift_off" and e.contact_name == "wall"), None)
    land = next((e.t for e in res.events if e.kind == "touchdown" and e.contact_name == "ground"), None)
    return lift, land


def _stopped_at_landing(w, res, stop):
    """The time of a ground touchdown whose modes did not settle (flip() kept the run up to 2 ms
    before it: the foot is then within 2 cm of the ground, coming down), or None."""
    m = re.search(r"at t = ([0-9.e+-]+) s", stop or "")
    q = np.asarray(res.q)[-1]
    if m is None or "'ground'" not in stop or w.foot(q)[1] > 0.02:
        return None
    return float(m.group(1))


def analyse(w, res, stop=None):
    """The flip's key figures (a dict), up to the landing. stop: flip()'s message when the run
    ended early; when it ended at the ground touchdown (its modes did not settle, a
    SimulationError), the landing is taken at the last sample kept, 2 ms before (landing_state's
    'at_stop')."""
    t, q, v = np.asarray(res.t), np.asarray(res.q), np.asarray(res.v)
    N, Ft, u = np.asarray(res.normal_force), np.asarray(res.tangential_force), np.asarray(res.u)
    bw = w.mass * CHOSEN["gravity"]
    lift, land = phase_times(res)
    stopped_landing = _stopped_at_landing(w, res, stop) if land is None else None
    at_stop = stopped_landing is not None
    if at_stop:
        land = stopped_landing
    out = {"lift_off": lift, "landing": land,
           "wall_touchdowns": sum(1 for e in res.events if e.kind == "touchdown" and e.contact_name == "wall")}
    stance = (t <= (lift if lift is not None else t[-1])) & (N[:, 0] > 0)
    out["wall_force_mean_bw"] = float(N[stance, 0].mean() / bw) if stance.any() else 0.0
    out["wall_force_peak_bw"] = float(N[:, 0].max() / bw)
    out["wall_friction_peak_bw"] = float(np.abs(Ft[:, 1]).max() / bw)
    out["wall_friction_over_normal_max"] = float(np.max(np.abs(Ft[stance, 1]) / N[stance, 0])) if stance.any() else 0.0
    out["waist_moment_peak"] = float(np.abs(u[:, w.WAIST]).max())
    sole = u[:, w.THETA]  # the sole's moment on the legs (0 off the wall)
    out["sole_moment_peak"] = float(np.abs(sole[stance]).max()) if stance.any() else 0.0
    # where it acts: above 1e-3 of its peak (the spline rings just after its hump, walkers._sole_moment)
    on = stance & (np.abs(sole) > 1e-3 * out["sole_moment_peak"]) & (out["sole_moment_peak"] > 0)
    # its centre of pressure |d| = |M_f| / N from the foot point: on the sole while <= DualMass.sole
    out["sole_centre_of_pressure_max"] = float(np.max(np.abs(sole[on]) / N[on, 0])) if on.any() else 0.0
    out["leg_force_peak"] = float(np.abs(u[:, w.LEG]).max())
    touch = res.events[0]
    out["wall_touchdown_impulse"] = touch.normal_impulse
    end = np.searchsorted(t, land) if land is not None else len(t)
    heads = np.array([w.head_top(qk) for qk in q[:end]])
    out["lowest_waist"] = float(q[:end, w.Z].min())
    out["lowest_head"] = float(heads[:, 1].min())
    out["head_wall_clearance"] = float((w.wall_x - heads[:, 0]).min())
    if lift is not None:
        i = np.searchsorted(t, lift)
        (c, cd) = w.centre_of_mass(q[i], v[i])
        out["takeoff"] = {"time": lift, "centre_of_mass": c, "centre_of_mass_velocity": cd,
                          "angular_momentum": w.angular_momentum(q[i], v[i]), "trunk_angle": float(w.trunk_angle(q[i])),
                          "leg_length": float(q[i, w.LEG]), "waist_angle": float(q[i, w.WAIST])}
    if land is not None:
        e = None if at_stop else next(e for e in res.events if e.kind == "touchdown" and e.contact_name == "ground")
        ql, vl = (q[-1], v[-1]) if at_stop else (np.asarray(e.q), np.asarray(e.v_before))
        c, cd = w.centre_of_mass(ql, vl)
        trunk = float(w.trunk_angle(ql))
        out["landing_state"] = {"time": land, "trunk_angle": trunk, "turn_deg": float(np.degrees(trunk - w.trunk_angle(q[0]))),
                                "body_angle": float(-ql[w.THETA]), "leg_length": float(ql[w.LEG]),
                                "centre_of_mass_height": float(c[1]), "centre_of_mass_ahead_of_foot": float(c[0] - w.foot(ql)[0]),
                                "centre_of_mass_velocity": cd, "ground_impulse": None if at_stop else e.normal_impulse,
                                "at_stop": at_stop}
        out["success"] = bool(abs(trunk + 2 * np.pi) < 0.5 and out["lowest_waist"] > 0 and out["lowest_head"] > 0
                              and out["wall_touchdowns"] == 1 and out["sole_centre_of_pressure_max"] <= w.sole)
    else:
        out["success"] = False
    return out


def flight_checks(w, res):
    """Over the flight (lift-off to landing, no contact): the angular momentum about the centre of
    mass (constant: gravity has no moment about it, the inputs are internal) and the centre's
    acceleration (-g); over the stance, the wall's impulse against the change of momentum."""
    t, q, v = np.asarray(res.t), np.asarray(res.q), np.asarray(res.v)
    lift, _ = phase_times(res)
    touch = next((e.t for e in res.events if e.kind == "touchdown" and e.t > lift), t[-1])  # the flight's end
    fl = (t > lift + 1e-9) & (t < touch - 1e-9)
    H = np.array([w.angular_momentum(q[k], v[k]) for k in np.flatnonzero(fl)])
    c = np.array([w.centre_of_mass(q[k]) for k in np.flatnonzero(fl)])
    tf = t[fl] - t[fl][0]
    fit_z = np.polyfit(tf, c[:, 1], 2)
    fit_x = np.polyfit(tf, c[:, 0], 1)
    st = t <= lift
    N, Ft = np.asarray(res.normal_force)[st, 0], np.asarray(res.tangential_force)[st]
    B = np.asarray(w.model.contact("wall")["basis"])  # columns t1, t2, n
    F = np.array([B @ np.array([Ft[k, 0], Ft[k, 1], N[k]]) for k in range(len(N))])
    trap = getattr(np, "trapezoid", None) or np.trapz
    impulse = np.array([trap(F[:, 0], t[st]), trap(F[:, 2], t[st])])
    touch = res.events[0]
    _, cd_after = w.centre_of_mass(np.asarray(touch.q), np.asarray(touch.v_after))
    i = np.flatnonzero(st)[-1]
    _, cd_lift = w.centre_of_mass(q[i], v[i])
    gravity = np.array([0.0, -w.mass * CHOSEN["gravity"] * t[i]])
    momentum = w.mass * (cd_lift - cd_after)
    return {"angular_momentum_takeoff": float(H[0]), "angular_momentum_relative_drift": float(np.abs(H - H[0]).max() / abs(H[0])),
            "centre_of_mass_vertical_acceleration": float(2 * fit_z[0]),
            "centre_of_mass_parabola_residual": float(max(np.abs(np.polyval(fit_z, tf) - c[:, 1]).max(),
                                                          np.abs(np.polyval(fit_x, tf) - c[:, 0]).max())),
            "wall_impulse": impulse, "momentum_change_minus_gravity": momentum - gravity,
            "impulse_relative_error": float(np.linalg.norm(impulse - (momentum - gravity)) / np.linalg.norm(momentum - gravity))}


def sweep(field, values, plan, friction=None):
    rows = []
    for x in values:
        p = dataclasses.replace(plan, **{field: x}) if field != "friction" else plan
        try:
            w, res, _, stop = flip(p, friction=x if field == "friction" else friction)
            a = analyse(w, res, stop)
            ls = a.get("landing_state", {})
            rows.append({field: float(x), "success": a["success"], "turn_deg": ls.get("turn_deg"),
                         "wall_force_mean_bw": a["wall_force_mean_bw"], "wall_force_peak_bw": a["wall_force_peak_bw"],
                         "wall_time": a["lift_off"], "landing": a["landing"], "wall_touchdowns": a["wall_touchdowns"],
                         "angular_momentum_takeoff": a.get("takeoff", {}).get("angular_momentum"),
                         "sole_centre_of_pressure_max": a["sole_centre_of_pressure_max"],
                         "landing_at_stop": a.get("landing_state", {}).get("at_stop"), "error": None, "stopped": stop})
        except flexdyn.SimulationError as e:
            rows.append({field: float(x), "success": False, "error": str(e)[:200]})
    return rows


def stick_diagram(ax, w, res, land, every=0.04):
    t, q = np.asarray(res.t), np.asarray(res.q)
    end = min(len(t), np.searchsorted(t, land + 0.1)) if land is not None else len(t)
    idx = list(range(0, end, max(1, int(round(every / (t[1] - t[0]))))))
    cmap = C.pyplot().cm.viridis
    for n, k in enumerate(idx):
        c = cmap(n / max(1, len(idx) - 1))
        waist, foot, head = q[k, :2], w.foot(q[k]), w.head_top(q[k])
        ax.plot([foot[0], waist[0]], [foot[1], waist[1]], color=c, lw=1.5)
        ax.plot([waist[0], head[0]], [waist[1], head[1]], color=c, lw=2.5)
        ax.plot(*head, "o", color=c, ms=4)
    C.wall_and_ground(ax, w.wall_x)


def main():
    args, out = C.parse_args(__doc__, "out/wall_flip")
    plan = walkers.WallFlipPlan()
    speeds = [1.0, 1.3] if args.quick else list(np.round(np.arange(0.8, 1.61, 0.1), 2))
    frictions = [1.2, 1.6] if args.quick else [1.0, 1.2, 1.4, 1.5, 1.585, 1.7, 1.8, 2.0]
    soles = [-60.0, 60.0] if args.quick else list(np.arange(-80.0, 80.1, 20.0))
    prog = C.Progress(3 + len(speeds) + len(frictions) + len(soles), "wall flip")
    w, res, desired, stop = flip(plan)
    a = analyse(w, res, stop)
    a["stopped"] = stop
    prog.step("the flip")
    checks = flight_checks(w, res)
    prog.step("checks")
    speed_rows = []
    for s in speeds:
        speed_rows += sweep("approach_speed", [s], plan)
        prog.step(f"approach {s:.1f} m/s")
    friction_rows = []
    for mu in frictions:
        friction_rows += sweep("friction", [mu], plan)
        prog.step(f"friction {mu:.2f}")
    sole_rows = []  # the sole's moment on the wall, over the first SOLE_TIME of the stance
    for M in soles:
        sole_rows += sweep("sole_moment", [M], dataclasses.replace(plan, sole_time=SOLE_TIME))
        prog.step(f"sole moment {M:.0f} N m")

    written = []
    plt = C.pyplot()
    t, q, u = np.asarray(res.t), np.asarray(res.q), np.asarray(res.u)
    N, Ft = np.asarray(res.normal_force), np.asarray(res.tangential_force)
    bw = w.mass * CHOSEN["gravity"]
    lift, land = a["lift_off"], a["landing"]
    show = t <= (land + 0.1 if land is not None else t[-1])

    fig, ax = plt.subplots(figsize=(7, 6))
    stick_diagram(ax, w, res, land)
    ax.set_title(f"Wall flip of the dual-mass model, every 40 ms (turn {a['landing_state']['turn_deg']:.0f} deg at landing)"
                 if land is not None else "Wall flip of the dual-mass model, every 40 ms")
    C.save(fig, out, "wall_flip_stick.png", written)

    fig, axs = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    axs[0].plot(t[show], N[show, 0] / bw, "k", label="wall normal force")
    axs[0].plot(t[show], -Ft[show, 1] / bw, "C0", label="wall friction (upward)")
    axs[0].plot(t[show], N[show, 1] / bw, "C2", label="ground normal force")
    m, s = SEED["wall_force_mean_bw"]
    axs[0].axhspan(m - s, m + s, color="gray", alpha=0.2, label="seed: mean wall force 1.02 +- 0.24 bw")
    pm, ps = SEED["wall_force_peak_bw"]
    axs[0].axhspan(pm - ps, pm + ps, color="C3", alpha=0.15, label="seed: peak 1.75 +- 0.22 bw")
    axs[0].set_ylabel("force (body weights)")
    axs[0].legend(fontsize=7)
    axs[1].plot(t[show], u[show, w.WAIST], "C1", label="waist moment")
    if np.any(u[show, w.THETA] != 0):
        axs[1].plot(t[show], u[show, w.THETA], "C5", label="sole moment on the wall")
    for sign in (1, -1):
        axs[1].axhline(sign * SEED["waist_moment_peak"], color="C3", ls="--", lw=0.8,
                       label="seed: its waist moment peak, 2261 N m" if sign > 0 else None)
    axs[1].set_ylabel("moment (N m)")
    axs[1].legend(fontsize=7)
    axs[2].plot(t[show], u[show, w.LEG], "C4")
    axs[2].set_ylabel("leg force (N)")
    axs[2].set_xlabel("time from the wall touchdown (s)")
    for ax in axs:
        for te, lab in ((lift, "lift-off"), (land, "landing")):
            if te is not None:
                ax.axvline(te, color="gray", ls=":", lw=1)
    axs[0].set_title("Wall and ground forces, the inputs (waist moment, leg force)")
    C.save(fig, out, "wall_flip_forces.png", written)

    fig, axs = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    starts = {"wall": 0.0, "flight": lift, "landing": land}
    ends = {"wall": lift, "flight": land, "landing": t[show][-1]}
    for name, tr in desired.items():
        if starts[name] is None:
            continue
        tt = t[(t >= starts[name]) & (t <= (ends[name] if ends[name] is not None else t[-1]))]
        yd = np.array([tr(x - starts[name])[0] for x in tt])
        axs[0].plot(tt, yd[:, 0], "k--", lw=1)
        axs[1].plot(tt, np.degrees(yd[:, 1]), "k--", lw=1)
    axs[0].plot(t[show], q[show, w.LEG], "C0", label="simulated (dashed: desired)")
    axs[1].plot(t[show], np.degrees(q[show, w.WAIST]), "C1")
    axs[2].plot(t[show], np.degrees(-q[show, w.THETA]), "C2", label="body angle -theta")
    axs[2].plot(t[show], np.degrees(-np.array([w.trunk_angle(x) for x in q[show]])), "C3", label="trunk turn -(theta + psi)")
    for tk, body, waist in SEED_KEY_INSTANTS:
        axs[1].plot(tk, waist, "ks", ms=5)
        axs[2].plot(tk, body, "ks", ms=5)
    axs[1].plot([], [], "ks", label="seed Table 2-7 (successful flips, mean)")
    axs[0].set_ylabel("leg length l (m)")
    axs[1].set_ylabel("waist angle psi (deg)")
    axs[2].set_ylabel("angle (deg)")
    axs[2].set_xlabel("time from the wall touchdown (s)")
    for ax in axs:
        ax.legend(fontsize=7)
    axs[0].set_title("Tracked outputs and the body's angles")
    C.save(fig, out, "wall_flip_tracking.png", written)

    fig, axs = plt.subplots(1, 3, figsize=(15, 4))
    for ax, rows, key, lab in ((axs[0], speed_rows, "approach_speed", "approach speed (m/s)"),
                               (axs[1], friction_rows, "friction", "wall friction coefficient mu"),
                               (axs[2], sole_rows, "sole_moment", f"peak sole moment on the wall (N m, over {SOLE_TIME} s)")):
        x = [r[key] for r in rows if r.get("turn_deg") is not None]
        y = [r["turn_deg"] for r in rows if r.get("turn_deg") is not None]
        ok = [r["success"] for r in rows if r.get("turn_deg") is not None]
        stopped = [bool(r.get("landing_at_stop")) for r in rows if r.get("turn_deg") is not None]
        ax.plot(x, y, "k-", lw=1)
        ax.scatter(x, y, c=["C2" if o else "C3" for o in ok], zorder=3)
        xs = [a for a, st in zip(x, stopped) if st]
        ax.scatter(xs, [b for b, st in zip(y, stopped) if st], s=120, facecolors="none", edgecolors="k", zorder=4,
                   label="the landing's modes do not settle (turn 2 ms before)" if xs else None)
        upright = -360 - np.degrees(w.trunk_angle(q[0]))  # the turn that brings the trunk to -2 pi
        ax.axhspan(upright - np.degrees(0.5), upright + np.degrees(0.5), color="C2", alpha=0.15,
                   label="lands upright (trunk within 0.5 rad)")
        ax.set_xlabel(lab)
        ax.set_ylabel("trunk turn at landing (deg)")
        ax.legend(fontsize=7)
    axs[0].set_title("Same plan, other approach speeds")
    axs[1].set_title("Same plan, other wall friction")
    axs[2].set_title("Same plan, with the sole's moment (seed 3.2.3)")
    ok_sole = [r for r in sole_rows if r.get("turn_deg") is not None]
    for r in ok_sole:
        if r["sole_centre_of_pressure_max"] > w.sole:
            axs[2].annotate("CoP off the sole", (r["sole_moment"], r["turn_deg"]), fontsize=6, color="C3")
    C.save(fig, out, "wall_flip_sweep.png", written)
    prog.step("plotted")
    prog.done()

    summary = {
        "parameters": {**CHOSEN, "seed": SEED, "seed_key_instants": SEED_KEY_INSTANTS, "mass": w.mass,
                       "masses_thigh_shank_trunk": w.masses, "offsets": w.offsets, "inertias": w.inertias,
                       "integrator": {"method": "cvode", "rtol": 1e-9, "atol": 1e-10}},
        "flip": a,
        "checks": checks,
        "events": [f"{e.kind} {e.contact_name} {e.t:.4f} s ({e.cause})" for e in res.events],
        "stats": C.stats_dict(res.stats),
        "approach_speed_sweep": speed_rows,
        "friction_sweep": friction_rows,
        "sole_moment_sweep": {"sole_time": SOLE_TIME, "sole_half_length": w.sole, "rows": sole_rows},
        "plots": written,
    }
    ls = a.get("landing_state")
    print(f"wall flip: the foot on the wall for {lift:.3f} s (seed 0.26), mean wall force {a['wall_force_mean_bw']:.2f} bw "
          f"(seed 1.02), peak {a['wall_force_peak_bw']:.2f} bw (seed 1.75), waist moment up to {a['waist_moment_peak']:.0f} N m "
          f"(seed 2261); "
          + (f"lands at {land:.3f} s (seed 0.77) after a {ls['turn_deg']:.0f} deg turn: {'success' if a['success'] else 'failed'}"
             if ls else "does not land"))
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
