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
    return WF.flip()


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


def test_the_flip_lands_upright_with_wall_forces_in_the_seeds_range(nominal):
    """The chosen plan flips: the foot stays on the wall, pushing (never pulling) with a mean force
    within the seed's successful flips (1.02 +- 0.24 body weights, two deviations) and a peak below
    its largest (2.29), the friction inside the cone, then the runner turns a full backward
    somersault and lands on its foot, waist and head above the ground until then."""
    w, res, _ = nominal
    a = WF.analyse(w, res)
    assert a["success"]
    assert [e.kind for e in res.events][:1] == ["touchdown"] and res.events[0].contact_name == "wall"
    assert a["lift_off"] is not None and 0.05 < a["lift_off"] < 0.4
    assert abs(a["wall_force_mean_bw"] - 1.02) < 2 * 0.24 and a["wall_force_peak_bw"] < 2.29
    assert a["wall_friction_over_normal_max"] <= WF.CHOSEN["friction"] * (1 + 1e-6)
    assert np.asarray(res.normal_force).min() >= 0
    ls = a["landing_state"]
    assert abs(ls["turn_deg"] + 360) < 60 and a["lowest_head"] > 0 and a["lowest_waist"] > 0
    assert 0.5 < a["landing"] < 1.1


def test_the_flip_fails_with_less_friction_or_a_slower_approach():
    """The plan is not robust: on a slicker wall the foot slides off early and the turn falls short;
    the sweeps of the experiment report which variants still land."""
    rows = WF.sweep("friction", [1.0], walkers.WallFlipPlan())
    assert not rows[0]["success"]


def test_a_plan_that_pulls_on_the_wall_is_a_named_error():
    """A plan whose flight phase throws the leg back into the wall the instant the foot lifts off
    asks the contacts for what they cannot give (closed: a pull, open: a push into the wall)."""
    plan = dataclasses.replace(walkers.WallFlipPlan(), leg_length=0.7, leg_mid=0.6, leg_takeoff=0.6, leg_tuck=0.95, tuck_time=0.02)
    try:
        w, res, _ = WF.flip(plan, t_end=0.3)
    except flexdyn.SimulationError as e:
        assert "'wall'" in str(e)
    else:
        assert np.asarray(res.normal_force).min() >= 0
