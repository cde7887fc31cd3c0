#!/usr/bin/env python3
"""What compliance-aware calibration costs (issue 18): the seed's Meca500 (robot A of
flexdyn.experiments.calibration: Table 4.2's geometry, 2000 N m/rad joints under gravity and a
0.5 kg payload, 10 um / 50 urad measurement noise) calibrated from 500 measured poses for 42
parameters: theta_offset, d, a, alpha of its 7 rows, beta of row 2, the tool offset, and the axial and tilt
stiffness of its 6 joints.

- calibrate with the exact deflection (the default: the linear-spring fit, then the engine's
  static deflection) and with the linear-spring model alone; wall time (best of --repeats),
  iterations, the fit's rms residual and the held-out error on 500 other poses;
- one identification Jacobian per pose (6 x 59, every parameter and stiffness, autodiff through
  the linear-spring model) against central differences of the exact deflected pose (118 static
  deflections), time and largest difference relative to the column.

Prints a markdown table; --json writes the numbers."""
import argparse
import json
import time

import numpy as np

from flexdyn import calibration as cal
from flexdyn.experiments import calibration as E


def parameters():
    names = [f"{w}[{i}]" for i in range(1, 8) for w in ("theta_offset", "d", "a", "alpha")]
    return names + ["beta[2]", "tool.z"] + E.stiffness_parameters()


def best_time(fn, repeats):
    best, out = np.inf, None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--poses", type=int, default=500)
    ap.add_argument("--json", help="write the numbers here")
    args = ap.parse_args()
    rng = np.random.default_rng(7)
    nominal, actual = E.meca500(E.MECA_NOMINAL), E.meca500(E.MECA_ACTUAL)
    truth = E.compliance(E.STIFFNESS["A"])
    Q, Qt = E.uniform_poses(args.poses, rng), E.uniform_poses(500, rng)
    Y = E.measure(cal.deflected_poses(actual, truth, Q), rng)
    Yt = cal.deflected_poses(actual, truth, Qt)
    names = parameters()
    rows, numbers = [], {"poses": args.poses, "parameters": len(names)}
    for mode in ("exact", "linear"):
        wall, res = best_time(lambda: cal.calibrate(nominal, Q, Y, parameters=names, compliance=E.compliance(1500.0),
                                                     orientation_weight=0.2, deflection=mode), args.repeats)
        held = np.linalg.norm(cal.deflected_poses(res.robot, res.compliance, Qt)[:, :3, 3] - Yt[:, :3, 3], axis=1)
        numbers[mode] = {"wall_s": wall, "iterations": len(res.iterations) - 1, "rank": res.identifiability["rank"],
                         "rms_residual_m": res.iterations[-1]["rms_position"], "held_out_max_m": float(held.max()),
                         "message": res.message}
        rows.append(f"| {mode} | {wall:.2f} | {len(res.iterations) - 1} | {res.identifiability['rank']} of {len(names)} | "
                    f"{res.iterations[-1]['rms_position']:.2e} | {held.max():.2e} |")
    # one identification Jacobian: autodiff against central differences of the exact deflection
    comp = truth
    q = Q[0]
    p0 = actual.parameters

    def exact(robot, c):
        T = cal.deflected_pose(robot, c, q)
        return T

    T0 = exact(actual, comp)

    def pose_vector(T):
        return np.r_[T[:3, 3], E.rotation_log((T0[:3, :3].T @ T[:3, :3])[None])[0]]

    def fd():
        cols = []
        for k in range(p0.size):
            h = 1e-6
            pp, pm = p0.copy(), p0.copy()
            pp[k] += h
            pm[k] -= h
            cols.append((pose_vector(exact(actual.with_parameters(pp), comp)) -
                         pose_vector(exact(actual.with_parameters(pm), comp))) / (2 * h))
        for kind in ("axial", "tilt"):
            for j in range(6):
                ka, kt = comp.axial_stiffness.copy(), comp.tilt_stiffness.copy()
                k = (ka if kind == "axial" else kt)[j]
                h = 1e-4 * k
                up, dn = (ka.copy(), kt.copy()), (ka.copy(), kt.copy())
                (up[0] if kind == "axial" else up[1])[j] += h
                (dn[0] if kind == "axial" else dn[1])[j] -= h
                cols.append((pose_vector(exact(actual, comp.with_stiffness(*up))) -
                             pose_vector(exact(actual, comp.with_stiffness(*dn)))) / (2 * h))
        return np.array(cols).T

    t_ad, J = best_time(lambda: cal.identification_jacobian(actual, q, True, comp), max(args.repeats, 5))
    t_fd, Jfd = best_time(fd, args.repeats)
    scale = np.maximum(np.linalg.norm(Jfd, axis=0), 1e-12)
    rel = float((np.linalg.norm(J - Jfd, axis=0) / scale)[np.linalg.norm(Jfd, axis=0) > 1e-10].max())
    numbers["jacobian"] = {"autodiff_ms": t_ad * 1e3, "finite_differences_ms": t_fd * 1e3, "speedup": t_fd / t_ad,
                           "max_relative_difference": rel, "shape": list(J.shape)}
    print(f"Meca500 A, {args.poses} measured poses (position and orientation), {len(names)} parameters, starting "
          f"from the nominal table and 1500 N m/rad everywhere; best of {args.repeats}.\n")
    print("| deflection model | wall time (s) | iterations | rank | rms residual (m) | held-out max error (m) |")
    print("|---|---|---|---|---|---|")
    print("\n".join(rows))
    held = numbers["exact"]["message"].split("there): ")[-1] if "held" in numbers["exact"]["message"] else "none"
    print(f"\nSprings the fit made <= 0 and held at the guess (weakly loaded on these poses): {held}.")
    print(f"\nOne identification Jacobian ({J.shape[0]} x {J.shape[1]}): autodiff {t_ad * 1e3:.3f} ms, central "
          f"differences of the exact deflection {t_fd * 1e3:.1f} ms ({t_fd / t_ad:.0f}x); largest column "
          f"difference {rel:.1e} of the column (the linear-spring model's O(delta)).")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(numbers, f, indent=1)


if __name__ == "__main__":
    main()
