"""Seed 002 §3 (Figs 3, 5-7): the telescopic-legged rimless wheel walking on level ground by
stance-leg extension control. From every heel strike the new stance leg extends from l to s l over
T_set and the previous one shortens back, so that the wheel lands with its rear leg longer than its
front one: an asymmetric impact posture that tilts the centre of mass forward, so that the wheel
passes over the potential barrier at mid-stance and the strike restores what the gait needs. Heel
strike is a plastic impact with the legs locked (eq 35); the controller is output following of all
the legs' extensions through the constrained dynamics of the stance foot (eqs 36-41).

The seed's parameters are lost in its OCR except l = 1.0 m, s = 1.15 and T_set = 0.40 / 0.50 s;
the hub mass and inertia, the legs' sliding mass, the number of legs, the gains and the start are
chosen here (CHOSEN; docs/contact.md#the-telescopic-legged-rimless-wheel), and the last run shows
how the steady gait depends on them.

Runs: walking from standing (leaning 0.05 rad forward, at rest on one leg) with T_set = 0.40 s and
s = 1.05, 1.10, 1.15 (Fig 5); s = 1.15, T_set = 0.50 s from standing (Figs 6-7); the steady gait's
descriptors against s for T_set = 0.40 and 0.50 s; and its dependence on the chosen parameters.

Plots: telescopic_rimless_wheel_start.png (Fig 5: the speed of every step and the hub's angular
velocity from standing), telescopic_rimless_wheel_motion.png (Fig 6: angular velocity, the legs'
extensions, the stance foot's normal force), telescopic_rimless_wheel_stick.png (Fig 7: a stick
diagram of the steady gait), telescopic_rimless_wheel_descriptors.png (speed, period, step length,
specific resistance against s). summary.json: the parameters, the steady gaits (with the step
length against the law of cosines of the impact posture, and the energy theorem over a step) and
the sweeps.
"""
import numpy as np

import flexdyn
from flexdyn import gait, walkers
from flexdyn.experiments import _common as C

SEED = dict(leg_length=1.0, extension_ratio=1.15, T_set_fig5=0.40, T_set_fig6=0.50)
# not in the seed's surviving text: chosen here (README, docs/contact.md)
CHOSEN = dict(hub_mass=10.0, hub_inertia=0.5, leg_mass=0.2, spokes=8, friction=2.0, kp=400.0, kd=40.0,
              profile="second_degree", lean=0.05, gravity=9.81,
              start="at rest on leg 0, leaning `lean` rad forward, every leg at l")


def walk(s, T_set, t_end, dt=2e-3, **params):
    """Walks from standing for t_end seconds; returns (wheel, result, Gait, error text or None)."""
    p = {k: params.get(k, CHOSEN[k]) for k in ("hub_mass", "hub_inertia", "leg_mass", "spokes", "friction", "gravity")}
    w = walkers.telescopic_rimless_wheel(leg_length=SEED["leg_length"], **p)
    lean = params.get("lean", CHOSEN["lean"])
    q0 = np.zeros(w.model.nq)
    q0[w.THETA] = lean
    q0[w.X], q0[w.Z] = w.leg_length * np.sin(lean), w.leg_length * np.cos(lean)
    ctrl = walkers.telescopic_rimless_wheel_controller(w, s, T_set, kp=CHOSEN["kp"], kd=CHOSEN["kd"],
                                                       profile=CHOSEN["profile"])
    t = np.linspace(0.0, t_end, int(round(t_end / dt)) + 1)
    try:
        res = flexdyn.simulate(w.model, q0, np.zeros(w.model.nv), t, controller=ctrl, method="cvode",
                               rtol=1e-9, atol=1e-10)
    except flexdyn.SimulationError as e:
        return w, None, None, str(e)
    power = np.asarray(res.u)[:, 3:] * np.asarray(res.v)[:, 3:]
    return w, res, gait.gait(w.model, res, actuator_power=power), None


def steady(w, g, s):
    d = g.descriptors()
    d["steady"] = g.converged(1e-6, 3)
    d["steps"] = len(g.steps)
    d["step_length_law_of_cosines"] = walkers.telescopic_rimless_wheel_posture(w, s)[1]
    # the energy theorem over the last step: what the legs put in is what the strike takes out
    d["input_work_over_strike_loss"] = g.last().input_work / g.last().strike_loss
    return d


def outcome(g, err):
    """What the wheel does: 'walks' (the last three steps agree to 1e-6), 'settling' (walking
    forward, not yet steady), 'rocks' (back and forth between two feet: too little extension to pass
    the barrier), 'leaves the ground' (too much: all feet in the air, where the controller has no
    phase), or 'stops' (fewer than three steps)."""
    if err is not None:
        return "leaves the ground" if "closed contacts {}" in err else "fails"
    if len(g.steps) < 3:
        return "stops"
    lengths = np.array([st.length for st in g.steps[-4:]])
    if np.any(lengths > 0) and np.any(lengths < 0):
        return "rocks"
    return "walks" if g.converged(1e-6, 3) else "settling"


def sweep_row(s, T_set, t_end, **params):
    w, res, g, err = walk(s, T_set, t_end, **params)
    row = {"s": s, "T_set": T_set, **params, "outcome": outcome(g, err)}
    if err is not None:
        row["error"] = err
    elif len(g.steps) >= 3:
        row.update(steady(w, g, s))
    return row


def sweep_case(s, T_set, t_end, params=None):
    """sweep_row as a flexdyn.sweep case (the row kept whole)."""
    return {"row": sweep_row(s, T_set, t_end, **(params or {}))}


def case_row(case):
    """The row of a finished sweep case (a failure of the case itself is an error here)."""
    if isinstance(case["error"], str):
        raise RuntimeError(f"s = {case['s']}, T_set = {case['T_set']}: {case['error']}")
    return case["row"]


def main():
    args, out = C.parse_args(__doc__, "out/telescopic_rimless_wheel")
    quick = args.quick
    s_grid = [1.05, 1.10, 1.15] if quick else [1.02, 1.04, 1.06, 1.08, 1.10, 1.12, 1.14, 1.16, 1.18, 1.20]
    T_grid = [0.40, 0.50]
    fig5_s = [1.05, 1.10, 1.15]
    t_end = 12.0 if quick else 20.0
    sens = [] if quick else [dict(hub_inertia=0.1), dict(hub_inertia=2.0), dict(leg_mass=0.05), dict(leg_mass=0.5),
                             dict(spokes=6), dict(spokes=10), dict(lean=0.02)]
    prog = C.Progress(len(fig5_s) + 1 + 2 + 1, "telescopic rimless wheel")

    fig5 = {}
    for s in fig5_s:
        fig5[s] = walk(s, SEED["T_set_fig5"], t_end)
        prog.step(f"Fig 5: s = {s}")
    w6, res6, g6, err6 = walk(SEED["extension_ratio"], SEED["T_set_fig6"], t_end)
    if err6 is not None:
        raise flexdyn.SimulationError(err6)
    main_gait = steady(w6, g6, SEED["extension_ratio"])
    prog.step("Figs 6-7: s = 1.15, T_set = 0.50")
    # the (T_set, s) grid and the sensitivity runs: flexdyn.sweep cases, on every core
    grid = flexdyn.sweep(sweep_case, {"T_set": T_grid, "s": s_grid, "t_end": [t_end]}, progress=True)
    sweep = {f"{T:.2f}": [] for T in T_grid}
    for _, case in grid.iterrows():
        sweep[f"{case['T_set']:.2f}"].append(case_row(case))
    prog.step(f"{len(grid)} cases of (T_set, s)")
    sensitivity = []
    if sens:
        runs = flexdyn.sweep(sweep_case, [{"s": SEED["extension_ratio"], "T_set": SEED["T_set_fig6"], "t_end": t_end,
                                           "params": p} for p in sens], progress=True)
        sensitivity = [case_row(case) for _, case in runs.iterrows()]
    prog.step("sensitivity")

    written = []
    plt = C.pyplot()
    # Fig 5: from standing, T_set = 0.40
    fig, axs = plt.subplots(1, 2, figsize=(11, 4))
    for s, (w, r, g, err) in fig5.items():
        if err is not None:
            continue
        axs[0].plot([st.t_end for st in g.steps], [st.speed for st in g.steps], "o-", ms=3, label=f"s = {s}")
        axs[1].plot(np.asarray(r.t), np.asarray(r.v)[:, w.THETA], lw=1, label=f"s = {s}")
    axs[0].set_xlabel("t (s)")
    axs[0].set_ylabel("speed of each step (m/s)")
    axs[0].set_title(f"From standing, T_set = {SEED['T_set_fig5']} s (Fig 5)")
    axs[1].set_xlabel("t (s)")
    axs[1].set_ylabel("hub angular velocity (rad/s)")
    for a in axs:
        a.legend(fontsize=8)
    C.save(fig, out, "telescopic_rimless_wheel_start.png", written)

    # Fig 6: s = 1.15, T_set = 0.50
    t6 = np.asarray(res6.t)
    show = t6 <= min(6.0, t6[-1])
    fig, axs = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    axs[0].plot(t6[show], np.asarray(res6.v)[show, w6.THETA], "k", lw=1)
    axs[0].set_ylabel("dtheta/dt (rad/s)")
    for j in range(4):
        axs[1].plot(t6[show], w6.leg_length + np.asarray(res6.q)[show, 3 + j], lw=1, label=f"leg {j}")
    axs[1].set_ylabel("leg length (m)")
    axs[1].legend(fontsize=7, ncol=4)
    fn = np.asarray(res6.normal_force)
    for j in range(4):
        axs[2].plot(t6[show], fn[show, j], lw=1, label=f"foot {j}")
    axs[2].set_ylabel("normal force (N)")
    axs[2].set_xlabel("t (s)")
    axs[2].legend(fontsize=7, ncol=4)
    axs[0].set_title(f"s = {SEED['extension_ratio']}, T_set = {SEED['T_set_fig6']} s from standing (Fig 6)")
    C.save(fig, out, "telescopic_rimless_wheel_motion.png", written)

    # Fig 7: stick diagram of the steady gait
    fig, ax = plt.subplots(figsize=(11, 3.2))
    last = g6.steps[-2:]
    sel = np.nonzero((t6 >= last[0].t_start) & (t6 <= last[-1].t_end))[0][::12]
    q6 = np.asarray(res6.q)
    for i in sel:
        hub = q6[i, :2]
        for j in range(w6.spokes):
            beta = 2 * np.pi * j / w6.spokes - q6[i, w6.THETA]
            L = w6.leg_length + q6[i, 3 + j]
            foot = hub + L * np.array([np.sin(beta), -np.cos(beta)])
            ax.plot([hub[0], foot[0]], [hub[1], foot[1]], color="0.6" if foot[1] > 1e-6 else "k", lw=0.6)
        ax.plot(*hub, "o", color="C3", ms=2)
    ax.axhline(0, color="k", lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_title("Stick diagram of the steady gait, two steps (Fig 7; legs on the ground in black)")
    C.save(fig, out, "telescopic_rimless_wheel_stick.png", written)

    # descriptors against s
    fig, axs = plt.subplots(2, 2, figsize=(10, 7))
    keys = [("walking_speed", "speed (m/s)"), ("step_period", "period (s)"), ("step_length", "step length (m)"),
            ("specific_resistance", "specific resistance")]
    for i, (T, rows) in enumerate(sweep.items()):
        ok = [r for r in rows if r["outcome"] in ("walks", "settling")]
        for a, (k, lab) in zip(axs.flat, keys):
            a.plot([r["s"] for r in ok], [r[k] for r in ok], "o-", ms=4, color=f"C{i}", label=f"T_set = {T} s")
            a.set_xlabel("extension ratio s")
            a.set_ylabel(lab)
        for r in rows:
            if r["outcome"] in ("rocks", "leaves the ground"):
                axs[0, 0].axvline(r["s"], color=f"C{i}", ls=":" if r["outcome"] == "rocks" else "--", lw=1)
    law = [walkers.telescopic_rimless_wheel_posture(w6, s)[1] for s in s_grid]
    axs[1, 0].plot(s_grid, law, "k:", lw=1, label="law of cosines")
    for a in axs.flat:
        a.legend(fontsize=7)
    axs[0, 0].set_title("gait against s (dotted: rocks; dashed: leaves the ground)", fontsize=9)
    C.save(fig, out, "telescopic_rimless_wheel_descriptors.png", written)
    prog.step("plotted")
    prog.done()

    summary = {
        "parameters": {"seed": SEED, "chosen": CHOSEN, "s_grid": s_grid, "T_set_grid": T_grid,
                       "simulated_seconds": t_end, "integrator": {"method": "cvode", "rtol": 1e-9, "atol": 1e-10}},
        "steady_s_1.15_T_0.50": main_gait,
        "from_standing_T_0.40": {f"{s}": {"outcome": outcome(g, err),
                                          **(steady(w, g, s) if err is None and len(g.steps) >= 3 else {"error": err})}
                                 for s, (w, r, g, err) in fig5.items()},
        "sweep": sweep,
        "sensitivity_s_1.15_T_0.50": sensitivity,
        "plots": written,
    }
    print(f"steady gait at s = 1.15, T_set = 0.50 s: {main_gait['walking_speed']:.4f} m/s, step "
          f"{main_gait['step_length']:.4f} m (law of cosines {main_gait['step_length_law_of_cosines']:.4f} m), "
          f"period {main_gait['step_period']:.4f} s, specific resistance {main_gait['specific_resistance']:.4f}")
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
