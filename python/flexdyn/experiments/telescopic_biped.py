"""Seed 002 §4 (Figs 9-14, Table 1): the planar telescopic-legged biped with feet, walking on level
ground by asymmetrizing its impact posture. In every step the output-following controller
(eqs 36-41, flexdyn.OutputFollowingController, through the constrained dynamics of the stance foot)
extends the stance leg from b - db to b + db over T_L1, shortens the swing leg from b + db to
b - db over T_L2 and swings the hip angle from -alpha to alpha over T_H, so the robot lands with
its rear leg longer (its centre of mass tilted forward) and the strike restores the energy the
gait needs. Heel strike is a plastic impact with the legs and the hip locked (eq 35); the feet are
points with an ankle torque u_a = -k theta_a (eq 42) standing for the flat foot.

Runs (each until the gait is steady; the stance foot pinned as in the seed, its forces reported):
the gait with db = 0.05 m, k = 0 (the seed reports a steady 1.31 m/s; also with unilateral Coulomb
feet, which give the same motion there), and the descriptors of the steady gait versus db for k = 0, 5, 10, 15, 20 N m
(Fig 13), with the ZMP histories of k = 20 at db = 0.04 and 0.07 m (Fig 14).

Plots: telescopic_biped_motion.png (Fig 10: outputs, leg angles, normal forces from the start),
telescopic_biped_stick.png (Fig 11), telescopic_biped_descriptors.png (Fig 13),
telescopic_biped_zmp.png (Fig 14). summary.json: the parameters (Table 1 and what the OCR lost,
chosen here), the steady gait at db = 0.05 against the seed's 1.31 m/s and against eq 44's step
length, and the sweep.
"""
import numpy as np

import flexdyn
from flexdyn import gait, walkers
from flexdyn.experiments import _common as C

TABLE_1 = dict(hip_mass=10.0, leg_mass=5.0, a=0.50, b=0.50, alpha=0.60, T_L1=0.40, T_L2=0.30, T_H=0.40)
# not in the seed's surviving text: chosen here (README, docs/contact.md#the-telescopic-biped)
CHOSEN = dict(profile="second_degree", kp=400.0, kd=40.0, friction=2.0, omega0=1.2, gravity=9.81,
              leg_mass_at="a from the foot (the telescopic part, above it, massless)",
              ankle_angle="the stance leg's angle from the vertical (the foot flat on the ground)")
SEED_SPEED = 1.31  # m/s at db = 0.05, k = 0 (seed 002 §4.3)
K_VALUES = [0.0, 5.0, 10.0, 15.0, 20.0]


def walk(db, k, t_end, pinned=True, dt=1e-3, rtol=1e-9, atol=1e-10):
    """Simulates t_end seconds from the impact posture of db turning at omega0: the seed's model
    (pinned: the stance foot held to the ground, the swing foot's scuffing before the hip angle
    settles at T_H neglected) or real feet (unilateral Coulomb contacts, any touch a heel strike);
    returns (walker, result, Gait, per-sample ankle torque, stance leg index per sample)."""
    w = walkers.telescopic_biped(TABLE_1["hip_mass"], TABLE_1["leg_mass"], TABLE_1["a"], TABLE_1["b"],
                                 friction=CHOSEN["friction"], gravity=CHOSEN["gravity"], pinned_feet=pinned)
    q0, _ = walkers.telescopic_impact_posture(w, db, TABLE_1["alpha"])
    v0 = walkers.rigid_rotation_velocity(w, q0, CHOSEN["omega0"])
    ctrl = walkers.telescopic_biped_controller(w, delta_b=db, alpha=TABLE_1["alpha"], T_L1=TABLE_1["T_L1"],
                                               T_L2=TABLE_1["T_L2"], T_H=TABLE_1["T_H"], k_ankle=k,
                                               kp=CHOSEN["kp"], kd=CHOSEN["kd"], profile=CHOSEN["profile"],
                                               swing_guard=TABLE_1["T_H"] if pinned else 0.0)
    t = np.linspace(0.0, t_end, int(round(t_end / dt)) + 1)
    res = flexdyn.simulate(w.model, q0, v0, t, controller=ctrl, method="cvode", rtol=rtol, atol=atol)
    stance, u_a, power = actuator_powers(w, res, k)
    g = gait.gait(w.model, res, actuator_power=power)
    return w, res, g, u_a, stance


def actuator_powers(w, res, k):
    """Per output sample: the stance leg (1, 2; 0 in flight), the ankle torque u_a = -k theta_a and
    the powers of the four actuators (leg 1, leg 2, hip, ankle), as eq 46 sums them."""
    B = walkers.TelescopicBiped
    q, v, u = np.asarray(res.q), np.asarray(res.v), np.asarray(res.u)
    modes = np.asarray(res.contact_mode)
    stance = np.where(modes[:, 0] != 0, 1, np.where(modes[:, 1] != 0, 2, 0))
    theta_a = np.where(stance == 1, q[:, B.PHI], q[:, B.PHI] + q[:, B.PSI])
    rate_a = np.where(stance == 1, v[:, B.PHI], v[:, B.PHI] + v[:, B.PSI])
    u_a = np.where(stance > 0, -k * theta_a, 0.0)
    u_hip = u[:, B.PSI] - np.where(stance == 2, u_a, 0.0)  # leg 2's ankle torque also acts on psi
    power = np.column_stack([u[:, B.B1] * v[:, B.B1], u[:, B.B2] * v[:, B.B2], u_hip * v[:, B.PSI], u_a * rate_a])
    return stance, u_a, power


def steady(g):
    """The last step's descriptors and whether the last three agree to 1e-6."""
    d = g.descriptors()
    d["steady"] = g.converged(1e-6, 3)
    d["steps"] = len(g.steps)
    return d


def stance_forces(res, g, stance):
    """Over the last step: the stance foot's normal force (N) and tangential / normal ratio (the
    friction coefficient a real foot would need); a pinned foot may pull (negative normal force)."""
    t = np.asarray(res.t)
    last = (t > g.steps[-1].t_start) & (t < g.steps[-1].t_end)
    fz, ft = np.asarray(res.normal_force), np.asarray(res.tangential_force)
    i = np.where(stance[last] == 1, 0, 1)
    rows = np.nonzero(last)[0]
    fn = fz[rows, i]
    tang = np.hypot(ft[rows, 2 * i], ft[rows, 2 * i + 1])
    return fn, tang / np.where(fn > 0, fn, np.inf)


def leg_points(w, q):
    """Hip and both feet (x, z) at q."""
    B = walkers.TelescopicBiped
    hip = np.array([q[B.X], q[B.Z]])
    th1, th2 = w.leg_angles(q)
    l1, l2 = w.a + q[B.B1], w.a + q[B.B2]
    f1 = hip - l1 * np.array([np.sin(th1), np.cos(th1)])
    f2 = hip - l2 * np.array([np.sin(th2), np.cos(th2)])
    return hip, f1, f2


def gait_case(db, k, t_end):
    """One case of the descriptor sweep (Fig 13): the steady gait at step height db and ankle
    stiffness k, its ZMP range, the swing foot's clearance and what real feet would need; at k = 20
    and db = 0.04, 0.07 also the ZMP over the last step (Fig 14). {"descriptors": dict}."""
    try:
        w, r, gk, ua_k, st_k = walk(float(db), k, t_end)
        d = steady(gk)
        fz = np.asarray(r.normal_force)
        Rz = np.where(st_k == 1, fz[:, 0], np.where(st_k == 2, fz[:, 1], 0.0))
        x_zmp = gait.zmp(ua_k, Rz)
        last = (np.asarray(r.t) >= gk.steps[-1].t_start) & (np.asarray(r.t) < gk.steps[-1].t_end)
        d["zmp_min"] = float(np.nanmin(x_zmp[last]))
        d["zmp_max"] = float(np.nanmax(x_zmp[last]))
        qs = np.asarray(r.q)[last]
        swing_z = [leg_points(w, qi)[2 if si == 1 else 1][1] for qi, si in zip(qs, st_k[last])]
        d["min_swing_foot_height"] = float(np.min(swing_z[25:]))  # after the lift-off instant
        fn_k, mu_k = stance_forces(r, gk, st_k)
        d["min_normal_force"] = float(fn_k.min())
        d["max_friction_needed"] = float(mu_k.max())
        d["unilateral_feasible"] = bool(fn_k.min() > 0 and mu_k.max() <= CHOSEN["friction"]
                                        and d["min_swing_foot_height"] > 0)
        if k == 20.0 and any(abs(db - x) < 1e-9 for x in (0.04, 0.07)):
            d["zmp_t"] = np.asarray(r.t)[last] - gk.steps[-1].t_start
            d["zmp_x"] = x_zmp[last]
        d["db"] = float(db)
        d["error"] = None
    except (flexdyn.SimulationError, IndexError) as e:  # no gait (falls back, or scuffs and stops)
        d = {"db": float(db), "error": str(e).splitlines()[0], "steady": False}
    return {"descriptors": d}


def main():
    args, out = C.parse_args(__doc__, "out/telescopic_biped")
    quick = args.quick
    db_grid = np.round(np.arange(0.03, 0.0601, 0.01) if quick else np.arange(0.005, 0.0701, 0.005), 4)
    ks = [0.0, 20.0] if quick else K_VALUES
    t_main, t_sweep = 12.0, (10.0 if quick else 20.0)
    prog = C.Progress(3, "telescopic biped")

    w, res, g, u_a, stance = walk(0.05, 0.0, t_main)
    main_gait = steady(g)
    # the same gait with real (unilateral, Coulomb) feet: where the pinned foot never pulls nor
    # needs more than mu, the two are the same motion
    _, res_u, g_u, _, _ = walk(0.05, 0.0, t_main, pinned=False)
    unilateral_gait = steady(g_u)
    fn_main, mu_main = stance_forces(res, g, stance)
    _, dx_eq44 = walkers.telescopic_impact_posture(w, 0.05, TABLE_1["alpha"])
    prog.step("db = 0.05, k = 0")

    # the descriptors over the (k, db) grid: one flexdyn.sweep case per pair, on every core
    cases = flexdyn.sweep(gait_case, {"k": ks, "db": [float(x) for x in db_grid], "t_end": [t_sweep]},
                          progress=True)
    sweep = {str(k): [] for k in ks}
    zmp_runs = {}
    for _, case in cases.iterrows():
        if isinstance(case["error"], str):  # a failure of the case itself (not a gait that was not found)
            raise RuntimeError(f"k = {case['k']:g}, db = {case['db']:.3f}: {case['error']}")
        d = dict(case["descriptors"])
        if "zmp_t" in d:
            zmp_runs[d["db"]] = (d.pop("zmp_t"), d.pop("zmp_x"))
        sweep[str(case["k"])].append(d)
    prog.step(f"{len(cases)} cases of (k, db)")

    plt = C.pyplot()
    written = []
    B = walkers.TelescopicBiped
    t = np.asarray(res.t)
    q = np.asarray(res.q)
    th1, th2 = w.leg_angles(q.T)
    strikes = [e.t for e in res.events if e.kind == "touchdown"]
    fig, axs = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    axs[0].plot(t, q[:, B.B1], label="b1")
    axs[0].plot(t, q[:, B.B2], label="b2")
    axs[0].set(ylabel="leg extension (m)")
    axs[1].plot(t, th1, label="theta1")
    axs[1].plot(t, th2, label="theta2")
    axs[1].plot(t, th1 - th2, "k--", lw=0.8, label="theta_H = theta1 - theta2")
    axs[1].set(ylabel="angle (rad)")
    axs[2].plot([s.t_end for s in g.steps], [s.speed for s in g.steps], "o-", ms=3, lw=0.8,
                label="each step: step length / period")
    axs[2].axhline(SEED_SPEED, color="r", ls="--", lw=0.8, label="seed: 1.31 m/s")
    axs[2].set(ylabel="walking speed (m/s)", ylim=(0, 2))
    fz = np.asarray(res.normal_force)
    axs[3].plot(t, fz[:, 0], label="foot 1")
    axs[3].plot(t, fz[:, 1], label="foot 2")
    axs[3].set(ylabel="normal force (N)", xlabel="t (s)")
    for ax in axs:
        for ts in strikes:
            ax.axvline(ts, color="gray", lw=0.3)
        ax.legend(loc="upper right", fontsize=7)
    axs[0].set_title("Telescopic biped, db = 0.05 m, k = 0 (seed Fig 10); grey: heel strikes")
    C.save(fig, out, "telescopic_biped_motion.png", written)

    fig, ax = plt.subplots(figsize=(10, 3))
    s0, s1 = g.steps[-2].t_start, g.steps[-1].t_end
    sel = np.nonzero((t >= s0) & (t <= s1))[0]
    for i in sel[::25]:
        hip, f1, f2 = leg_points(w, q[i])
        col = plt.cm.viridis((t[i] - s0) / (s1 - s0))
        ax.plot([f1[0], hip[0], f2[0]], [f1[1], hip[1], f2[1]], "-", color=col, lw=0.8)
        ax.plot(hip[0], hip[1], "o", color=col, ms=3)
    ax.axhline(0, color="k", lw=1)
    ax.set_aspect("equal")
    ax.set(xlabel="x (m)", ylabel="z (m)", title="Stick diagram of the steady gait, two steps (seed Fig 11)")
    C.save(fig, out, "telescopic_biped_stick.png", written)

    names = [("walking_speed", "walking speed (m/s)"), ("step_length", "step length (m)"),
             ("step_period", "step period (s)"), ("strike_loss", "energy lost per strike (J)"),
             ("specific_resistance", "specific resistance"), ("zmp", "ZMP range (m)")]
    fig, axs = plt.subplots(2, 3, figsize=(13, 7))
    for (key, label), ax in zip(names, axs.flat):
        for k in ks:
            rows = [r for r in sweep[str(k)] if r.get("steady")]
            x = [r["db"] for r in rows]
            if key == "zmp":
                ax.plot(x, [r["zmp_max"] for r in rows], "o-", ms=3, label=f"k = {k:g}: max")
                ax.plot(x, [r["zmp_min"] for r in rows], "s:", ms=3, color=ax.lines[-1].get_color())
            else:
                ax.plot(x, [r[key] for r in rows], "o-", ms=3, label=f"k = {k:g} N m")
                lift = [r for r in rows if not r["unilateral_feasible"]]
                ax.plot([r["db"] for r in lift], [r[key] for r in lift], "x", color=ax.lines[-1].get_color(), ms=7)
        if key == "step_length":
            xx = np.linspace(db_grid[0], db_grid[-1], 50)
            ax.plot(xx, [walkers.telescopic_impact_posture(w, x, TABLE_1["alpha"])[1] for x in xx], "k--", lw=0.8,
                    label="eq 44")
        if key == "walking_speed":
            ax.plot([0.05], [SEED_SPEED], "r*", ms=10, label="seed (k = 0)")
        ax.set(xlabel="db (m)", ylabel=label)
        ax.legend(fontsize=7)
    fig.suptitle("Steady-gait descriptors versus db for five ankle stiffnesses (seed Fig 13); "
                 "x: a real foot would lift off, slip or scuff there")
    fig.tight_layout()
    C.save(fig, out, "telescopic_biped_descriptors.png", written)

    fig, ax = plt.subplots(figsize=(7, 4))
    for db, (tt, xz) in sorted(zmp_runs.items()):
        ax.plot(tt, xz, label=f"db = {db:.2f} m")
    ax.axhline(0, color="k", lw=0.5)
    ax.set(xlabel="time since heel strike (s)", ylabel="X_zmp from the ankle (m)",
           title="ZMP over one steady step, k = 20 N m (seed Fig 14)")
    ax.legend()
    C.save(fig, out, "telescopic_biped_zmp.png", written)
    prog.step("plotted")
    prog.done()

    rel_speed = abs(main_gait["walking_speed"] - SEED_SPEED) / SEED_SPEED
    summary = {
        "parameters": {"table_1": TABLE_1, "chosen": CHOSEN, "db_grid": [float(x) for x in db_grid], "k": ks,
                       "simulated_seconds": {"db_0.05": t_main, "sweep": t_sweep}, "integrator": {"method": "cvode", "rtol": 1e-9, "atol": 1e-10}},
        "steady_db_0.05_k_0": main_gait,
        "steady_db_0.05_k_0_unilateral_feet": unilateral_gait,
        "stance_foot_db_0.05_k_0": {"min_normal_force": float(fn_main.min()),
                                    "max_friction_needed": float(mu_main.max())},
        "seed_walking_speed": SEED_SPEED,
        "relative_difference_to_seed_speed": rel_speed,
        "step_length_eq44": dx_eq44,
        "step_length_relative_difference_to_eq44": abs(main_gait["step_length"] - dx_eq44) / dx_eq44,
        "sweep": sweep,
        "plots": written,
    }
    print(f"steady gait at db = 0.05 m, k = 0: {main_gait['walking_speed']:.4f} m/s (seed {SEED_SPEED} m/s), "
          f"step {main_gait['step_length']:.4f} m (eq 44: {dx_eq44:.4f} m), period {main_gait['step_period']:.4f} s, "
          f"specific resistance {main_gait['specific_resistance']:.4f}; with unilateral feet "
          f"{unilateral_gait['walking_speed']:.4f} m/s")
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
