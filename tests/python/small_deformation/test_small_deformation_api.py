"""The seed's small-deformation formulation from Python: agreement with the exact mode,
inverse/forward consistency, static deflection, state conversion, errors."""
import numpy as np
import pytest

import flexdyn
from conftest import MODELS


@pytest.fixture(scope="module")
def seed_small():
    return flexdyn.SmallDeformationModel(flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf"))


Q = np.array([0.3, -0.5, 0.8, 0.2, -0.4, 0.1])


def test_static_deflection_matches_the_exact_mode(seed_small):
    sm = seed_small
    assert (sm.n, sm.nx) == (6, 42)
    small = flexdyn.static_deflection(sm, Q)
    exact = flexdyn.static_deflection(sm.compliant, Q, tolerance=1e-11)
    x_exact, _ = flexdyn.exact_to_small_state(sm, exact.q, np.zeros(sm.compliant.nv))
    deformation = np.abs(x_exact - sm.undeformed_state(Q)).max()
    assert 1e-4 < deformation < 1e-2
    # second order: the modes differ by ~deformation^2, far below the deformation itself
    assert np.abs(small.q - x_exact).max() < 10 * deformation**2
    np.testing.assert_allclose(small.u, exact.u, rtol=1e-3, atol=1e-3 * np.abs(exact.u).max())


def test_inverse_then_forward_dynamics(seed_small):
    sm = seed_small
    rng = np.random.default_rng(3)
    data = sm.create_data()
    x = sm.undeformed_state(Q) + np.tile([0, 1e-4, -2e-4, 1e-4, 3e-4, -1e-4, 2e-4], 6)
    xd = sm.undeformed_rate(rng.normal(size=6)) + 1e-3 * rng.normal(size=42)
    qdd = rng.normal(size=6)
    u, xdd = flexdyn.small_deformation_inverse_dynamics(sm, data, x, xd, qdd)
    xdd_fd = flexdyn.small_deformation_forward_dynamics(sm, sm.create_data(), x, xd, u)
    np.testing.assert_allclose(xdd_fd, xdd, rtol=1e-9, atol=1e-9 * np.abs(xdd).max())
    np.testing.assert_allclose(xdd_fd[0::7], qdd, rtol=1e-9)


def test_state_conversion_round_trip(seed_small):
    sm = seed_small
    rng = np.random.default_rng(5)
    x = sm.undeformed_state(Q) + 1e-3 * rng.normal(size=42)
    xd = 1e-2 * rng.normal(size=42)
    q, v = flexdyn.small_to_exact_state(sm, x, xd)
    assert q.shape == (sm.compliant.nq,) and v.shape == (sm.compliant.nv,)
    x2, xd2 = flexdyn.exact_to_small_state(sm, q, v)
    np.testing.assert_allclose(x2, x, atol=1e-12)
    np.testing.assert_allclose(xd2, xd, atol=1e-12)
    np.testing.assert_allclose(sm.axis_frame(1), np.eye(3))


def test_errors(seed_small):
    cm = flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf")
    params = {name: cm.params(name) for name in cm.compliant_joints[1:]}  # joint1 left rigid
    mixed = flexdyn.CompliantModel(cm.rigid, params)
    with pytest.raises(flexdyn.ModelError, match="joint1.*rigid"):
        flexdyn.SmallDeformationModel(mixed)
    sm = seed_small
    with pytest.raises(flexdyn.ArgumentError, match="x has size 5"):
        flexdyn.small_deformation_forward_dynamics(sm, sm.create_data(), np.zeros(5), np.zeros(42), np.zeros(6))
    bad = np.zeros(42)
    bad[4] = np.inf
    with pytest.raises(flexdyn.ArgumentError, match="not finite"):
        flexdyn.small_deformation_forward_dynamics(sm, sm.create_data(), bad, np.zeros(42), np.zeros(6))


def test_static_deflection_finds_a_nearly_unloaded_joint_against_its_other_flank():
    """The seed arm at the ch. 8 start pose with per-joint backlash and stiffness (case 3 of the
    tolerance Monte-Carlo): the wrist roll (joint 4) carries almost no load without clearances, and
    in the real equilibrium its teeth rest on the flank opposite to that arm's sign. Newton started
    on the wrong side cannot cross the flat gap; static_deflection restarts that joint on the other
    side and finds the balance: the arm held there does not accelerate."""
    from flexdyn.experiments import tolerance_monte_carlo as M
    from flexdyn.experiments.seed_ch8 import Q0

    k = [0.9482002108432193, 0.9274715865754981, 0.9939660948028531, 1.1130061465163013, 0.9936523642377436,
         0.9626395725503525]
    b = [4.976243824182774e-04, 9.621019646929624e-05, 2.406991561400279e-05, 2.801360645851325e-05,
         3.322097492580428e-04, 3.6308091458446957e-04]
    sm = M.arm(k, b)
    rest = flexdyn.static_deflection(sm, Q0)
    dz = rest.q[6::7]
    assert abs(dz[3]) >= b[3] and np.all(np.abs(dz[1:5]) >= np.array(b[1:5]))  # every loaded tooth on a flank
    xdd = flexdyn.small_deformation_forward_dynamics(sm, sm.create_data(), rest.q, np.zeros(sm.nx), rest.u)
    assert np.abs(xdd).max() < 1e-6
