"""simulate(..., progress=...): the simulated time reaches the display in order up to the end time,
a display is shown when asked and silent otherwise, Ctrl-C ends the simulation with
KeyboardInterrupt, and a display that fails does not stop the simulation."""
import signal

import numpy as np
import pytest

import flexdyn
from flexdyn.experiments import _common as C


@pytest.fixture(scope="module")
def arm():
    _, sm = C.seed_arm("8.2")
    return sm, sm.undeformed_state(np.array([0, -0.6, 1.2, 0, 0.5, 0])), np.zeros(sm.nx)


def test_a_callable_sees_the_simulated_time_in_order_up_to_the_end(arm):
    sm, x0, xd0 = arm
    seen = []
    t = np.linspace(0, 0.3, 301)
    res = flexdyn.simulate(sm, x0, xd0, t, None, progress=seen.append)
    plain = flexdyn.simulate(sm, x0, xd0, t, None)
    assert np.array_equal(res.q, plain.q)  # the display changes nothing
    assert seen[0] == 0.0 and seen[-1] == pytest.approx(0.3) and seen == sorted(seen)
    assert len(seen) <= 301


def test_a_bar_is_shown_when_asked_and_silent_otherwise(arm, capfd):
    sm, x0, xd0 = arm
    t = np.linspace(0, 0.05, 11)
    flexdyn.simulate(sm, x0, xd0, t, None, progress="always")
    err = capfd.readouterr().err
    assert "simulate" in err and "0.05/0.05" in err
    flexdyn.simulate(sm, x0, xd0, t, None, progress=True)  # stderr is not a terminal under pytest
    flexdyn.simulate(sm, x0, xd0, t, None, progress=False)
    assert capfd.readouterr().err == ""
    with pytest.raises(TypeError, match="progress must be True, False, None, 'always' or a callable"):
        flexdyn.simulate(sm, x0, xd0, t, None, progress="loud")


def test_ctrl_c_ends_the_simulation_with_keyboard_interrupt(arm):
    sm, x0, xd0 = arm
    calls = []

    def press_ctrl_c(t):
        calls.append(t)
        if len(calls) == 1:
            signal.raise_signal(signal.SIGINT)

    # Python's own Ctrl-C handler (a library loaded by another test may have installed its own)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            flexdyn.simulate(sm, x0, xd0, np.linspace(0, 5.0, 5001), None, progress=press_ctrl_c, rtol=1e-10)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert len(calls) == 1


def test_a_failing_display_does_not_stop_the_simulation(arm):
    sm, x0, xd0 = arm

    def broken(t):
        raise RuntimeError("the display broke")

    res = flexdyn.simulate(sm, x0, xd0, np.linspace(0, 0.05, 11), None, progress=broken)
    assert res.q.shape == (11, sm.nx)
