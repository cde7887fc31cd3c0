"""Simulation from Python: simulate() with C++ and Python controllers, the prescribed-motion
problem, trajectories, events, errors; and what the one simulate() promises for every model
(SimulationOptions, keyword overrides, the SimulationResult's shapes, controllers made for one
model, constant inputs)."""
import math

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
    x0 = flexdyn.static_deflection(arm, q0).q
    xd0 = np.zeros(arm.nx)
    t = np.linspace(0, 0.1, 6)
    pd = flexdyn.PDController(arm, tr, gravity_compensation=True)
    ref = flexdyn.simulate(arm, x0, xd0, t, pd, method="cvode", rtol=1e-9, atol=1e-12)
    assert ref.q.shape == (6, 42) and ref.u.shape == (6, 6)
    assert ref.stats.steps > 0 and ref.stats.jacobian_evals > 0
    rk = flexdyn.simulate(arm, x0, xd0, t, pd, method="rk4", step=5e-5)
    np.testing.assert_allclose(rk.q, ref.q, atol=1e-8)

    kp, kv, km, s = pd.kp, pd.kv, pd.km, pd.scale
    g = flexdyn.generalized_gravity  # the same law in Python, with the feed-forward
    rigid = arm.compliant.rigid
    rd = rigid.create_data()

    def law(time, x, xd):
        qd = tr(time)[0]
        return km * (kp * s * (qd - x[0::7]) - kv * s * xd[0::7]) + g(rigid, rd, qd) / s

    py = flexdyn.simulate(arm, x0, xd0, t, law, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(py.q, ref.q, atol=1e-7)


def test_prescribed_motion_follows_the_trajectory(arm):
    q0 = np.zeros(6)
    tr = flexdyn.PointToPointTrajectory(q0, np.full(6, 0.5), 0.5, "triangular")
    x0 = flexdyn.static_deflection(arm, q0).q
    t = np.linspace(0, 0.5, 11)
    r = flexdyn.simulate_prescribed(arm, tr, x0, np.zeros(arm.nx), t)
    assert isinstance(r, flexdyn.SimulationResult)
    for k, tk in enumerate(t):
        np.testing.assert_allclose(r.q[k, 0::7], tr(tk)[0], atol=1e-7)
    assert np.abs(r.u).max() > 0.1


def test_errors(arm):
    tr = flexdyn.PointToPointTrajectory(np.zeros(6), np.zeros(6), 1.0)
    x0 = np.zeros(arm.nx)
    with pytest.raises(flexdyn.ArgumentError, match="controller"):
        flexdyn.simulate(arm, x0, x0, [0, 1], 42)
    with pytest.raises(flexdyn.ArgumentError, match="u returned by the controller has size 2, expected 6"):
        flexdyn.simulate(arm, x0, x0, [0, 0.01], lambda t, x, xd: np.zeros(2))
    with pytest.raises(ZeroDivisionError):
        flexdyn.simulate(arm, x0, x0, [0, 0.01], lambda t, x, xd: 1 / 0)
    with pytest.raises(flexdyn.SimulationError, match="CV_TOO_MUCH_WORK"):
        flexdyn.simulate(arm, x0, x0, [0, 1.0], flexdyn.PDController(arm, tr), method="cvode", max_steps=3)
    with pytest.raises(flexdyn.SimulationError, match=r"ARKODE \(erk DORMAND_PRINCE_7_4_5\) failed .*ARK_TOO_MUCH_WORK"):
        flexdyn.simulate(arm, x0, x0, [0, 1.0], flexdyn.PDController(arm, tr), method="erk", max_steps=3)
    with pytest.raises(flexdyn.ArgumentError, match="unknown integration method"):
        flexdyn.simulate(arm, x0, x0, [0, 1.0], flexdyn.PDController(arm, tr), method="euler")


def test_simulate_on_the_compliant_model_follows_the_small_model_and_takes_python_controllers(arm):
    q0 = np.array([0.0, -0.6, 1.2, 0.0, 0.5, 0.0])
    tr = flexdyn.PointToPointTrajectory(q0, q0 + 0.3, 0.2, "second_degree")
    x0 = flexdyn.static_deflection(arm, q0).q
    xd0 = np.zeros(arm.nx)
    t = np.linspace(0, 0.2, 5)
    pd = flexdyn.PDController(arm, tr, gravity_compensation=True, velocity_feedforward=True)
    small = flexdyn.simulate(arm, x0, xd0, t, pd, rtol=1e-9, atol=1e-12)
    q, v = flexdyn.small_to_exact_state(arm, x0, xd0)
    cm = arm.compliant  # one object for the controller and simulate (arm.compliant is a new copy each time)
    pd_exact = flexdyn.PDController(cm, tr, gravity_compensation=True, velocity_feedforward=True)
    ex = flexdyn.simulate(cm, q, v, t, pd_exact, method="cvode", rtol=1e-9, atol=1e-12)
    assert ex.q.shape == (5, cm.nq) and ex.v.shape == (5, cm.nv)
    assert ex.u.shape == (5, 6) and ex.stats.jacobian_evals > 0 and ex.events == []
    x_end, _ = flexdyn.exact_to_small_state(arm, ex.q[-1], ex.v[-1])
    motors = slice(0, arm.nx, 7)
    assert np.abs(small.q[-1, motors] - small.q[0, motors]).max() > 0.25  # the arm moved
    # the two models differ at second order in the deformations (~1e-2 here)
    assert np.abs(x_end[motors] - small.q[-1, motors]).max() < 1e-3
    # a Python callable works as the controller
    law = lambda time, q, v: np.zeros(6)  # noqa: E731
    off = flexdyn.simulate(cm, q, v, t[:3], law, method="rk4", step=1e-4)
    assert np.all(np.isfinite(off.q)) and np.abs(off.u).max() == 0
    with pytest.raises(flexdyn.ArgumentError, match="Newmark"):
        flexdyn.simulate(cm, q, v, t, pd_exact, method="newmark")
    with pytest.raises(flexdyn.ArgumentError, match="controller"):
        flexdyn.simulate(cm, q, v, t, "not a controller")


# ---- the promises of the one simulate() -------------------------------------------------------------

A, B, C, D = 0.1, 0.35, 0.3, 0.4  # models/four_bar.urdf: crank, coupler, rocker, ground (m)


def four_bar_configuration(rm, data, th2=0.4):
    """An assembled configuration of the rigid four-bar (the crank at th2, the elbow-up branch)."""
    Bp = np.array([A * math.cos(th2), A * math.sin(th2)])
    e = Bp - np.array([D, 0.0])
    r = np.linalg.norm(e)
    th4 = math.atan2(e[1], e[0]) + math.acos((C * C + r * r - B * B) / (2 * C * r))
    Cp = np.array([D + C * math.cos(th4), C * math.sin(th4)])
    th3 = math.atan2(Cp[1] - Bp[1], Cp[0] - Bp[0])
    q = np.zeros(rm.nq)
    q[rm.dof("crank")], q[rm.dof("crank_coupler")], q[rm.dof("rocker")] = th2, th3 - th2, th4
    return flexdyn.assemble(rm, data, q).q


@pytest.fixture(scope="module")
def four_bar():
    """(ClosedLinkModel, RigidLoopModel, its data, an assembled q, the compliant state there)."""
    m = flexdyn.load_closed_link_urdf(MODELS / "four_bar.urdf")
    rm = flexdyn.RigidLoopModel(m)
    d = rm.create_data()
    q = four_bar_configuration(rm, d)
    return m, rm, d, q, flexdyn.undeformed_closed_link_state(rm, d, q)


OPTION_DEFAULTS = {  # flexdyn/simulation/options.hpp
    "method": "auto", "rtol": 1e-8, "atol": 1e-10, "rate_atol": -1.0, "step": 5e-5, "max_step": 0.0,
    "max_steps": 500000, "jacobian": "autodiff", "linear_solver": "reduced_band", "backlash_events": False,
    "newmark_beta": 0.25, "newmark_gamma": 0.5, "project": True, "baumgarte_alpha": 0.0, "baumgarte_beta": 0.0,
    "loop_tolerance": 1e-12, "max_order": 0, "stability_limit_detection": False, "table": "",
    "tool_tolerance": 0.0, "tool_frame": "", "tool_rate_scale": 0.0,
}


def test_simulation_options_defaults_and_keywords():
    o = flexdyn.SimulationOptions()
    for key, value in OPTION_DEFAULTS.items():
        assert getattr(o, key) == value, key
    assert flexdyn.SimulationOptions(rtol=1e-6).rtol == 1e-6
    o = flexdyn.SimulationOptions(method="rk4", step=1e-3, max_steps=7, jacobian="finite_difference",
                                  linear_solver="dense", backlash_events=True, project=False,
                                  baumgarte_alpha=2.0, baumgarte_beta=3.0, loop_tolerance=1e-9)
    assert (o.method, o.step, o.max_steps, o.jacobian, o.linear_solver) == ("rk4", 1e-3, 7, "finite_difference", "dense")
    assert o.backlash_events is True and o.project is False
    assert (o.baumgarte_alpha, o.baumgarte_beta, o.loop_tolerance) == (2.0, 3.0, 1e-9)
    assert o.rtol == OPTION_DEFAULTS["rtol"] and o.atol == OPTION_DEFAULTS["atol"]  # the others keep their defaults
    o.rtol, o.linear_solver = 1e-4, "sparse"  # and every option can be set afterwards
    assert (o.rtol, o.linear_solver) == (1e-4, "sparse")
    assert "method='rk4'" in repr(o) and "rtol=0.0001" in repr(o)
    # unknown names and bad values are ArgumentErrors that name them
    with pytest.raises(flexdyn.ArgumentError, match="unknown option 'rtl'"):
        flexdyn.SimulationOptions(rtl=1e-6)
    with pytest.raises(flexdyn.ArgumentError, match="euler"):
        flexdyn.SimulationOptions(method="euler")
    with pytest.raises(flexdyn.ArgumentError, match="euler"):
        o.method = "euler"
    assert o.method == "rk4"  # a refused value leaves the option as it was
    with pytest.raises(flexdyn.ArgumentError, match="jacobian"):
        flexdyn.SimulationOptions(jacobian="numeric")
    with pytest.raises(flexdyn.ArgumentError, match="linear_solver"):
        flexdyn.SimulationOptions(linear_solver="lu")
    assert isinstance(flexdyn.ArgumentError("x"), ValueError)


def test_keyword_overrides_equal_an_options_object(arm):
    q0 = np.array([0.0, -0.6, 1.2, 0.0, 0.5, 0.0])
    tr = flexdyn.PointToPointTrajectory(q0, q0 + 0.3, 0.2)
    pd = flexdyn.PDController(arm, tr, gravity_compensation=True)
    x0, xd0 = arm.undeformed_state(q0), np.zeros(arm.nx)
    t = np.linspace(0, 0.02, 5)
    for kw in (dict(method="auto", rtol=1e-7, atol=1e-10, linear_solver="band"), dict(method="rk4", step=1e-4)):
        by_keyword = flexdyn.simulate(arm, x0, xd0, t, pd, **kw)
        opts = flexdyn.SimulationOptions(**kw)
        by_object = flexdyn.simulate(arm, x0, xd0, t, pd, options=opts)
        positional = flexdyn.simulate(arm, x0, xd0, t, pd, opts)
        # keywords override the options object, which they leave as it was
        base = flexdyn.SimulationOptions(rtol=1e-3, method="cvode", step=1e-2)
        overridden = flexdyn.simulate(arm, x0, xd0, t, pd, base, **kw)
        assert (base.rtol, base.method, base.step) == (1e-3, "cvode", 1e-2)
        for r in (by_object, positional, overridden):
            for key in "tqvu":
                assert np.array_equal(getattr(r, key), getattr(by_keyword, key)), (kw, key)
            assert r.stats.steps == by_keyword.stats.steps and r.stats.rhs_evals == by_keyword.stats.rhs_evals
    with pytest.raises(flexdyn.ArgumentError, match="unknown option 'tolerance'"):
        flexdyn.simulate(arm, x0, xd0, t, pd, tolerance=1e-6)
    with pytest.raises(flexdyn.ArgumentError, match="unknown option '_secret'"):
        flexdyn.simulate(arm, x0, xd0, t, pd, _secret=1)


def check_result(r, t, nq, nv, nu):
    K = len(t)
    assert isinstance(r, flexdyn.SimulationResult)
    assert r.t.shape == (K,) and np.array_equal(r.t, t)
    assert r.q.shape == (K, nq) and r.v.shape == (K, nv) and r.u.shape == (K, nu)
    assert all(np.all(np.isfinite(x)) for x in (r.q, r.v, r.u))
    assert isinstance(r.events, list) and r.events == []
    s = r.stats
    assert isinstance(s, flexdyn.SimulationStats)
    assert s.steps > 0 and s.rhs_evals > 0 and s.wall_time >= 0
    for key in ("jacobian_evals", "linear_setups", "error_test_failures", "nonlinear_iterations",
                "nonlinear_convergence_failures"):
        assert getattr(s, key) >= 0, key
    assert "SimulationResult" in repr(r) and "SimulationStats" in repr(s)


def test_result_shapes_for_every_model(arm, four_bar):
    t = np.array([0.0, 1e-3, 2e-3])
    # SmallDeformationModel: q, v are the state x and its rate xd
    assert (arm.nq, arm.nv, arm.nu) == (42, 42, 6)
    x0 = arm.undeformed_state(np.zeros(6))
    check_result(flexdyn.simulate(arm, x0, np.zeros(arm.nv), t), t, arm.nq, arm.nv, arm.nu)
    # CompliantModel: the augmented tree's q and v
    cm = arm.compliant
    assert (cm.nq, cm.nv, cm.nu) == (48, 42, 6)
    check_result(flexdyn.simulate(cm, cm.undeformed_configuration(np.zeros(6)), np.zeros(cm.nv), t), t,
                 cm.nq, cm.nv, cm.nu)
    # ClosedLinkModel: from a ClosedLinkState or from (q, v); the same run either way
    m, rm, d, q, x = four_bar
    assert (m.nq, m.nv, m.nu) == (7 * 3 + 1, 6 * 3 + 1, 1)
    from_state = flexdyn.simulate(m, x, t)
    check_result(from_state, t, m.nq, m.nv, m.nu)
    qc, vc = flexdyn.pack_closed_link_state(m, x)
    from_vectors = flexdyn.simulate(m, qc, vc, t)
    for key in "qvu":
        assert np.array_equal(getattr(from_state, key), getattr(from_vectors, key)), key
    np.testing.assert_array_equal(from_state.q[0], qc)
    # RigidLoopModel: the tree's coordinates, u the generalized forces on them (nu = nv)
    assert (rm.nq, rm.nv, rm.nu) == (3, 3, 3)
    r = flexdyn.simulate(rm, q, np.zeros(rm.nv), t, method="rk4", step=1e-4)
    check_result(r, t, rm.nq, rm.nv, rm.nu)
    assert max(np.abs(flexdyn.loop_residual(rm, d, qk)).max() for qk in r.q) < 1e-10


def test_a_controller_made_for_one_model_is_refused_on_another(arm):
    t = [0.0, 1e-3]
    q0 = np.zeros(6)
    tr6 = flexdyn.PointToPointTrajectory(q0, q0 + 0.1, 1.0)
    # two loads of the same URDF are two models
    cm, other = arm.compliant, flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf")
    pd = flexdyn.PDController(cm, tr6)
    qc, vc = cm.undeformed_configuration(q0), np.zeros(cm.nv)
    flexdyn.simulate(cm, qc, vc, t, pd)  # its own model: fine
    with pytest.raises(flexdyn.ArgumentError, match="controller was made for another model.*CompliantModel"):
        flexdyn.simulate(other, qc, vc, t, pd)
    # a controller of one small-deformation model on another one (made from the same robot)
    small = flexdyn.SmallDeformationModel(cm)
    x0, xd0 = small.undeformed_state(q0), np.zeros(small.nv)
    flexdyn.simulate(small, x0, xd0, t, flexdyn.PDController(small, tr6))
    with pytest.raises(flexdyn.ArgumentError, match="controller was made for another model.*SmallDeformationModel"):
        flexdyn.simulate(small, x0, xd0, t, flexdyn.PDController(arm, tr6))
    # a controller of another kind of model: the exact model's on a small-deformation model
    with pytest.raises(flexdyn.ArgumentError, match="controller was made for another model"):
        flexdyn.simulate(small, x0, xd0, t, pd)


def test_the_small_models_controller_is_refused_on_its_compliant_model(arm):
    """sm.compliant is a view of the CompliantModel inside the SmallDeformationModel; a controller
    made for one of the two reads its motor angles at the other's coordinates, so each refuses the other."""
    t = [0.0, 1e-3]
    q0 = np.zeros(6)
    tr6 = flexdyn.PointToPointTrajectory(q0, q0 + 0.1, 1.0)
    cm = arm.compliant
    with pytest.raises(flexdyn.ArgumentError, match="controller was made for another model"):
        flexdyn.simulate(cm, cm.undeformed_configuration(q0), np.zeros(cm.nv), t, flexdyn.PDController(arm, tr6))
    with pytest.raises(flexdyn.ArgumentError, match="controller was made for another model"):
        flexdyn.simulate(arm, arm.undeformed_state(q0), np.zeros(arm.nv), t, flexdyn.PDController(cm, tr6))


def test_a_closed_chain_controller_is_refused_on_another_model(four_bar):
    t = [0.0, 1e-3]
    m, rm, d, q, x = four_bar
    tr1 = flexdyn.PointToPointTrajectory([0.4], [0.5], 1.0)
    pd_m = flexdyn.PDController(m, tr1)
    flexdyn.simulate(m, x, t, pd_m)
    again = flexdyn.load_closed_link_urdf(MODELS / "four_bar.urdf")
    with pytest.raises(flexdyn.ArgumentError, match="controller was made for another model.*ClosedLinkModel"):
        flexdyn.simulate(again, x, t, pd_m)
    pd_rm = flexdyn.PDController(rm, tr1)
    flexdyn.simulate(rm, q, np.zeros(rm.nv), t, pd_rm, method="rk4", step=1e-4)
    with pytest.raises(flexdyn.ArgumentError, match="controller was made for another model.*RigidLoopModel"):
        flexdyn.simulate(flexdyn.RigidLoopModel(m), q, np.zeros(rm.nv), t, pd_rm, method="rk4", step=1e-4)
    with pytest.raises(flexdyn.ArgumentError, match="controller was made for another model"):
        flexdyn.simulate(rm, q, np.zeros(rm.nv), t, pd_m, method="rk4", step=1e-4)


def test_constant_inputs_equal_a_callable_returning_them(arm, four_bar):
    t = np.linspace(0.0, 4e-3, 3)

    def same_runs(model, q0, v0, u, **kw):
        const = flexdyn.simulate(model, q0, v0, t, np.array(u, dtype=float), **kw)
        seen = []

        def law(time, q, v):
            seen.append(time)
            return np.array(u, dtype=float)

        call = flexdyn.simulate(model, q0, v0, t, law, **kw)
        assert seen  # the callable was called
        for key in "tqvu":
            assert np.array_equal(getattr(const, key), getattr(call, key)), (type(model).__name__, key)
        assert const.stats.steps == call.stats.steps
        np.testing.assert_array_equal(const.u, np.tile(u, (len(t), 1)))
        return const

    u6 = [0.5, -0.3, 0.2, 0.1, -0.1, 0.05]
    same_runs(arm, arm.undeformed_state(np.zeros(6)), np.zeros(arm.nv), u6)
    cm = arm.compliant
    same_runs(cm, cm.undeformed_configuration(np.zeros(6)), np.zeros(cm.nv), u6)
    m, rm, d, q, x = four_bar
    qc, vc = flexdyn.pack_closed_link_state(m, x)
    same_runs(m, qc, vc, [0.2])
    r = same_runs(rm, q, np.zeros(rm.nv), [0.3, 0.0, 0.0], method="rk4", step=1e-4)
    # the constant input moves the mechanism (it is not ignored): zero inputs give another motion
    assert not np.array_equal(r.q, flexdyn.simulate(rm, q, np.zeros(rm.nv), t, method="rk4", step=1e-4).q)
    # lists work as constant inputs; a wrong size is an ArgumentError naming the controller
    np.testing.assert_array_equal(flexdyn.simulate(m, qc, vc, t, [0.2]).q, flexdyn.simulate(m, qc, vc, t, np.array([0.2])).q)
    with pytest.raises(flexdyn.ArgumentError, match=r"controller \(constant inputs\) has size 2, expected 6"):
        flexdyn.simulate(arm, arm.undeformed_state(np.zeros(6)), np.zeros(arm.nv), t, [1.0, 2.0])
