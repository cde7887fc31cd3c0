"""Simulation from Python: simulate() with C++ and Python controllers, the prescribed-motion
problem, trajectories, events, errors."""
import numpy as np
import pytest

import flexdyn
from conftest import MODELS


@pytest.fixture(scope="module")
def arm():
    return flexdyn.SmallDeformationModel(flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf"))


def test_trajectory_profiles():
    tr = flexdyn.PointToPointTrajectory(np.zeros(2), np.array([1.0, -2.0]), 2.0, "bang_bang")
    q, qd, qdd = tr(0.5)
    np.testing.assert_allclose(qdd, [1.0, -2.0])  # 4 dq / T^2
    np.testing.assert_allclose(tr(2.0)[0], [1.0, -2.0])
    sp = flexdyn.SplineTrajectory(np.array([0.0, 1.0, 2.0]), np.array([[0.0], [1.0], [0.0]]))
    assert sp(1.0)[0][0] == pytest.approx(1.0)
    with pytest.raises(flexdyn.ArgumentError, match="profile"):
        flexdyn.PointToPointTrajectory(np.zeros(2), np.ones(2), 1.0, "sinusoidal")


def test_pd_control_cvode_matches_rk4_and_a_python_controller(arm):
    q0 = np.zeros(6)
    tr = flexdyn.PointToPointTrajectory(q0, np.full(6, 0.5), 1.0, "second_degree")
    x0 = flexdyn.small_static_deflection(arm, q0)["x"]
    xd0 = np.zeros(arm.nx)
    t = np.linspace(0, 0.1, 6)
    pd = flexdyn.PDController(arm, tr, gravity_compensation=True)
    ref = flexdyn.simulate(arm, x0, xd0, t, pd, rtol=1e-9, atol=1e-12)
    assert ref["x"].shape == (6, 42) and ref["u"].shape == (6, 6)
    assert ref["stats"]["steps"] > 0 and ref["stats"]["jacobian_evals"] > 0
    rk = flexdyn.simulate(arm, x0, xd0, t, pd, method="rk4", step=5e-5)
    np.testing.assert_allclose(rk["x"], ref["x"], atol=1e-8)

    kp, kv, km, s = pd.kp, pd.kv, pd.km, pd.scale
    g = flexdyn.generalized_gravity  # the same law in Python, with the feed-forward
    rigid = arm.compliant.rigid
    rd = rigid.create_data()

    def law(time, x, xd):
        qd = tr(time)[0]
        return km * (kp * s * (qd - x[0::7]) - kv * s * xd[0::7]) + g(rigid, rd, qd) / s

    py = flexdyn.simulate(arm, x0, xd0, t, law, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(py["x"], ref["x"], atol=1e-7)


def test_prescribed_motion_follows_the_trajectory(arm):
    q0 = np.zeros(6)
    tr = flexdyn.PointToPointTrajectory(q0, np.full(6, 0.5), 0.5, "triangular")
    x0 = flexdyn.small_static_deflection(arm, q0)["x"]
    t = np.linspace(0, 0.5, 11)
    r = flexdyn.simulate_prescribed(arm, tr, x0, np.zeros(arm.nx), t)
    for k, tk in enumerate(t):
        np.testing.assert_allclose(r["x"][k, 0::7], tr(tk)[0], atol=1e-7)
    assert np.abs(r["u"]).max() > 0.1


def test_errors(arm):
    tr = flexdyn.PointToPointTrajectory(np.zeros(6), np.zeros(6), 1.0)
    x0 = np.zeros(arm.nx)
    with pytest.raises(flexdyn.ArgumentError, match="controller must be"):
        flexdyn.simulate(arm, x0, x0, [0, 1], 42)
    with pytest.raises(flexdyn.ArgumentError, match="returned 2 inputs"):
        flexdyn.simulate(arm, x0, x0, [0, 0.01], lambda t, x, xd: np.zeros(2))
    with pytest.raises(ZeroDivisionError):
        flexdyn.simulate(arm, x0, x0, [0, 0.01], lambda t, x, xd: 1 / 0)
    with pytest.raises(flexdyn.SimulationError, match="CV_TOO_MUCH_WORK"):
        flexdyn.simulate(arm, x0, x0, [0, 1.0], flexdyn.PDController(arm, tr), max_steps=3)
    with pytest.raises(flexdyn.ArgumentError, match="unknown integration method"):
        flexdyn.simulate(arm, x0, x0, [0, 1.0], flexdyn.PDController(arm, tr), method="euler")


def test_simulate_exact_follows_the_small_model_and_takes_python_controllers(arm):
    q0 = np.array([0.0, -0.6, 1.2, 0.0, 0.5, 0.0])
    tr = flexdyn.PointToPointTrajectory(q0, q0 + 0.3, 0.2, "second_degree")
    x0 = flexdyn.small_static_deflection(arm, q0)["x"]
    xd0 = np.zeros(arm.nx)
    t = np.linspace(0, 0.2, 5)
    pd = flexdyn.PDController(arm, tr, gravity_compensation=True, velocity_feedforward=True)
    small = flexdyn.simulate(arm, x0, xd0, t, pd, rtol=1e-9, atol=1e-12)
    q, v = flexdyn.small_to_exact_state(arm, x0, xd0)
    ex = flexdyn.simulate_exact(arm, q, v, t, pd, rtol=1e-9, atol=1e-12)
    assert ex["q"].shape == (5, arm.compliant.nq) and ex["v"].shape == (5, arm.compliant.nv)
    assert ex["u"].shape == (5, 6) and ex["stats"]["jacobian_evals"] > 0 and ex["events"] == []
    x_end, _ = flexdyn.exact_to_small_state(arm, ex["q"][-1], ex["v"][-1])
    motors = slice(0, arm.nx, 7)
    assert np.abs(small["x"][-1, motors] - small["x"][0, motors]).max() > 0.25  # the arm moved
    # the two models differ at second order in the deformations (~1e-2 here)
    assert np.abs(x_end[motors] - small["x"][-1, motors]).max() < 1e-3
    # a Python callable works as the controller
    law = lambda time, x, xd: np.zeros(6)  # noqa: E731
    off = flexdyn.simulate_exact(arm, q, v, t[:3], law, method="rk4", step=1e-4)
    assert np.all(np.isfinite(off["q"])) and np.abs(off["u"]).max() == 0
    with pytest.raises(flexdyn.ArgumentError, match="Newmark"):
        flexdyn.simulate_exact(arm, q, v, t, pd, method="newmark")
    with pytest.raises(flexdyn.ArgumentError, match="controller"):
        flexdyn.simulate_exact(arm, q, v, t, "not a controller")
