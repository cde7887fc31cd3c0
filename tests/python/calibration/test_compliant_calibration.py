"""Compliance-aware calibration and the learned residual from Python: fixed rows, the deflected
pose against the engine's static deflection of the same compliant model and a closed form, the
stiffness recovered with its reported uncertainty calibrated by Monte Carlo, the seed's network
(its parameter count, a fit, the transfer keeping A's scaling), and the refusals."""
import numpy as np
import pytest

import flexdyn
from flexdyn import calibration as cal
from flexdyn.experiments import calibration as E


def two_link(k_axis=(600.0, 800.0), k_tilt=(3000.0, 3000.0)):
    """A shoulder (horizontal axis) and an elbow carrying 1.2 and 0.6 kg."""
    robot = cal.DHRobot([(0.0, 0.0, 0.3, 0.0), (0.0, 0.0, 0.25, 0.0)],
                        base=np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0.4], [0, 0, 0, 1.0]]))
    comp = cal.DHCompliance([1.2, 0.6], [(-0.15, 0, 0), (-0.12, 0.0, 0.0)], axial_stiffness=k_axis,
                            tilt_stiffness=k_tilt, payload_mass=0.3)
    return robot, comp


def test_fixed_rows_and_batch_poses():
    seven = E.meca500(E.MECA_NOMINAL)
    assert seven.n == 6 and seven.nrows == 7 and seven.fixed_rows == [4]
    assert seven.rows.shape == (7, 5) and seven.parameters.size == 7 * 5 + 12
    np.testing.assert_allclose(seven.pose(np.zeros(6))[:3, 3], [0, -0.173, -0.055], atol=1e-15)
    Q = E.uniform_poses(7, np.random.default_rng(0))
    np.testing.assert_allclose(seven.poses(Q), np.array([seven.pose(q) for q in Q]), atol=0)
    with pytest.raises(flexdyn.ArgumentError, match="fixed_rows has 0, rows are numbered 1..7"):
        cal.DHRobot(E.MECA_NOMINAL, fixed_rows=[0])
    with pytest.raises(flexdyn.ArgumentError, match="no joint"):
        cal.DHRobot([(0, 0.1, 0, 0)], fixed_rows=[1])
    with pytest.raises(flexdyn.ArgumentError, match="q_samples has 7 columns, the robot 6 joints"):
        seven.poses(np.zeros((3, 7)))


def test_deflected_pose_is_the_engine_static_deflection():
    robot, comp = two_link()
    q = np.array([0.3, -0.5])
    cm = cal.to_compliant_model(robot, comp)
    assert isinstance(cm, flexdyn.CompliantModel)
    eq = flexdyn.static_deflection(cm, q)
    data = cm.augmented.create_data()
    flexdyn.forward_kinematics(cm.augmented, data, eq.q)
    D = cal.deflected_pose(robot, comp, q)
    np.testing.assert_allclose(D, flexdyn.frame_placement(cm.augmented, data, "tool"), atol=1e-14)
    np.testing.assert_allclose(cal.deflected_poses(robot, comp, q[None])[0], D, atol=0)
    # a closed form: the shoulder's gravity torque over its stiffness turns the whole arm, the elbow's
    # turns the forearm; both at q = 0 (horizontal), to first order
    rigid = robot.pose([0.0, 0.0])
    D0 = cal.deflected_pose(robot, comp, [0.0, 0.0])
    g = 9.81
    tau2 = g * (0.6 * 0.13 + 0.3 * 0.25)
    tau1 = g * (1.2 * 0.15 + 0.6 * 0.43 + 0.3 * 0.55)
    drop = 0.55 * tau1 / 600 + 0.25 * tau2 / 800
    assert -(D0[2, 3] - rigid[2, 3]) == pytest.approx(drop, rel=2e-2)


def test_stiffness_recovered_and_its_uncertainty_calibrated():
    """Noisy positions of the two-link arm: the stiffness estimates scatter as the reported
    covariance says (mean Mahalanobis^2 over 40 data sets near the number of parameters)."""
    robot, truth = two_link()
    rng = np.random.default_rng(3)
    Q = np.column_stack([rng.uniform(-1.4, 1.4, 40), rng.uniform(-2.0, 2.0, 40)])
    clean = cal.deflected_poses(robot, truth, Q)[:, :3, 3]
    names = ["k_axis[1]", "k_axis[2]", "a[1]", "a[2]"]
    true_values = np.array([600.0, 800.0, 0.3, 0.25])
    d2, sigma = [], 20e-6
    for trial in range(40):
        Y = clean + rng.normal(0, sigma, clean.shape)
        res = cal.calibrate(robot, Q, Y, parameters=names, compliance=truth.with_stiffness([500, 1000], [3000, 3000]),
                            deflection="linear" if trial else "exact")
        assert res.converged, res.message
        e = res.estimates - true_values
        d2.append(e @ np.linalg.solve(res.covariance, e))
        if trial == 0:
            assert list(res.parameter_names) == names
            assert res.compliance.axial_stiffness == pytest.approx([600, 800], rel=0.05)
            assert "exact deflection" in res.message
            np.testing.assert_allclose(res.standard_errors, np.sqrt(np.diag(res.covariance)))
            assert res.iterations[-1]["stiffness"].shape == (4,)
    assert 0.6 * len(names) < np.mean(d2) < 1.4 * len(names)


def test_calibration_refusals():
    robot, comp = two_link()
    Q = np.zeros((10, 2))
    with pytest.raises(flexdyn.ArgumentError, match="'k_axis\\[1\\]' is a joint stiffness"):
        cal.calibrate(robot, Q, np.zeros((10, 3)), parameters=["k_axis[1]"])
    with pytest.raises(flexdyn.ArgumentError, match="deflection must be 'exact' or 'linear'"):
        cal.calibrate(robot, Q, np.zeros((10, 3)), compliance=comp, deflection="fast")
    with pytest.raises(flexdyn.ArgumentError, match="axial stiffness of joint 2 must be finite and > 0"):
        cal.deflected_pose(robot, comp.with_stiffness([600, 0], [3000, 3000]), [0, 0])
    with pytest.raises(flexdyn.ArgumentError, match="masses has 2 entries, so coms must be 2 x 3"):
        cal.DHCompliance([1, 1], np.zeros((3, 3)), axial_stiffness=[1, 1], tilt_stiffness=[1, 1])
    with pytest.raises(flexdyn.ArgumentError, match="masses\\[1\\] must be finite and >= 0"):
        cal.DHCompliance([1, -1], np.zeros((2, 3)), axial_stiffness=[1, 1], tilt_stiffness=[1, 1])
    with pytest.raises(flexdyn.ArgumentError, match="one inertia per row \\(2\\)"):
        cal.deflected_pose(robot, cal.DHCompliance([1], np.zeros((1, 3)), axial_stiffness=[1, 1],
                                                   tilt_stiffness=[1, 1]), [0, 0])
    with pytest.raises(flexdyn.ModelError, match="joint2"):  # a massless link on a spring
        cal.deflected_pose(robot, cal.DHCompliance([1, 0], np.zeros((2, 3)), axial_stiffness=[1e3, 1e3],
                                                   tilt_stiffness=[1e3, 1e3]), [0, 0])


def test_residual_network_has_the_seed_size_and_learns():
    # the seed's RR network, 2 -> 128 -> 64 -> 32 -> 6: 10,918 parameters (Fig. 3.12's summary)
    assert cal.ResidualNetwork(2, 6).n_parameters == 10918
    rng = np.random.default_rng(0)
    X = rng.uniform(-2, 2, (3000, 2))
    Y = np.column_stack([np.sin(X[:, 0]) * np.cos(X[:, 1]), 0.3 * X[:, 0] * X[:, 1]]) * 1e-3
    net = cal.ResidualNetwork(2, 2, seed=1)
    h = net.fit(X[:2400], Y[:2400], epochs=30, validation=(X[2400:], Y[2400:]), progress=False)
    assert h.validation[-1] < 0.3 * h.validation[0]
    err = np.abs(net.predict(X[2400:]) - Y[2400:]).mean()
    assert err < 0.1 * np.abs(Y[2400:] - Y[:2400].mean(0)).mean()  # 10x better than the mean
    # fine-tuning keeps the first fit's scaling (the transfer) and does not touch the original
    tuned = net.copy()
    before = net.predict(X[:5])
    tuned.fit(X[:200], 2 * Y[:200], epochs=3, loss="huber", progress=False)
    np.testing.assert_array_equal(tuned.x_mean, net.x_mean)
    np.testing.assert_array_equal(net.predict(X[:5]), before)
    with pytest.raises(RuntimeError, match="not been fitted"):
        cal.ResidualNetwork(2, 2).predict(X[:2])
    with pytest.raises(ValueError, match="inputs have 3 columns, the network takes 2"):
        net.predict(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="targets must be 10 x 2"):
        net.fit(X[:10], Y[:10, :1])
    with pytest.raises(ValueError, match="not all finite"):
        net.fit(np.full((4, 2), np.nan), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="loss must be one of"):
        net.fit(X[:10], Y[:10], loss="l1")
