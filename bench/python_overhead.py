#!/usr/bin/env python3
"""Python-side cost of flexdyn: per-call time of the bindings in a Python loop versus the batched
API (many states in one call), on UR5 and the seed's compliant arm. Prints a table; --json FILE."""
import argparse
import json
import time

import numpy as np

import flexdyn
from flexdyn.reference_data import example_robot_data_dir


def per_state(fn, n_states, repeats=7):
    best = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best.append((time.perf_counter() - t0) / n_states)
    return float(np.median(best))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json")
    ap.add_argument("--states", type=int, default=2000)
    args = ap.parse_args()
    N = args.states
    rng = np.random.default_rng(0)
    rows = []
    robots = []
    rd = example_robot_data_dir()
    if rd is not None:
        robots.append(("ur5", flexdyn.load_urdf(rd / "ur_description/urdf/ur5_robot.urdf")))
    import pathlib
    models = pathlib.Path(__file__).resolve().parents[1] / "models"
    robots.append(("planar_2r", flexdyn.load_urdf(models / "planar_2r.urdf")))
    for name, m in robots:
        d = m.create_data()
        Q = np.array([flexdyn.random_configuration(m, k) for k in range(N)])
        V, A = rng.uniform(-1, 1, (2, N, m.nv))
        loop = per_state(lambda: [flexdyn.rnea(m, d, Q[k], V[k], A[k]) for k in range(N)], N)
        batch = per_state(lambda: flexdyn.rnea_batch(m, d, Q, V, A), N)
        rows.append({"name": "rnea", "model": name, "nv": m.nv, "loop_us": 1e6 * loop, "batch_us": 1e6 * batch,
                     "ratio": loop / batch})
    cm = flexdyn.load_compliant_urdf(models / "seed_elbow_6dof.urdf")
    cd = cm.create_data()
    q0 = cm.undeformed_configuration(np.zeros(6))
    Q = np.array([flexdyn.integrate(cm.augmented, q0, 1e-4 * rng.normal(size=cm.nv)) for _ in range(N)])
    V = 1e-3 * rng.normal(size=(N, cm.nv))
    U = rng.normal(size=(N, cm.nu))
    loop = per_state(lambda: [flexdyn.compliant_forward_dynamics(cm, cd, Q[k], V[k], U[k]) for k in range(N)], N)
    batch = per_state(lambda: flexdyn.compliant_forward_dynamics_batch(cm, cd, Q, V, U), N)
    rows.append({"name": "compliant_forward_dynamics", "model": "seed_elbow_6dof", "nv": cm.nv,
                 "loop_us": 1e6 * loop, "batch_us": 1e6 * batch, "ratio": loop / batch})
    sm = flexdyn.SmallDeformationModel(cm)
    sd = sm.create_data()
    X = np.array([sm.undeformed_state(np.zeros(6)) for _ in range(N)]) + 1e-4 * rng.normal(size=(N, sm.nx))
    XD = 1e-3 * rng.normal(size=(N, sm.nx))
    loop = per_state(lambda: [flexdyn.small_deformation_forward_dynamics(sm, sd, X[k], XD[k], U[k]) for k in range(N)], N)
    batch = per_state(lambda: flexdyn.small_deformation_forward_dynamics_batch(sm, sd, X, XD, U), N)
    rows.append({"name": "small_deformation_forward_dyn", "model": "seed_elbow_6dof", "nv": sm.nx,
                 "loop_us": 1e6 * loop, "batch_us": 1e6 * batch, "ratio": loop / batch})
    print(f"Python loop versus batched call, {N} states, median of 7 runs (µs per state)")
    print(f"{'algorithm':28s} {'model':16s} {'nv':>4s} {'loop':>9s} {'batched':>9s} {'loop/batched':>13s}")
    for r in rows:
        print(f"{r['name']:28s} {r['model']:16s} {r['nv']:4d} {r['loop_us']:9.2f} {r['batch_us']:9.2f} {r['ratio']:13.1f}")
    print("The loop pays the binding overhead (argument conversion and checks) on every call; the batched\n"
          "API pays it once per array. Target: batched >= 10x cheaper per state for small models.")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
