"""flexdyn.calibration from Python: DH robots (the RR arm of the seed's Tables 3.1-3.5, both
conventions, the engine Model they convert to), the identification Jacobian against numpy
differences, noise-free recovery with the unidentifiable combinations named, poses with
orientation, and the refusals."""
import numpy as np
import pytest

import flexdyn
from flexdyn import calibration as cal


def rr(a1=0.17, a2=0.12):
    return cal.DHRobot([(0.0, 0.0, a1, 0.0), (0.0, 0.0, a2, 0.0)])


def test_rr_arm_pose_is_the_planar_closed_form():
    r = rr()
    for q in ([0.3, -0.7], [1.2, 0.4]):
        T = r.pose(q)
        x = 0.17 * np.cos(q[0]) + 0.12 * np.cos(q[0] + q[1])
        y = 0.17 * np.sin(q[0]) + 0.12 * np.sin(q[0] + q[1])
        np.testing.assert_allclose(T[:3, 3], [x, y, 0.0], atol=1e-15)
    assert r.n == 2 and r.convention == "standard" and r.parameters.shape == (2 * 5 + 12,)
    assert r.parameter_names[:5] == ["theta_offset[1]", "d[1]", "a[1]", "alpha[1]", "beta[1]"]


def test_modified_convention_and_the_engine_model_agree():
    rng = np.random.default_rng(1)
    rows = [(rng.uniform(-1, 1), rng.uniform(0, 0.2), rng.uniform(0.05, 0.3), rng.uniform(-1.5, 1.5)) for _ in range(5)]
    std = cal.DHRobot(rows)
    # the same robot in Craig's form: row i = (theta_i, d_i, a_{i-1}, alpha_{i-1}), tool Tx(a_n) Rx(alpha_n)
    mod_rows = [(rows[i][0], rows[i][1], rows[i - 1][2] if i else 0.0, rows[i - 1][3] if i else 0.0) for i in range(5)]
    c, s = np.cos(rows[-1][3]), np.sin(rows[-1][3])
    tool = np.array([[1, 0, 0, rows[-1][2]], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])
    mod = cal.DHRobot(mod_rows, convention="modified", tool=tool)
    model = std.to_model()
    data = model.create_data()
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, 5)
        np.testing.assert_allclose(mod.pose(q), std.pose(q), atol=1e-13)
        flexdyn.forward_kinematics(model, data, q)
        np.testing.assert_allclose(flexdyn.frame_placement(model, data, "tool"), std.pose(q), atol=1e-13)


def test_identification_jacobian_matches_differences():
    r = cal.DHRobot([(0.1, 0.2, 0.3, 0.4, 0.01), (0.2, 0.1, 0.2, -0.6), (0.0, 0.05, 0.1, 1.0)])
    q = np.array([0.3, -0.2, 0.8])
    J = cal.identification_jacobian(r, q)
    assert J.shape == (3, r.parameters.size)
    p = r.parameters
    for k in range(p.size):
        e = np.zeros(p.size)
        e[k] = 1e-6
        col = (r.with_parameters(p + e).pose(q)[:3, 3] - r.with_parameters(p - e).pose(q)[:3, 3]) / 2e-6
        np.testing.assert_allclose(J[:, k], col, atol=1e-8)


def test_rr_calibration_recovers_table_3_2_errors_and_names_what_it_cannot_see():
    nominal = rr()
    # an "actual" RR arm: errors on a, theta offsets and the tool (the kind of Table 3.2)
    actual = nominal.with_parameters(nominal.parameters + np.r_[[0.005, 0, 0.002, 0, 0], [-0.003, 0, -0.001, 0, 0],
                                                                np.zeros(12)])
    rng = np.random.default_rng(2)
    Q = rng.uniform(-np.pi, np.pi, (30, 2))
    y = np.array([actual.pose(q)[:3, 3] for q in Q])
    res = cal.calibrate(nominal, Q, y, parameters=["theta_offset[1]", "a[1]", "theta_offset[2]", "a[2]"])
    assert res.converged and res.iterations[-1]["max_position"] < 1e-9
    np.testing.assert_allclose(res.robot.rows[:, [0, 2]], actual.rows[:, [0, 2]], atol=1e-9)
    assert res.identifiability["rank"] == 4 and res.identifiability["unidentifiable"] == []
    # d offsets of a planar arm move nothing in its plane but z: both d's are one combination
    res2 = cal.calibrate(nominal, Q, y, parameters=["d[1]", "d[2]", "a[1]", "a[2]", "theta_offset[1]", "theta_offset[2]"])
    assert res2.identifiability["rank"] == 5
    assert set(res2.identifiability["unidentifiable"]) == {"d[1]", "d[2]"}
    assert res2.iterations[-1]["max_position"] < 1e-9
    assert 0 < res2.identifiability["O2"] <= 1 and res2.identifiability["O1"] > 0


def test_pose_measurements_identify_the_tool_orientation():
    rng = np.random.default_rng(3)
    nominal = cal.DHRobot([(0, 0.2, 0.1, np.pi / 2), (0, 0, 0.3, 0), (0, 0, 0.2, -np.pi / 2), (0, 0.15, 0, 0)])
    p = nominal.parameters.copy()
    p[-3:] = [0.01, -0.02, 0.015]  # the tool's rotation vector
    p[2] += 1e-3
    actual = nominal.with_parameters(p)
    Q = rng.uniform(-np.pi, np.pi, (20, 4))
    poses = np.array([actual.pose(q) for q in Q])
    res = cal.calibrate(nominal, Q, poses, parameters=["a[1]", "tool.rx", "tool.ry", "tool.rz"])
    assert res.residuals.shape == (20, 6)
    np.testing.assert_allclose(res.robot.tool, actual.tool, atol=1e-10)
    assert np.abs(res.residuals).max() < 1e-10


def test_select_poses_picks_distinct_candidates():
    nominal = cal.DHRobot([(0, 0.2, 0.1, np.pi / 2), (0, 0, 0.3, 0), (0, 0, 0.2, -np.pi / 2), (0, 0.15, 0, 0)])
    cands = np.random.default_rng(5).uniform(-np.pi, np.pi, (50, 4))
    idx = cal.select_poses(nominal, cands, 8)
    assert len(idx) == 8 and len(set(idx)) == 8 and all(0 <= i < 50 for i in idx)
    with pytest.raises(flexdyn.ArgumentError, match="K = 60"):
        cal.select_poses(nominal, cands, 60)


def test_refusals_name_the_problem():
    with pytest.raises(flexdyn.ArgumentError, match="4 or 5 numbers"):
        cal.DHRobot([(0, 0, 0.1)])
    with pytest.raises(flexdyn.ArgumentError, match="convention"):
        cal.DHRobot([(0, 0, 0.1, 0)], convention="craig")
    r = rr()
    Q = np.zeros((1, 2))
    with pytest.raises(flexdyn.ArgumentError, match="too few poses"):
        cal.calibrate(r, Q, np.zeros((1, 3)))
    Q = np.random.default_rng(4).uniform(-1, 1, (10, 2))
    y = np.array([r.pose(q)[:3, 3] for q in Q])
    y[2, 0] = np.nan
    with pytest.raises(flexdyn.ArgumentError, match="measurement 2"):
        cal.calibrate(r, Q, y)
    with pytest.raises(flexdyn.ArgumentError, match="nothing to identify"):
        cal.calibrate(r, Q, np.array([r.pose(q)[:3, 3] for q in Q]), parameters=[])
    with pytest.raises(flexdyn.ArgumentError, match="loss"):
        cal.calibrate(r, Q, np.array([r.pose(q)[:3, 3] for q in Q]), loss="l1")
