"""flexdyn.linearize from Python: the planar 2R arm and the seed arm's small-deformation model
against central differences of their forward dynamics (numpy here), and the refusals."""
import numpy as np
import pytest

import flexdyn

MODELS = flexdyn.models_dir()


def central(accel, q, v, u, h=1e-6):
    n, nu = len(q), len(u)
    A = np.zeros((2 * n, 2 * n))
    B = np.zeros((2 * n, nu))
    A[:n, n:] = np.eye(n)
    for c in range(2 * n + nu):
        dp = [q.copy(), v.copy(), u.copy()]
        dm = [q.copy(), v.copy(), u.copy()]
        which, k = (0, c) if c < n else ((1, c - n) if c < 2 * n else (2, c - 2 * n))
        dp[which][k] += h
        dm[which][k] -= h
        col = (accel(*dp) - accel(*dm)) / (2 * h)
        if c < 2 * n:
            A[n:, c] = col
        else:
            B[n:, c - 2 * n] = col
    return A, B


def test_rigid_arm_matches_central_differences():
    m = flexdyn.load_urdf(str(MODELS / "planar_2r.urdf"))
    d = m.create_data()
    q, v, tau = np.array([0.3, -0.8]), np.array([1.2, -0.4]), np.array([0.5, 0.1])
    A, B, C, D = flexdyn.linearize(m, q, v, tau)
    An, Bn = central(lambda a, b, c: np.asarray(flexdyn.aba(m, d, a, b, c)), q, v, tau)
    assert np.allclose(A, An, rtol=1e-6, atol=1e-6) and np.allclose(B, Bn, rtol=1e-6, atol=1e-6)
    assert np.array_equal(C, np.eye(4)) and not D.any()


def test_small_deformation_model_matches_central_differences():
    sm = flexdyn.SmallDeformationModel(flexdyn.load_compliant_urdf(str(MODELS / "seed_elbow_6dof.urdf")))
    sd = sm.create_data()
    rng = np.random.default_rng(5)
    x = sm.undeformed_state(rng.uniform(-1, 1, sm.n)) + 1e-4 * rng.standard_normal(sm.nx)
    xd, u = 1e-2 * rng.standard_normal(sm.nx), rng.standard_normal(sm.nu)
    A, B, _, _ = flexdyn.linearize(sm, x, xd, u)
    An, Bn = central(lambda a, b, c: np.asarray(flexdyn.small_deformation_forward_dynamics(sm, sd, a, b, c)), x, xd, u, 1e-7)
    scale = 1 + np.abs(An).max()
    assert np.abs(A - An).max() < 1e-5 * scale and np.abs(B - Bn).max() < 1e-5 * (1 + np.abs(Bn).max())


def test_refusals_name_the_problem():
    m = flexdyn.load_urdf(str(MODELS / "planar_2r.urdf"))
    with pytest.raises(flexdyn.ArgumentError, match="q"):
        flexdyn.linearize(m, np.zeros(3), np.zeros(2), np.zeros(2))
    with pytest.warns(UserWarning, match="repaired"):  # its base link has no inertia: a free flyer needs one
        ff = flexdyn.load_urdf(str(MODELS / "seed_elbow_6dof.urdf"), floating_base=True, repair="clamp")
    q = flexdyn.neutral(ff)
    with pytest.raises(flexdyn.ArgumentError, match="root_joint"):
        flexdyn.linearize(ff, q, np.zeros(ff.nv), np.zeros(ff.nv))
