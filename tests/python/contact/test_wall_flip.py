"""Seed 003's wall flip of the dual-mass model (flexdyn.walkers.WallFlipPlan,
flexdyn.experiments.wall_flip): the model's centroidal quantities against the engine, the flight
against the laws of a free body (angular momentum about the centre of mass kept, the centre on a
parabola at -g), the wall's impulse against the change of momentum, and the flip itself."""
import dataclasses

import numpy as np
import pytest

import flexdyn
from flexdyn import walkers
from flexdyn.experiments import wall_flip as WF


@pytest.fixture(scope="module")
def nominal():
    w, res, desired, _ = WF.flip()
    return w, res, desired


def test_the_runners_body_velocities_give_the_engines_kinetic_energy():
    """walkers.DualMass computes its bodies' centres and velocities by hand (for the angular
    momentum); their kinetic energy is the engine's v M v / 2 (CRBA) at random states."""
    w = walkers.dual_mass()
    robot = w.model.robot
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, v = rng.normal(size=5), rng.normal(size=5)
        M = flexdyn.crba(robot, robot.create_data(), q)
        centres, vels, rates = w._bodies(q, v)
        K = sum(0.5 * m * vb @ vb + 0.5 * I * r * r for m, I, vb, r in zip(w.masses, w.inertias, vels, rates))
        assert K == pytest.approx(0.5 * v @ M @ v, rel=1e-12)
        # and the centres are where the engine puts the bodies' frames and centres
        d = robot.create_data()
        flexdyn.forward_kinematics(robot, d, q)
        for i, c in zip((3, 4, 5), centres):  # thigh (on the base's pitch joint), shank (leg), trunk (waist)
            X = np.asarray(d.oMi[i])
            world = X[:3, :3] @ np.asarray(robot.body_com(i)) + X[:3, 3]
            assert np.allclose(world[[0, 2]], c, atol=1e-12)
    c = w.centre_of_mass(np.zeros(5))
    assert c[0] == pytest.approx(0.0) and c[1] == pytest.approx((35 * 0.3 - 16 * 0.2 + 9 * 0.25) / 60)


def test_in_flight_the_angular_momentum_is_kept_and_the_centre_of_mass_falls_at_g(nominal):
    """Between the wall's lift-off and the landing no external force acts but gravity, which has no
    moment about the centre of mass; the waist and leg inputs are internal. So the angular momentum
    about the centre (computed by hand from the bodies) stays constant and the centre of mass moves
    on a parabola with acceleration -g, whatever the controller does."""
    w, res, _ = nominal
    ch = WF.flight_checks(w, res)
    assert ch["angular_momentum_takeoff"] < -10  # a backward turn, tens of kg m^2/s
    assert ch["angular_momentum_relative_drift"] < 1e-6
    assert ch["centre_of_mass_vertical_acceleration"] == pytest.approx(-9.81, rel=1e-6)
    assert ch["centre_of_mass_parabola_residual"] < 1e-7


def test_the_walls_impulse_is_the_change_of_momentum_over_the_stance(nominal):
    """From just after the foot's impact to the lift-off, the wall's force (normal and friction,
    as recorded every millisecond) plus gravity changes the momentum m v_c (to the trapezoidal
    rule's accuracy on the 1 ms samples)."""
    w, res, _ = nominal
    ch = WF.flight_checks(w, res)
    assert ch["impulse_relative_error"] < 2e-3


def test_the_tracked_sequence_pushes_like_the_seeds_runners_and_turns_three_quarters(nominal):
    """The chosen plan: one touch of the wall, pushing (never pulling) with a mean force within the
    seed's successful flips (1.02 +- 0.24 body weights, two deviations) and a peak below its largest
    (2.29), the friction inside the cone; then a backward turn in the air, the legs more than a full
    turn, the trunk three quarters of one, and a landing on the foot with waist and head above the
    ground until then. It does not land upright (docs/contact.md: the stance gives too little
    angular momentum), and the experiment says so."""
    w, res, _ = nominal
    a = WF.analyse(w, res)
    assert a["wall_touchdowns"] == 1 and res.events[0].kind == "touchdown" and res.events[0].contact_name == "wall"
    assert a["lift_off"] is not None and 0.05 < a["lift_off"] < 0.4
    assert abs(a["wall_force_mean_bw"] - 1.02) < 2 * 0.24 and a["wall_force_peak_bw"] < 2.29
    assert a["wall_friction_over_normal_max"] <= WF.CHOSEN["friction"] * (1 + 1e-6)
    assert np.asarray(res.normal_force).min() >= 0
    ls = a["landing_state"]
    assert -360 < ls["turn_deg"] < -180 and ls["body_angle"] > 2 * np.pi
    assert a["lowest_head"] > 0 and a["lowest_waist"] > 0 and 0.4 < a["landing"] < 0.8
    assert not a["success"]


def test_more_wall_friction_turns_further():
    """The friction carries the runner up the wall and gives the backward moment about its centre of
    mass: with the same plan, a stickier wall turns it further before it lands."""
    turns = [WF.sweep("friction", [mu], walkers.WallFlipPlan())[0]["turn_deg"] for mu in (1.2, 1.62, 2.0)]
    assert turns[0] > turns[1] > turns[2]
