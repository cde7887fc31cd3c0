"""Seed ch. 7 (Figs 7.8-7.11): the Table 7.2 arm with its motor-side angles prescribed (the
inverse-dynamics problem): every joint moves 0.5 rad in 1 s, on the 2nd-degree, bang-bang and
triangular acceleration curves; the deformations are integrated (CVODE) and the motor torques
come out of the compliant inverse dynamics.

- Fig 7.8: end-effector positioning error (actual tool position minus the one the joint-angle
  sensors report) under the three curves.
- Fig 7.9: rotational deformation of joint 1 (gear twist delta_z and tilt |delta_xy|).
- Fig 7.10: link-side motor torques N u of joints 1-3 under the three curves.
- Fig 7.11: end-effector orientation error with backlash 0, 1e-4 and 1e-3 rad (r) on every
  joint (2nd-degree curve).
"""
import numpy as np

import flexdyn
from flexdyn.experiments import _common as C

Q0 = np.array([0.0, -0.6, 1.2, 0.0, 0.5, 0.0])
DQ, T_MOVE, T_END = 0.5, 1.0, 1.3
PROFILES = ["second_degree", "bang_bang", "triangular"]


def run(sm, profile, t, rtol=1e-8):
    traj = flexdyn.PointToPointTrajectory(Q0, Q0 + DQ, T_MOVE, profile)
    x0 = flexdyn.static_deflection(sm, Q0).q
    return flexdyn.simulate_prescribed(sm, traj, x0, np.zeros(sm.nx), t, rtol=rtol, atol=rtol * 1e-3)


def main():
    args, out = C.parse_args(__doc__, "out/seed_ch7")
    t = np.linspace(0.0, 0.4 if args.quick else T_END, 201 if args.quick else 1301)
    backlashes = [0.0, 1e-4, 1e-3]
    prog = C.Progress(len(PROFILES) + len(backlashes), "seed ch. 7")
    plt = C.pyplot()
    written = []
    _, sm = C.seed_arm("7.2")
    N = C.gear_ratios(sm)
    runs = {}
    for prof in PROFILES:
        runs[prof] = run(sm, prof, t)
        prog.step(prof)

    fig, ax = plt.subplots(figsize=(7, 4))
    ee = {}
    for prof, r in runs.items():
        actual, sensed, _ = C.tool_poses(sm, r.q)
        e = 1e3 * np.linalg.norm(actual - sensed, axis=1)
        ee[prof] = e
        ax.plot(t, e, label=prof.replace("_", " "))
    ax.set(xlabel="time (s)", ylabel="|actual - sensed| tool position (mm)", title="Fig 7.8: end-effector error")
    ax.legend()
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig7_8_end_effector_error.png", written)

    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for prof, r in runs.items():
        axes[0].plot(t, 1e3 * r.q[:, 6], label=prof.replace("_", " "))
        axes[1].plot(t, 1e3 * np.hypot(r.q[:, 4], r.q[:, 5]), label=prof.replace("_", " "))
    axes[0].set(ylabel="joint 1 gear twist δz (mrad)", title="Fig 7.9: rotational deformation of joint 1")
    axes[1].set(xlabel="time (s)", ylabel="joint 1 tilt |δxy| (mrad)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend()
    C.save(fig, out, "fig7_9_joint1_deformation.png", written)

    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for prof, r in runs.items():
        for j, ax in enumerate(axes):
            ax.plot(t, r.u[:, j] * N[j], label=prof.replace("_", " "))
    for j, ax in enumerate(axes):
        ax.set(ylabel=f"joint {j + 1} (N m)")
        ax.grid(alpha=0.3)
    axes[0].set_title("Fig 7.10: link-side motor torque N u")
    axes[0].legend()
    axes[-1].set_xlabel("time (s)")
    C.save(fig, out, "fig7_10_torque.png", written)

    fig, ax = plt.subplots(figsize=(7, 4))
    orient = {}
    for b in backlashes:
        _, smb = C.seed_arm("7.2", backlash=b)
        r = run(smb, "second_degree", t)
        _, _, o = C.tool_poses(smb, r.q)
        orient[f"{b:g}"] = 1e3 * np.linalg.norm(o, axis=1)
        ax.plot(t, orient[f"{b:g}"], label=f"backlash {b:g} rad")
        prog.step(f"backlash {b:g}")
    ax.set(xlabel="time (s)", ylabel="orientation error |log(R R̂ᵀ)| (mrad)",
           title="Fig 7.11: end-effector orientation error with backlash")
    ax.legend()
    ax.grid(alpha=0.3)
    C.save(fig, out, "fig7_11_orientation_error_backlash.png", written)
    prog.done()

    summary = {
        "model": "models/seed_elbow_6dof_table7_2.urdf (Table 7.2), small-deformation mode",
        "motion": {"q0_rad": Q0, "dq_rad": DQ, "duration_s": T_MOVE, "profiles": PROFILES, "t_end_s": float(t[-1])},
        "problem": "prescribed motor-side motion (inverse dynamics), deformations integrated by CVODE, rtol 1e-8",
        "max_end_effector_error_mm": {p: float(e.max()) for p, e in ee.items()},
        "max_joint1_gear_twist_mrad": {p: float(1e3 * np.abs(r.q[:, 6]).max()) for p, r in runs.items()},
        "max_link_torque_Nm": {p: np.abs(r.u * N).max(axis=0)[:3] for p, r in runs.items()},
        "max_orientation_error_mrad": {b: float(v.max()) for b, v in orient.items()},
        "cvode_steps": {p: r.stats.steps for p, r in runs.items()},
        "plots": written,
    }
    C.write_summary(out, summary, written)


if __name__ == "__main__":
    main()
