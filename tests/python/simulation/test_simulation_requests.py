"""Requests a simulation cannot honour (issue 14): degenerate steps and time grids, options out of
range, states that overflow during the integration, results that overflow from finite inputs.
Each used to 'succeed' with unwritten rows, or fail with the wrong error type or no time."""
import math

import numpy as np
import pytest

import flexdyn
from conftest import MODELS


@pytest.fixture(scope="module")
def arm():
    return flexdyn.SmallDeformationModel(flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf"))


def start(arm):
    return arm.undeformed_state(np.zeros(6)), np.zeros(arm.nv)


@pytest.mark.parametrize("method", ["rk4", "newmark"])
@pytest.mark.parametrize("step, match", [
    (1e-300, "below the resolution of the times"),  # the step count overflowed its cast: 0 steps
    (math.inf, "must be a positive finite number"),  # 0 steps
    (math.nan, "must be a positive finite number"),
    (-1e-3, "must be a positive finite number"),
])
def test_fixed_steps_that_cannot_cover_the_grid_are_refused(arm, method, step, match):
    x0, xd0 = start(arm)
    with pytest.raises(flexdyn.ArgumentError, match=match):
        flexdyn.simulate(arm, x0, xd0, [0.0, 0.01], method=method, step=step)


@pytest.mark.parametrize("method", ["rk4", "newmark"])
def test_a_grid_longer_than_max_steps_is_refused_before_any_step(arm, method):
    x0, xd0 = start(arm)
    with pytest.raises(flexdyn.ArgumentError, match=r"needs 1e\+09 steps, more than max_steps = 500000"):
        flexdyn.simulate(arm, x0, xd0, [0.0, 1e3], method=method, step=1e-6)
    with pytest.raises(flexdyn.ArgumentError, match="below the resolution of the times"):  # 0 steps, once
        flexdyn.simulate(arm, x0, xd0, [0.0, 1e300], method=method)


@pytest.mark.parametrize("method", ["rk4", "newmark"])
def test_an_interval_shorter_than_the_step_still_writes_every_row(arm, method):
    x0, xd0 = start(arm)
    r = flexdyn.simulate(arm, x0, xd0, [0.0, 1e-14], method=method)  # ceil(1e-14 / 5e-5 - 1e-9) was 0 steps
    assert r.stats.steps == 1
    assert np.all(np.isfinite(r.q)) and np.allclose(r.q[1], r.q[0], atol=1e-12)


def test_times_closer_than_double_precision_resolves_are_refused(arm):
    x0, xd0 = start(arm)
    with pytest.raises(flexdyn.ArgumentError, match="closer than 1e-12 of their magnitude"):
        flexdyn.simulate(arm, x0, xd0, [1e6, 1e6 + 1e-10])
    with pytest.raises(flexdyn.ArgumentError, match=r"must be finite \(t_out\[1\] = nan\)"):
        flexdyn.simulate(arm, x0, xd0, [0.0, math.nan])


@pytest.mark.parametrize("option, value, match", [
    ("max_steps", 0, "max_steps must be > 0"),
    ("max_steps", -1, "max_steps must be > 0"),  # -1 removed CVODE's step limit
    ("max_step", -1.0, "max_step must be >= 0 and finite"),
    ("max_step", math.nan, "max_step must be >= 0 and finite"),
    ("rate_atol", math.nan, "rate_atol must be finite"),
    ("rtol", math.inf, "rtol must be a positive finite number"),
    ("atol", 0.0, "atol must be a positive finite number"),
])
def test_options_out_of_range_are_refused(arm, option, value, match):
    x0, xd0 = start(arm)
    with pytest.raises(flexdyn.ArgumentError, match=match):
        flexdyn.simulate(arm, x0, xd0, [0.0, 0.01], **{option: value})


@pytest.mark.parametrize("method", ["cvode", "ida", "rk4"])
def test_a_state_that_overflows_is_a_simulation_error_with_its_time(arm, method):
    x0, xd0 = start(arm)
    huge = np.full(arm.nu, 1e300)  # finite inputs that drive the state to infinity
    with pytest.raises(flexdyn.SimulationError, match=r"t = [0-9.e+-]+ s"):
        flexdyn.simulate(arm, x0, xd0, [0.0, 1.0], huge, method=method, step=1e-3)


def test_an_endless_grid_on_cvode_is_a_simulation_error(arm):
    x0, xd0 = start(arm)
    with pytest.raises(flexdyn.SimulationError) as e:
        flexdyn.simulate(arm, x0, xd0, [0.0, 1e300])
    assert "tout too far back" not in str(e.value)


def test_a_controller_error_keeps_its_type(arm):
    x0, xd0 = start(arm)
    with pytest.raises(flexdyn.ArgumentError, match="u returned by the controller has size 2, expected 6"):
        flexdyn.simulate(arm, x0, xd0, [0.0, 0.01], lambda t, x, xd: np.zeros(2), method="rk4")


def test_results_that_overflow_from_finite_inputs_are_errors():
    m = flexdyn.load_urdf(MODELS / "planar_2r.urdf")
    d = m.create_data()
    q, v = np.zeros(m.nq), np.full(m.nv, 1e200)
    with pytest.raises(flexdyn.ArgumentError, match="rnea: the result tau has non-finite entries"):
        flexdyn.rnea(m, d, q, v, np.zeros(m.nv))
    with pytest.raises(flexdyn.ArgumentError, match="aba: the result ddq has non-finite entries"):
        flexdyn.aba(m, d, q, v, np.zeros(m.nv))


def test_compliant_dynamics_refuse_non_unit_link_quaternions():
    cm = flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf")
    d = cm.create_data()
    q = cm.undeformed_configuration(np.zeros(6))
    v, u = np.zeros(cm.nv), np.zeros(cm.nu)
    flexdyn.compliant_forward_dynamics(cm, d, q, v, u)
    for scale in (0.0, 2.0):  # a zero or doubled quaternion changed the accelerations by ~2e6
        bad = q.copy()
        iq = cm.augmented.idx_q[cm.link_joint[1] - 1]  # the first link's free flyer: position, quaternion
        bad[iq + 3:iq + 7] *= scale
        with pytest.raises(flexdyn.ArgumentError, match="quaternion of joint"):
            flexdyn.compliant_forward_dynamics(cm, d, bad, v, u)
