"""The telescopic-legged rimless wheel of seed 002 §3 (flexdyn.walkers.telescopic_rimless_wheel): the
locked-leg heel strike is one rigid body's impact about the new foot, the steady gait lands in the
designed posture (step length by the law of cosines) with the energy theorem holding over a step,
it does not depend on how it started, and too little or too much extension is what the seed says."""
import numpy as np
import pytest

import flexdyn
from flexdyn import walkers
from flexdyn.experiments.telescopic_rimless_wheel import outcome, steady, walk


@pytest.fixture(scope="module")
def steady_walk():
    return walk(1.15, 0.5, 12.0)


def momentum_about(w, q, v, point):
    """Angular momentum (about y) of the hub and the legs' point masses about a world point (x, z)."""
    x, z, th = q[0], q[1], q[2]
    vx, vz, om = v[0], v[1], v[2]
    H = w.hub_inertia * om + w.hub_mass * ((z - point[1]) * vx - (x - point[0]) * vz)
    for j in range(w.spokes):
        beta = 2 * np.pi * j / w.spokes - th
        L = w.leg_length + q[3 + j]
        u = np.array([np.sin(beta), -np.cos(beta)])
        du = np.array([np.cos(beta), np.sin(beta)]) * (-om)  # d u / dt
        p = np.array([x, z]) + L * u
        vp = np.array([vx, vz]) + v[3 + j] * u + L * du
        H += w.leg_mass * ((p[1] - point[1]) * vp[0] - (p[0] - point[0]) * vp[1])
    return H


def test_a_locked_leg_strike_turns_the_wheel_rigidly_about_the_new_foot(steady_walk):
    w, res, g, err = steady_walk
    assert err is None
    strikes = [e for e in res.events if e.kind == "touchdown"]
    assert len(strikes) > 10
    for e in strikes[-3:]:
        k = w.model.contact_id(e.contact_name)
        # the new foot's world position: hub + (l + b_k) u_k
        beta = 2 * np.pi * k / w.spokes - e.q[2]
        p = e.q[:2] + (w.leg_length + e.q[3 + k]) * np.array([np.sin(beta), -np.cos(beta)])
        assert p[1] == pytest.approx(0.0, abs=1e-8)
        # angular momentum about the landing foot is conserved (the impulse acts there; the legs are locked)
        H0, H1 = momentum_about(w, e.q, e.v_before, p), momentum_about(w, e.q, e.v_after, p)
        assert H1 == pytest.approx(H0, rel=1e-9)
        # and afterwards the wheel turns rigidly about it: legs locked, the hub at omega x r
        assert np.allclose(e.v_after[3:], e.v_before[3:], atol=1e-12)
        om = e.v_after[2]
        r = e.q[:2] - p
        assert e.v_after[0] == pytest.approx(om * r[1], abs=1e-9)
        assert e.v_after[1] == pytest.approx(-om * r[0], abs=1e-9)


def test_the_steady_gait_lands_in_the_designed_posture_and_balances_its_energy(steady_walk):
    w, res, g, err = steady_walk
    d = steady(w, g, 1.15)
    assert d["steady"]
    l1, l2, a = 1.0, 1.15, 2 * np.pi / 8  # the law of cosines of the impact posture, recomputed here
    assert d["step_length"] == pytest.approx(np.sqrt(l1 ** 2 + l2 ** 2 - 2 * l1 * l2 * np.cos(a)), rel=1e-7)
    assert d["input_work"] == pytest.approx(d["strike_loss"], rel=1e-4)  # flat ground: what goes in, the strike takes
    # started leaning 0.02 instead of 0.05 rad: the same limit cycle
    _, _, g2, err2 = walk(1.15, 0.5, 12.0, lean=0.02)
    assert err2 is None and g2.converged(1e-6, 3)
    assert g2.last().period == pytest.approx(g.last().period, rel=1e-6)
    assert g2.last().speed == pytest.approx(g.last().speed, rel=1e-6)


def test_too_little_extension_rocks_too_much_leaves_the_ground():
    w, res, g, err = walk(1.02, 0.5, 10.0)
    assert outcome(g, err) == "rocks"
    w, res, g, err = walk(1.2, 0.4, 6.0)
    assert outcome(g, err) == "leaves the ground"
    assert "no phase has the closed contacts {}" in err


def test_bad_wheel_parameters_are_named():
    with pytest.raises(flexdyn.ArgumentError, match="spokes must be >= 3"):
        walkers.telescopic_rimless_wheel(spokes=2)
    with pytest.raises(flexdyn.ArgumentError, match="leg_mass must be positive"):
        walkers.telescopic_rimless_wheel(leg_mass=0.0)
    w = walkers.telescopic_rimless_wheel()
    with pytest.raises(flexdyn.ArgumentError, match="extension_ratio and T_set must be positive"):
        walkers.telescopic_rimless_wheel_controller(w, 1.15, 0.0)
