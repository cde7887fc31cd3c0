#!/usr/bin/env python3
"""What rotor and bearing friction cost in a robot simulation: the seed arm's small-deformation
model (Table 8.2) follows 1 s of the ch. 8 PD motion (work_precision's problem), without friction
and with Coulomb + viscous rotor friction and Stribeck bearing friction on every joint,
regularised with epsilon = 1e-2, 1e-3 and 1e-4 rad/s (compliance/joint_compliance.hpp).

- Friction: rotor F_c = 0.02 N m, c = 1e-4 N m s/rad; bearing F_c = 5 N m, F_s = 8 N m,
  w_s = 0.02 rad/s (chosen: a few per cent of the joints' gravity torques).
- Each run is method="auto" at rtol 1e-5, atol 1e-4 rtol (the work-precision study's setting);
  wall time the integrator's own, the best of --repeats.
- Error: the largest tool-position difference over 1 ms outputs from the same model at rtol 1e-10.
- Effect: the largest tool-position difference from the run without friction.

Prints a markdown table; --json writes the numbers."""
import argparse
import json

import numpy as np

import flexdyn
from flexdyn.experiments import _common as C
from flexdyn.experiments.seed_ch8 import DQ, Q0, T_MOVE

T = np.linspace(0.0, 1.0, 1001)


def arm(epsilon):
    cm, sm = C.seed_arm("8.2")
    if epsilon is None:
        return sm
    params = {}
    for j in cm.compliant_joints:
        p = cm.params(j)
        p.rotor_friction = flexdyn.FrictionLaw.coulomb_viscous(0.02, 1e-4)
        p.joint_friction = flexdyn.FrictionLaw.stribeck(5.0, 8.0, 0.02)
        p.friction_epsilon = epsilon
        params[j] = p
    return flexdyn.SmallDeformationModel(flexdyn.CompliantModel(cm.rigid, params))


def run(sm, repeats, **kw):
    traj = flexdyn.PointToPointTrajectory(Q0, Q0 + DQ, T_MOVE, "second_degree")
    pd = flexdyn.PDController(sm, traj, gravity_compensation=True, velocity_feedforward=True)
    x0 = flexdyn.static_deflection(sm, Q0).q
    runs = [flexdyn.simulate(sm, x0, np.zeros(sm.nv), T, pd, **kw) for _ in range(repeats)]
    best = min(runs, key=lambda r: r.stats.wall_time)
    return best, C.tool_poses(sm, best.q)[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rows, plain_tool = [], None
    for eps in (None, 1e-2, 1e-3, 1e-4):
        sm = arm(eps)
        _, ref = run(sm, 1, method="cvode", rtol=1e-10, atol=1e-14)
        r, tool = run(sm, args.repeats, method="auto", rtol=1e-5, atol=1e-9)
        if plain_tool is None:
            plain_tool = ref
        rows.append({"epsilon": eps, "wall_ms": 1e3 * r.stats.wall_time, "steps": r.stats.steps,
                     "method": r.stats.method, "error_m": float(np.linalg.norm(tool - ref, axis=1).max()),
                     "effect_m": float(np.linalg.norm(ref - plain_tool, axis=1).max())})
    base = rows[0]["wall_ms"]
    print("| friction | epsilon (rad/s) | method | wall time (ms) | / no friction | steps | tool error (m) | "
          "friction's effect on the tool (m) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        name = "none" if r["epsilon"] is None else "rotor + bearing"
        eps = "" if r["epsilon"] is None else f"{r['epsilon']:g}"
        print(f"| {name} | {eps} | {r['method']} | {r['wall_ms']:.1f} | {r['wall_ms'] / base:.2f} | {r['steps']} | "
              f"{r['error_m']:.1e} | {r['effect_m']:.1e} |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"runs": rows}, f, indent=1)


if __name__ == "__main__":
    main()
