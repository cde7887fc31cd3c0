"""Seed 002 (section 2, the passive gait): the rimless wheel rolling down a slope on its spokes,
simulated by flexdyn's event-driven rigid contact (ContactModel: each foot a point contact with
the slope, plastic heel strikes by the impact map, the trailing foot released by its impulse), from
a start away from the steady gait until the gait is steady, against the rimless wheel's closed-form
limit cycle (McGeer 1990; Coleman, Chatterjee and Ruina 1997; derived in
docs/contact.md#the-rimless-wheel).

Plots: the angular velocity over time with the heel strikes (rimless_wheel_omega.png), the
convergence of the post-impact angular velocity to the closed form (rimless_wheel_convergence.png),
the phase portrait of the stance leg (rimless_wheel_phase.png) and a stick diagram of the steady
gait (rimless_wheel_stick.png). summary.json: the parameters, the simulated steady
omega_after_impact and step_period, the closed forms and their relative differences.
"""
import numpy as np

import flexdyn
from flexdyn import walkers
from flexdyn.experiments import _common as C

PARAMETERS = dict(mass=2.0, leg_length=1.0, spokes=10, slope=0.08, hub_inertia=0.2, gravity=9.81)
START = 0.7  # the first stance starts at this fraction of the steady post-impact angular velocity


def simulate_wheel(w, omega0, t_end, method="erk", rtol=1e-12, atol=1e-13):
    q0, v0 = walkers.rimless_wheel_state(w, omega0)
    t = np.linspace(0.0, t_end, int(round(t_end / 0.005)) + 1)
    res = flexdyn.simulate(w.model, q0, v0, t, method=method, rtol=rtol, atol=atol)
    strikes = [e for e in res.events if e.kind == "touchdown"]
    return res, strikes


def stick_diagram(ax, w, q, color):
    """The wheel at configuration q: hub and spokes, in the slope's frame (x along it)."""
    s = w.slope
    rot = np.array([[np.cos(s), -np.sin(s)], [np.sin(s), np.cos(s)]])  # world (x, z) -> along / across the slope
    hub = rot @ np.array([q[0], q[1]])
    for k in range(w.spokes):
        beta = 2 * np.pi * k / w.spokes - q[2]
        foot = np.array([q[0], q[1]]) + w.leg_length * np.array([np.sin(beta), -np.cos(beta)])
        f = rot @ foot
        ax.plot([hub[0], f[0]], [hub[1], f[1]], "-", color=color, lw=0.8)
    ax.plot(hub[0], hub[1], "o", color=color, ms=4)


def main():
    args, out = C.parse_args(__doc__, "out/rimless_wheel")
    w = walkers.rimless_wheel(**PARAMETERS)
    cf = walkers.rimless_wheel_limit_cycle(w)
    steps_wanted = 45 if args.quick else 80
    t_end = steps_wanted * cf["step_period"] * 1.05
    prog = C.Progress(2, "rimless wheel")
    res, strikes = simulate_wheel(w, START * cf["omega_after_impact"], t_end)
    prog.step("simulated")
    omega = np.array([e.v_after[2] for e in strikes])
    t_strike = np.array([e.t for e in strikes])
    periods = np.diff(t_strike)
    om_sim, T_sim = float(omega[-1]), float(periods[-1])
    rel_om = abs(om_sim - cf["omega_after_impact"]) / cf["omega_after_impact"]
    rel_T = abs(T_sim - cf["step_period"]) / cf["step_period"]
    # what each heel strike keeps, against c = (I + m l^2 cos 2 alpha) / (I + m l^2)
    ratio = np.array([e.v_after[2] / e.v_before[2] for e in strikes])

    plt = C.pyplot()
    written = []
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(res.t, res.v[:, 2], lw=1)
    ax.plot(t_strike, omega, "k.", ms=3, label="just after a heel strike")
    ax.axhline(cf["omega_after_impact"], color="r", ls="--", lw=0.8, label="closed form, steady")
    ax.set(xlabel="t (s)", ylabel="angular velocity (rad/s)", title="Rimless wheel: passive gait from a slow start")
    ax.legend()
    C.save(fig, out, "rimless_wheel_omega.png", written)

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.semilogy(np.arange(1, len(omega) + 1), np.abs(omega - cf["omega_after_impact"]) / cf["omega_after_impact"], "o-",
                ms=3, label="|omega+ - closed form| / closed form")
    ax.semilogy(np.arange(1, len(periods) + 1) + 0.5, np.abs(periods - cf["step_period"]) / cf["step_period"], "s-", ms=3,
                label="|step period - closed form| / closed form")
    ax.axhline(1e-6, color="gray", ls=":", lw=0.8)
    ax.set(xlabel="step", ylabel="relative difference", title="Convergence to the limit cycle")
    ax.legend()
    C.save(fig, out, "rimless_wheel_convergence.png", written)

    fig, ax = plt.subplots(figsize=(6, 4))
    # stance-leg angle from the vertical: psi = theta - (the number of strikes so far) 2 alpha
    k = np.searchsorted(t_strike, res.t, side="right")
    psi = res.q[:, 2] - k * 2 * w.half_angle
    for j in range(k.max() + 1):  # one curve per stance; the heel strikes are the jumps between them
        sel = k == j
        ax.plot(psi[sel], res.v[sel, 2], "-", lw=0.8, color=plt.cm.viridis(j / max(k.max(), 1)))
    ax.plot([w.slope + w.half_angle, w.slope - w.half_angle], [cf["omega_before_impact"], cf["omega_after_impact"]],
            "r:", lw=1, label="heel strike of the closed-form cycle")
    ax.legend(loc="lower right")
    ax.set(xlabel="stance leg angle from the vertical (rad)", ylabel="angular velocity (rad/s)",
           title="Phase portrait: spiralling onto the limit cycle")
    C.save(fig, out, "rimless_wheel_phase.png", written)

    fig, ax = plt.subplots(figsize=(9, 2.6))
    last = np.searchsorted(res.t, t_strike[-3])
    for i in range(last, len(res.t), 20):
        stick_diagram(ax, w, res.q[i], plt.cm.viridis((i - last) / max(len(res.t) - last, 1)))
    ax.axhline(0, color="k", lw=1)
    ax.set_aspect("equal")
    ax.set(xlabel="along the slope (m)", ylabel="(m)", title="Stick diagram of the steady gait (two steps)")
    C.save(fig, out, "rimless_wheel_stick.png", written)
    prog.step("plotted")
    prog.done()

    summary = {
        "parameters": dict(PARAMETERS, friction=1.0, restitution=0.0, start_omega=START * cf["omega_after_impact"]),
        "omega_after_impact": om_sim,
        "step_period": T_sim,
        "closed_form": cf,
        "relative_difference": {"omega_after_impact": rel_om, "step_period": rel_T},
        "heel_strike_ratio": {"simulated_last": float(ratio[-1]), "closed_form": cf["restitution_ratio"]},
        "steps": len(strikes),
        "mode_changes": len(res.events),
        "integrator": {"method": res.stats.method, "rtol": 1e-12, "atol": 1e-13, **C.stats_dict(res.stats)},
        "plots": written,
    }
    print(f"steady omega after impact {om_sim:.10f} rad/s (closed form {cf['omega_after_impact']:.10f}, "
          f"rel. diff. {rel_om:.1e}); step period {T_sim:.10f} s (closed form {cf['step_period']:.10f}, "
          f"rel. diff. {rel_T:.1e}) after {len(strikes)} steps")
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
