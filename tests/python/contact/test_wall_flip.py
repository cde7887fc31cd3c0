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


def test_the_tracked_sequence_pushes_like_the_seeds_runners_and_lands_upright(nominal):
    """The chosen plan: one touch of the wall, pushing (never pulling) with a mean force within the
    seed's successful flips (1.02 +- 0.24 body weights, two deviations) and a peak below its largest
    (2.29), the friction inside the cone; then a backward somersault in the air and a landing on
    the foot with the trunk within 0.5 rad of upright after a full turn, waist and head above the
    ground until then (the experiment's success)."""
    w, res, _ = nominal
    a = WF.analyse(w, res)
    assert a["wall_touchdowns"] == 1 and res.events[0].kind == "touchdown" and res.events[0].contact_name == "wall"
    assert a["lift_off"] is not None and 0.05 < a["lift_off"] < 0.4
    assert abs(a["wall_force_mean_bw"] - 1.02) < 2 * 0.24 and a["wall_force_peak_bw"] < 2.29
    assert a["wall_friction_over_normal_max"] <= WF.CHOSEN["friction"] * (1 + 1e-6)
    assert np.asarray(res.normal_force).min() >= 0
    ls = a["landing_state"]
    assert abs(ls["trunk_angle"] + 2 * np.pi) < 0.5 and -400 < ls["turn_deg"] < -320
    assert a["lowest_head"] > 0 and a["lowest_waist"] > 0 and 0.4 < a["landing"] < 0.9
    assert a["success"]


def test_the_soles_moment_turns_the_runner_about_its_foot():
    """With the sole's moment M_f on the wall (input 2, prescribed), the angular momentum about the
    sticking foot point P changes at M_f + m g (x_c - x_P): the wall's force passes through P, the
    leg force and waist moment are internal. Integrated over the stance (1 ms trapezoid) it gives
    the change from just after the impact to the lift-off. The moment is the prescribed hump, its
    centre of pressure on the sole, and a backward (negative) moment turns the runner further."""
    plan = dataclasses.replace(walkers.WallFlipPlan(), sole_moment=-60.0, sole_time=0.1)
    w, res, _, _ = WF.flip(plan)
    t, q, v, u = (np.asarray(x) for x in (res.t, res.q, res.v, res.u))
    lift, _ = WF.phase_times(res)
    st = np.flatnonzero(t <= lift)
    P = w.foot(q[0])
    assert np.abs(np.array([w.foot(q[k]) for k in st]) - P).max() < 1e-9  # it sticks

    def H_about(k):  # about P: H_c + m (c - P) x v_c, the y component as DualMass.angular_momentum
        c, cd = w.centre_of_mass(q[k], v[k])
        r = c - P
        return w.angular_momentum(q[k], v[k]) + w.mass * (r[1] * cd[0] - r[0] * cd[1])

    rate = np.array([u[k, w.THETA] + w.mass * 9.81 * (w.centre_of_mass(q[k])[0] - P[0]) for k in st])
    trap = getattr(np, "trapezoid", None) or np.trapz
    touch = res.events[0]
    c0, cd0 = w.centre_of_mass(np.asarray(touch.q), np.asarray(touch.v_after))
    r0 = c0 - P
    H0 = w.angular_momentum(np.asarray(touch.q), np.asarray(touch.v_after)) + w.mass * (r0[1] * cd0[0] - r0[0] * cd0[1])
    assert H_about(st[-1]) - H0 == pytest.approx(trap(rate, t[st]), abs=2e-3 * abs(H0))
    hump = -60.0 * np.sin(np.pi * t[st] / 0.1) ** 2 * (t[st] <= 0.1)
    assert np.abs(u[st, w.THETA] - hump).max() < 0.01 * 60.0  # the spline on 5 ms knots: within 1 % of the peak
    a = WF.analyse(w, res)
    assert 0 < a["sole_centre_of_pressure_max"] <= w.sole
    flat = WF.analyse(*WF.flip(walkers.WallFlipPlan())[:2])
    assert a["takeoff"]["angular_momentum"] < flat["takeoff"]["angular_momentum"]
    assert np.abs(u[t > lift + 1e-9, w.THETA]).max() == 0.0  # none off the wall


def test_more_wall_friction_turns_further():
    """The friction carries the runner up the wall and gives the backward moment about its centre of
    mass: with the same plan, a stickier wall turns it further before it lands."""
    turns = [WF.sweep("friction", [mu], walkers.WallFlipPlan())[0]["turn_deg"] for mu in (1.2, 1.62, 2.0)]
    assert turns[0] > turns[1] > turns[2]
