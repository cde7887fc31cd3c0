"""flexdyn.ExtendedKalmanFilter from Python: one step on a linear drivetrain against the Kalman
filter written here in numpy (its transition by a fine Taylor series of the matrix exponential),
the rigid factory's Jacobian against central differences of flexdyn.aba, and the refusals."""
import numpy as np
import pytest

import flexdyn


def linear_pair():
    d = flexdyn.DrivetrainModel()
    d.add_inertia("rotor", 0.01, flexdyn.FrictionLaw.coulomb_viscous(0.0, 0.02))
    d.add_inertia("load", 0.2)
    d.add_coupling("shaft", "rotor", "load", stiffness=50.0, damping=0.3, ratio=4.0)
    d.add_motor("m", "rotor", resistance=1.5, torque_constant=0.2, back_emf=0.2)
    return d


def expm(M, terms=40):
    """exp(M) by scaling and squaring of its Taylor series (numpy only)."""
    s = max(0, int(np.ceil(np.log2(max(np.abs(M).sum(axis=1).max(), 1e-16)))) + 1)
    A = M / 2**s
    E, term = np.eye(len(M)), np.eye(len(M))
    for k in range(1, terms):
        term = term @ A / k
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def test_one_step_equals_the_linear_kalman_filter():
    d = linear_pair()
    A, B, _, _ = flexdyn.linearize(d, np.zeros(4), [0.0])
    n, dt, u, y = 4, 0.02, 2.0, np.array([0.003])
    H = np.zeros((1, n))
    H[0, 1] = 1.0
    Q, R = np.diag([1e-4, 2e-4, 3e-4, 4e-4]), np.array([[1e-6]])
    x0, P0 = np.array([0.1, -0.05, 0.0, 0.2]), 1e-2 * np.eye(n)
    ekf = flexdyn.ExtendedKalmanFilter.drivetrain(d, H, Q, R, x0, P0)
    ekf.step(dt, [u], y, substeps=200)
    # Van Loan: exp([[-A, Q], [0, A^T]] dt) gives Phi and the discrete process noise
    M = np.block([[-A, Q], [np.zeros((n, n)), A.T]]) * dt
    E = expm(M)
    Phi = E[n:, n:].T
    Qd = Phi @ E[:n, n:]
    G = expm(np.block([[A, B], [np.zeros((1, n + 1))]]) * dt)[:n, n:]
    x = Phi @ x0 + G[:, 0] * u
    P = Phi @ P0 @ Phi.T + Qd
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    x = x + K @ (y - H @ x)
    P = (np.eye(n) - K @ H) @ P @ (np.eye(n) - K @ H).T + K @ R @ K.T
    np.testing.assert_allclose(ekf.state, x, atol=1e-10)
    np.testing.assert_allclose(ekf.covariance, P, rtol=1e-8, atol=1e-14)
    assert ekf.innovation.shape == (1,) and ekf.gain.shape == (n, 1)


def test_rigid_factory_jacobian_is_abas_derivative():
    model = flexdyn.load_urdf(str(flexdyn.models_dir() / "planar_2r.urdf"))
    n = model.nv
    ekf = flexdyn.ExtendedKalmanFilter.rigid(model, np.eye(2 * n)[:n], np.eye(2 * n), np.eye(n), np.zeros(2 * n),
                                             np.eye(2 * n))
    x, tau = np.array([0.3, -0.4, 0.5, 0.1]), np.array([0.2, -0.1])
    f, F = ekf.rates(x, tau)
    data = flexdyn.Data(model)
    acc = lambda x: np.asarray(flexdyn.aba(model, data, x[:n], x[n:], tau)).copy()  # noqa: E731
    np.testing.assert_allclose(f, np.concatenate([x[n:], acc(x)]), rtol=1e-12)
    for j in range(2 * n):
        e = np.zeros(2 * n)
        e[j] = 1e-6
        col = (acc(x + e) - acc(x - e)) / 2e-6
        np.testing.assert_allclose(F[n:, j], col, rtol=1e-6, atol=1e-6)


def test_compliant_factory_keeps_unit_quaternions_and_its_rates_are_the_models():
    cm = flexdyn.load_compliant_urdf(str(flexdyn.models_dir() / "seed_elbow_6dof.urdf"))
    nq, nv = cm.nq, cm.nv
    q0 = cm.undeformed_configuration(np.array([0.0, -0.6, 1.2, 0.0, 0.5, 0.0]))
    x0 = np.concatenate([q0, np.zeros(nv)])
    rotors = [cm.augmented.idx_q[cm.rotor_joint[i] - 1] for i in range(1, 7)]
    H = np.eye(nq + nv)[rotors]
    ekf = flexdyn.ExtendedKalmanFilter.compliant(cm, H, 1e-8 * np.eye(nq + nv), 1e-8 * np.eye(6), x0,
                                                 1e-6 * np.eye(nq + nv))
    f, F = ekf.rates(x0, np.zeros(6))
    a = flexdyn.compliant_forward_dynamics(cm, cm.create_data(), q0, np.zeros(nv), np.zeros(6))
    np.testing.assert_allclose(f[nq:], a, rtol=1e-10, atol=1e-9)
    assert F.shape == (nq + nv, nq + nv) and not f[:nq].any()  # at rest the configuration does not move
    for _ in range(3):
        ekf.step(1e-3, np.zeros(6), H @ x0 + 1e-4)
    for i in range(1, 7):
        k = cm.augmented.idx_q[cm.link_joint[i] - 1]
        assert abs(np.linalg.norm(ekf.state[k + 3:k + 7]) - 1) < 1e-12
    bad = x0.copy()
    bad[cm.augmented.idx_q[cm.link_joint[1] - 1] + 6] = 2.0
    with pytest.raises(flexdyn.ArgumentError, match="quaternion"):
        flexdyn.ExtendedKalmanFilter.compliant(cm, H, np.eye(nq + nv), np.eye(6), bad, np.eye(nq + nv))


def test_refusals():
    d = linear_pair()
    I4 = np.eye(4)
    with pytest.raises(flexdyn.ArgumentError, match="R is not positive definite"):
        flexdyn.ExtendedKalmanFilter.drivetrain(d, I4[:1], I4, np.zeros((1, 1)), np.zeros(4), I4)
    ekf = flexdyn.ExtendedKalmanFilter.drivetrain(d, I4[:1], I4, np.eye(1), np.zeros(4), I4)
    with pytest.raises(flexdyn.ArgumentError, match=r"measurement\)\[0\] is nan"):
        ekf.update([np.nan])
    with pytest.raises(flexdyn.ArgumentError, match="dt = -1"):
        ekf.predict(-1.0, [0.0])
