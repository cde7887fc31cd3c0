#!/usr/bin/env python3
"""Cost of one OutputFollowingController.compute (seed 002's output-following control through the
constrained dynamics) on the telescopic biped (3 outputs) and the telescopic rimless wheel (8), each
at its impact posture with one foot closed: the best of 5 passes of N calls from Python. compute
makes one constrained solve and reuses its factors for A(q) (contact_acceleration_response); the
A it uses is checked here against the difference of na + 1 full solves. Prints a table."""
import timeit

import numpy as np

import flexdyn
from flexdyn import walkers


def case(name, w, ctrl, q, v, modes, n):
    ctrl.set_modes(w.model, 0.0, modes)
    t = min(timeit.repeat(lambda: ctrl.compute(0.1, q, v), number=n, repeat=5)) / n
    # A by differences of full solves, against the response compute uses (through its inputs)
    cd = w.model.create_data()
    S = np.asarray(w.S)
    a0 = flexdyn.contact_forward_dynamics(w.model, cd, q, v, np.zeros(w.model.nv), modes)
    diff = np.column_stack([flexdyn.contact_forward_dynamics(w.model, cd, q, v, S[:, j], modes) - a0
                            for j in range(S.shape[1])])
    flexdyn.contact_forward_dynamics(w.model, cd, q, v, np.zeros(w.model.nv), modes)
    resp = flexdyn.contact_acceleration_response(w.model, cd, S)
    err = np.abs(resp - diff).max() / max(1.0, np.abs(diff).max())
    print(f"{name:<28} | {S.shape[1]:>7} | {t * 1e6:>8.2f} | {err:.1e}")


def main():
    print(f"{'walker':<28} | outputs | us/call | response vs differences (rel.)")
    b = walkers.telescopic_biped()
    qb, _ = walkers.telescopic_impact_posture(b, 0.05, 0.6)
    case("telescopic biped", b, walkers.telescopic_biped_controller(b), qb,
         walkers.rigid_rotation_velocity(b, qb, 1.2), ["stick", "open"], 20000)
    w = walkers.telescopic_rimless_wheel()
    qw, _ = walkers.telescopic_rimless_wheel_posture(w, 1.15)
    case("telescopic rimless wheel", w, walkers.telescopic_rimless_wheel_controller(w), qw,
         walkers.rigid_rotation_velocity(w, qw, 1.0), ["stick"] + ["open"] * 7, 5000)


if __name__ == "__main__":
    main()
