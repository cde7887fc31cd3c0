"""Compliant contact converging to rigid contact (issue 16): a block dropped onto an incline above
its friction angle lands and slides down. The rigid formulation lands it by a plastic impact and
slides it at g (sin theta - mu cos theta); the compliant one (Hunt-Crossley normal force with a
strong dissipation, friction regularised over 1e-4 m/s) as a stiff damped spring. As the stiffness
grows the compliant motion and normal force approach the rigid ones.

Plots: contact_convergence_motion.png (distance slid and height above the slope), and
contact_convergence_force.png (normal force; the rigid impact's impulse as a bar). summary.json:
the parameters, the rigid landing time and impulse, and per stiffness the largest position
difference to the rigid run and the final normal force.
"""
import numpy as np

import flexdyn
from flexdyn.experiments import _common as C

BLOCK = """<robot name="block"><link name="block"><inertial><mass value="1.0"/>
<inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link></robot>"""
THETA, MU, DROP = 0.5, 0.4, 0.02
STIFFNESS = (1e4, 1e5, 1e6, 1e7)


def block(theta, mu, k=1e6, alpha=20.0):
    """The block as a point contact at its centre of mass (friction makes no moment) on the incline
    through the origin rising along +x."""
    cm = flexdyn.ContactModel(flexdyn.load_urdf_string(BLOCK, floating_base=True))
    cm.add_contact("block", "block", normal=[-np.sin(theta), 0, np.cos(theta)], friction=mu, stiffness=k,
                   dissipation=alpha, stiction_speed=1e-4)
    return cm


def main():
    args, out = C.parse_args(__doc__, "out/contact_convergence")
    n = np.array([-np.sin(THETA), 0, np.cos(THETA)])
    down = np.array([-np.cos(THETA), 0, -np.sin(THETA)])
    t = np.linspace(0, 0.3 if args.quick else 0.5, 1501 if args.quick else 2501)
    stiffness = STIFFNESS[:3] if args.quick else STIFFNESS
    q0 = flexdyn.neutral(block(THETA, MU).robot)
    q0[:3] = DROP * n
    v0 = np.zeros(6)
    prog = C.Progress(len(stiffness) + 1, "contact convergence")
    rigid = flexdyn.simulate(block(THETA, MU), q0, v0, t, method="erk", rtol=1e-11, atol=1e-13)
    prog.step("rigid")
    land = next(e for e in rigid.events if e.kind == "touchdown")
    runs = {}
    for k in stiffness:
        runs[k] = flexdyn.simulate(block(THETA, MU, k), q0, v0, t, method="cvode", rtol=1e-9, atol=1e-12,
                                   contact_model="compliant", max_step=2e-4)
        prog.step(f"k = {k:.0e}")
    prog.done()

    def slid(r):
        return r.q[:, :3] @ down

    def height(r):
        return r.q[:, :3] @ n

    plt = C.pyplot()
    written = []
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    axes[0].plot(t, slid(rigid), "k-", lw=2, label="rigid")
    axes[1].plot(t, 1e3 * height(rigid), "k-", lw=2, label="rigid")
    for k, r in runs.items():
        axes[0].plot(t, slid(r), "--", lw=1, label=f"compliant, k = {k:.0e}")
        axes[1].plot(t, 1e3 * height(r), "--", lw=1, label=f"compliant, k = {k:.0e}")
    axes[0].set(xlabel="t (s)", ylabel="distance slid down the slope (m)", title="Motion")
    axes[1].set(xlabel="t (s)", ylabel="height above the slope (mm)", title="Landing", ylim=(-1, 1e3 * DROP * 1.1))
    axes[0].legend(fontsize=8)
    C.save(fig, out, "contact_convergence_motion.png", written)

    fig, ax = plt.subplots(figsize=(7, 3.8))
    for k, r in runs.items():
        ax.plot(t, r.normal_force[:, 0], lw=1, label=f"compliant, k = {k:.0e} N/m^1.5")
    steady = 9.81 * np.cos(THETA)
    after = t > land.t
    ax.plot(t[after], rigid.normal_force[after, 0], "k-", lw=2, label="rigid (after the impact)")
    ax.axvline(land.t, color="k", ls=":", lw=1)
    ax.set(xlabel="t (s)", ylabel="normal force (N)", yscale="symlog", ylim=(0, None),
           title=f"Normal force; the rigid impact: {land.normal_impulse:.3f} N s at t = {land.t:.4f} s")
    ax.axhline(steady, color="gray", lw=0.5)
    ax.legend(fontsize=8)
    C.save(fig, out, "contact_convergence_force.png", written)

    rows = {f"{k:.0e}": {"max_position_difference_m": float(np.abs(r.q[:, :3] - rigid.q[:, :3]).max()),
                         "final_normal_force_N": float(r.normal_force[-1, 0])} for k, r in runs.items()}
    summary = {
        "parameters": {"mass": 1.0, "theta": THETA, "mu": MU, "drop_m": DROP, "dissipation": 20.0,
                       "stiction_speed": 1e-4, "stiffness": list(stiffness)},
        "rigid": {"landing_time_s": land.t, "impulse_Ns": land.normal_impulse,
                  "slide_acceleration": 9.81 * (np.sin(THETA) - MU * np.cos(THETA))},
        "compliant": rows,
        "plots": written,
    }
    for k, r in rows.items():
        print(f"k = {k}: max position difference to rigid {r['max_position_difference_m']:.2e} m")
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
