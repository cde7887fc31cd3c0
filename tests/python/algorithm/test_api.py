"""The Python API: fixed names, programmatic models, derivatives, frames."""
import numpy as np
import pytest

import flexdyn
from conftest import MODELS


def planar_by_hand():
    """planar_2r.urdf built through the Python API."""
    m = flexdyn.Model()
    T = np.eye(4)
    j1 = m.add_joint(0, "revolute", axis=[0, 1, 0], placement=T, name="shoulder")
    m.append_body(j1, 2.0, [1.0, 0, 0], 0.001 * np.eye(3))
    T2 = np.eye(4)
    T2[0, 3] = 1.0
    j2 = m.add_joint(j1, "revolute", axis=[0, 1, 0], placement=T2, name="elbow")
    m.append_body(j2, 1.0, [0.5, 0, 0], 0.001 * np.eye(3))
    T3 = np.eye(4)
    T3[0, 3] = 0.5
    m.add_frame("tool", j2, T3)
    return m


def seed_arm_states(rng, n):
    """The seed arm (exact model), its data, and n random states near the undeformed pose: Q, V, U."""
    cm = flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf")
    q0 = cm.undeformed_configuration(np.zeros(6))
    Q = np.array([flexdyn.integrate(cm.augmented, q0, 1e-4 * rng.normal(size=cm.nv)) for _ in range(n)])
    V, U = 1e-3 * rng.normal(size=(n, cm.nv)), rng.normal(size=(n, cm.nu))
    return cm, cm.create_data(), Q, V, U


def test_fixed_names_exist():
    for name in ["load_urdf", "rnea", "aba", "crba", "forward_kinematics", "frame_jacobian",
                 "Model", "Data", "nonlinear_effects", "generalized_gravity", "neutral",
                 "random_configuration", "integrate", "rnea_derivatives", "aba_derivatives"]:
        assert hasattr(flexdyn, name), name
    m = flexdyn.load_urdf(str(MODELS / "planar_2r.urdf"), floating_base=False)
    assert (m.nq, m.nv) == (2, 2)
    assert m.joint_names == ["shoulder", "elbow"]
    assert "tool" in m.frame_names
    assert isinstance(m.create_data(), flexdyn.Data)


def test_programmatic_model_equals_urdf():
    a = flexdyn.load_urdf(str(MODELS / "planar_2r.urdf"))
    b = planar_by_hand()
    da, db = a.create_data(), b.create_data()
    rng = np.random.default_rng(0)
    for _ in range(10):
        q, v, acc = rng.normal(size=(3, 2))
        np.testing.assert_allclose(flexdyn.rnea(a, da, q, v, acc), flexdyn.rnea(b, db, q, v, acc), atol=1e-12)
        np.testing.assert_allclose(flexdyn.crba(a, da, q), flexdyn.crba(b, db, q), atol=1e-12)
        flexdyn.forward_kinematics(a, da, q)
        flexdyn.forward_kinematics(b, db, q)
        np.testing.assert_allclose(flexdyn.frame_placement(a, da, "tool"),
                                   flexdyn.frame_placement(b, db, "tool"), atol=1e-12)


def test_tool_position_closed_form():
    m = flexdyn.load_urdf(str(MODELS / "planar_2r.urdf"))
    d = m.create_data()
    q = np.array([0.4, -1.1])
    flexdyn.forward_kinematics(m, d, q)
    p = flexdyn.frame_placement(m, d, "tool")[:3, 3]
    # rotation about +y: x -> (cos, 0, -sin)
    expected = [1.0 * np.cos(q[0]) + 0.5 * np.cos(q.sum()), 0.0, -(1.0 * np.sin(q[0]) + 0.5 * np.sin(q.sum()))]
    np.testing.assert_allclose(p, expected, atol=1e-12)
    J = flexdyn.frame_jacobian(m, d, q, "tool", "local_world_aligned")
    Jx = [-np.sin(q[0]) - 0.5 * np.sin(q.sum()), -0.5 * np.sin(q.sum())]
    np.testing.assert_allclose(J[0], Jx, atol=1e-12)


def test_derivatives_match_finite_differences():
    m = planar_by_hand()
    d = m.create_data()
    rng = np.random.default_rng(3)
    q, v, a = rng.normal(size=(3, 2))
    dq, dv, da = flexdyn.rnea_derivatives(m, q, v, a)
    h = 1e-6
    for k in range(2):
        e = np.eye(2)[k] * h
        fd = (flexdyn.rnea(m, d, q + e, v, a) - flexdyn.rnea(m, d, q - e, v, a)) / (2 * h)
        np.testing.assert_allclose(dq[:, k], fd, atol=1e-6)
        fd = (flexdyn.rnea(m, d, q, v + e, a) - flexdyn.rnea(m, d, q, v - e, a)) / (2 * h)
        np.testing.assert_allclose(dv[:, k], fd, atol=1e-6)
    np.testing.assert_allclose(da, flexdyn.crba(m, d, q), atol=1e-12)
    tau = flexdyn.rnea(m, d, q, v, a)
    ddq_dq, ddq_dv, ddq_dtau = flexdyn.aba_derivatives(m, q, v, tau)
    np.testing.assert_allclose(ddq_dtau @ flexdyn.crba(m, d, q), np.eye(2), atol=1e-9)
    # implicit-function identity: d(ddq)/dq = -M^-1 dtau/dq at a = aba(q, v, tau)
    np.testing.assert_allclose(ddq_dq, -np.linalg.solve(flexdyn.crba(m, d, q), dq), atol=1e-8)


def test_gravity_is_settable():
    m = planar_by_hand()
    d = m.create_data()
    m.gravity = [0, 0, 0]
    np.testing.assert_allclose(flexdyn.generalized_gravity(m, d, np.zeros(2)), 0, atol=1e-15)
    m.gravity = [0, 0, -9.81]
    assert flexdyn.generalized_gravity(m, d, np.zeros(2))[0] == pytest.approx(-9.81 * (3 * 1.0 + 0.5))


def test_random_configuration_is_reproducible():
    m = planar_by_hand()
    assert np.array_equal(flexdyn.random_configuration(m, 5), flexdyn.random_configuration(m, 5))
    q = flexdyn.random_configuration(m)
    assert np.all(np.abs(q) <= np.pi)


def test_batched_calls_equal_loops():
    m = planar_by_hand()
    d = m.create_data()
    rng = np.random.default_rng(5)
    Q, V, A = rng.normal(size=(3, 7, 2))
    T = flexdyn.rnea_batch(m, d, Q, V, A)
    assert T.shape == (7, 2)
    for k in range(7):
        np.testing.assert_allclose(T[k], flexdyn.rnea(m, d, Q[k], V[k], A[k]), atol=1e-13)
    np.testing.assert_allclose(flexdyn.aba_batch(m, d, Q, V, T), A, atol=1e-10)
    with pytest.raises(flexdyn.ArgumentError, match=r"rnea_batch: v must have shape \(7, 2\), got \(3, 2\)"):
        flexdyn.rnea_batch(m, d, Q, V[:3], A)
    with pytest.raises(flexdyn.ArgumentError, match=r"must have shape \(N, 2\)"):
        flexdyn.rnea_batch(m, d, Q[:, :1], V, A)
    bad = Q.copy()
    bad[4, 1] = np.nan
    with pytest.raises(flexdyn.ArgumentError, match="non-finite"):
        flexdyn.rnea_batch(m, d, bad, V, A)
    np.testing.assert_allclose(flexdyn.rnea_batch(m, d, np.asfortranarray(Q), V, A.tolist()), T, atol=1e-14)
    cm, cd, Qc, Vc, Uc = seed_arm_states(rng, 3)
    out = flexdyn.compliant_forward_dynamics_batch(cm, cd, Qc, Vc, Uc)
    for k in range(3):
        np.testing.assert_allclose(out[k], flexdyn.compliant_forward_dynamics(cm, cd, Qc[k], Vc[k], Uc[k]), rtol=1e-12)
    sm = flexdyn.SmallDeformationModel(cm)
    sd = sm.create_data()
    X = np.array([sm.undeformed_state(rng.normal(size=6)) for _ in range(3)]) + 1e-4 * rng.normal(size=(3, sm.nx))
    XD = 1e-2 * rng.normal(size=(3, sm.nx))
    out = flexdyn.small_deformation_forward_dynamics_batch(sm, sd, X, XD, Uc)
    for k in range(3):
        np.testing.assert_allclose(out[k], flexdyn.small_deformation_forward_dynamics(sm, sd, X[k], XD[k], Uc[k]),
                                   rtol=1e-12)


def test_batched_calls_give_identical_results_on_every_thread_count():
    m = flexdyn.load_urdf(MODELS / "planar_2r.urdf")
    d = m.create_data()
    rng = np.random.default_rng(11)
    Q, V, A = rng.normal(size=(3, 101, 2))
    T1 = flexdyn.rnea_batch(m, d, Q, V, A)
    np.testing.assert_array_equal(T1, flexdyn.rnea_batch(m, d, Q, V, A, threads=1))
    A1 = flexdyn.aba_batch(m, d, Q, V, T1)
    for threads in (0, 2, 3, 200):  # 0: one per core; more threads than rows is fine
        assert np.array_equal(flexdyn.rnea_batch(m, d, Q, V, A, threads=threads), T1), threads
        assert np.array_equal(flexdyn.aba_batch(m, d, Q, V, T1, threads=threads), A1), threads
    with pytest.raises(flexdyn.ArgumentError, match="threads must be >= 0"):
        flexdyn.rnea_batch(m, d, Q, V, A, threads=-1)
    cm, cd, Qc, Vc, Uc = seed_arm_states(rng, 9)
    out1 = flexdyn.compliant_forward_dynamics_batch(cm, cd, Qc, Vc, Uc)
    sm = flexdyn.SmallDeformationModel(cm)
    sd = sm.create_data()
    X = np.array([sm.undeformed_state(rng.normal(size=6)) for _ in range(9)]) + 1e-4 * rng.normal(size=(9, sm.nx))
    XD = 1e-2 * rng.normal(size=(9, sm.nx))
    small1 = flexdyn.small_deformation_forward_dynamics_batch(sm, sd, X, XD, Uc)
    for threads in (0, 2, 4):
        assert np.array_equal(flexdyn.compliant_forward_dynamics_batch(cm, cd, Qc, Vc, Uc, threads=threads), out1)
        assert np.array_equal(flexdyn.small_deformation_forward_dynamics_batch(sm, sd, X, XD, Uc, threads=threads),
                              small1)
    # the data passed in serves the first thread: after a threaded call the single calls still agree
    np.testing.assert_allclose(flexdyn.rnea(m, d, Q[0], V[0], A[0]), T1[0], atol=1e-13)
