"""The integrators from Python: ARKODE's explicit and diagonally implicit methods, CVODE with its
order capped, method "auto" and what it reports, per-entry tolerances and the tool-position
tolerance, on the seed arm (small-deformation and exact models)."""
import numpy as np
import pytest

import flexdyn
from conftest import MODELS

Q0 = np.array([0.0, -0.6, 1.2, 0.0, 0.5, 0.0])


@pytest.fixture(scope="module")
def arm():
    return flexdyn.SmallDeformationModel(flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf"))


@pytest.fixture(scope="module")
def motion(arm):
    tr = flexdyn.PointToPointTrajectory(Q0, Q0 + 0.3, 0.2, "second_degree")
    pd = flexdyn.PDController(arm, tr, gravity_compensation=True, velocity_feedforward=True)
    x0 = flexdyn.static_deflection(arm, Q0).q
    t = np.linspace(0, 0.2, 21)
    ref = flexdyn.simulate(arm, x0, np.zeros(arm.nx), t, pd, method="cvode", rtol=1e-11, atol=1e-15)
    return pd, x0, t, ref


def tool(arm, X):
    zero = np.zeros(arm.nx)
    out = []
    for x in X:
        q, _ = flexdyn.small_to_exact_state(arm, x, zero)
        out.append(flexdyn.end_effector_error(arm.compliant, q, "tool")["actual"][:3, 3])
    return np.array(out)


@pytest.mark.parametrize("kw", [dict(method="erk"), dict(method="erk", table="VERNER_8_5_6"),
                                dict(method="dirk"), dict(method="dirk", table="ARKODE_ESDIRK436L2SA_6_3_4"),
                                dict(method="dirk", linear_solver="dense"), dict(method="cvode", max_order=2),
                                dict(method="cvode", stability_limit_detection=True), dict(method="auto")])
def test_every_adaptive_method_follows_the_reference(arm, motion, kw):
    pd, x0, t, ref = motion
    r = flexdyn.simulate(arm, x0, np.zeros(arm.nx), t, pd, rtol=1e-9, atol=1e-12, **kw)
    scale = np.abs(ref.q).max()
    assert np.abs(r.q - ref.q).max() < 1e-6 * scale, (kw, r.stats)
    assert r.stats.steps > 0 and r.stats.method
    if kw["method"] != "auto":
        assert r.stats.method.startswith(kw["method"]) and r.stats.method_reason == ""
    if "table" in kw:
        assert r.stats.method.endswith(kw["table"].replace("ARKODE_", ""))


def test_auto_reports_what_it_chose_and_why(arm, motion):
    pd, x0, t, _ = motion
    # 0.2 s: few enough structural periods that an explicit method is cheaper
    short = flexdyn.simulate(arm, x0, np.zeros(arm.nx), t, pd, rtol=1e-3, atol=1e-7)
    assert short.stats.method.startswith("erk") and "not stiff" in short.stats.method_reason
    # 2 s of the same: stiff
    loose = flexdyn.simulate(arm, x0, np.zeros(arm.nx), np.linspace(0, 2, 11), pd, rtol=1e-3, atol=1e-7)
    # the seed arm: its fastest structural mode near 2000 1/s, lightly damped
    assert 1.5e3 < loose.stats.spectral_radius < 3e3 and 0 < loose.stats.damping_ratio < 0.3
    assert loose.stats.method.startswith("dirk") and "lightly damped" in loose.stats.method_reason
    assert "spectral radius" in loose.stats.method_reason
    # stated explicitly, nothing is estimated
    r = flexdyn.simulate(arm, x0, np.zeros(arm.nx), t, pd, method="cvode", rtol=1e-3)
    assert r.stats.method == "cvode" and r.stats.spectral_radius == 0 and r.stats.method_reason == ""


def test_tool_tolerance_bounds_the_tool_error(arm, motion):
    pd, x0, t, ref = motion
    ref_tool = tool(arm, ref.q)
    errors = {}
    for tau in (1e-4, 1e-6):
        r = flexdyn.simulate(arm, x0, np.zeros(arm.nx), t, pd, method="dirk", tool_tolerance=tau)
        errors[tau] = np.linalg.norm(tool(arm, r.q) - ref_tool, axis=1).max()
        assert errors[tau] < tau, (tau, errors[tau])
    assert errors[1e-6] < errors[1e-4]


def test_tool_tolerance_on_the_exact_model(arm):
    cm = arm.compliant
    tr = flexdyn.PointToPointTrajectory(Q0, Q0 + 0.3, 0.1, "second_degree")
    pd = flexdyn.PDController(cm, tr, gravity_compensation=True, velocity_feedforward=True)
    x0 = flexdyn.static_deflection(arm, Q0).q
    q, v = flexdyn.small_to_exact_state(arm, x0, np.zeros(arm.nx))
    t = np.linspace(0, 0.1, 11)
    ref = flexdyn.simulate(cm, q, v, t, pd, method="cvode", rtol=1e-11, atol=1e-14)
    r = flexdyn.simulate(cm, q, v, t, pd, method="dirk", tool_tolerance=1e-5, tool_frame="tool")
    err = max(np.linalg.norm(flexdyn.end_effector_error(cm, a, "tool")["actual"][:3, 3] -
                             flexdyn.end_effector_error(cm, b, "tool")["actual"][:3, 3]) for a, b in zip(r.q, ref.q))
    assert err < 1e-5
    with pytest.raises(flexdyn.ArgumentError, match="no frame named 'gripper'"):
        flexdyn.simulate(cm, q, v, t, pd, tool_tolerance=1e-5, tool_frame="gripper")


def test_per_entry_tolerances_and_bad_options(arm, motion):
    pd, x0, t, _ = motion
    xd0 = np.zeros(arm.nx)
    o = flexdyn.SimulationOptions(method="cvode", atol_q=np.full(arm.nx, 1e-9), atol_v=np.full(arm.nx, 1e-9))
    assert o.atol_q.shape == (arm.nx,)
    assert flexdyn.simulate(arm, x0, xd0, t, pd, o).stats.steps > 0
    with pytest.raises(flexdyn.ArgumentError, match="atol_q and atol_v need the model's 42 and 42 entries"):
        flexdyn.simulate(arm, x0, xd0, t, pd, atol_q=np.full(3, 1e-9), atol_v=np.full(arm.nx, 1e-9))
    with pytest.raises(flexdyn.ArgumentError, match=r"atol_q\[0\] must be a positive"):
        flexdyn.simulate(arm, x0, xd0, t, pd, atol_q=np.zeros(arm.nx), atol_v=np.full(arm.nx, 1e-9))
    with pytest.raises(flexdyn.ArgumentError, match="unknown ARKODE explicit .erk. table 'RK45'.*DORMAND_PRINCE_7_4_5"):
        flexdyn.simulate(arm, x0, xd0, t, pd, method="erk", table="RK45")
    with pytest.raises(flexdyn.ArgumentError, match="max_order must be 1..5"):
        flexdyn.simulate(arm, x0, xd0, t, pd, method="cvode", max_order=7)
    with pytest.raises(flexdyn.ArgumentError, match="tool_tolerance must be >= 0"):
        flexdyn.simulate(arm, x0, xd0, t, pd, tool_tolerance=float("nan"))


def test_generalized_alpha_is_second_order_on_the_arm(arm, motion):
    """Fixed-step generalized-alpha from Python: the tool error against the reference falls about
    4x per halved step (second order) at rho_infinity 0.8 and 0.5; rho_infinity outside [0, 1] is
    refused by name."""
    pd, x0, t, ref = motion
    ref_tool = tool(arm, ref.q)
    for rho in (0.8, 0.5):
        errs = []
        for h in (2e-3, 1e-3):
            r = flexdyn.simulate(arm, x0, np.zeros(arm.nx), t, pd, method="generalized_alpha", step=h, rho_infinity=rho)
            assert r.stats.method == "generalized_alpha"
            errs.append(np.linalg.norm(tool(arm, r.q) - ref_tool, axis=1).max())
        assert errs[0] < 1e-4
        assert 3.0 < errs[0] / errs[1] < 5.0, errs
    with pytest.raises(flexdyn.ArgumentError, match=r"rho_infinity \(generalized-alpha\) must be in \[0, 1\], got -0.1"):
        flexdyn.simulate(arm, x0, np.zeros(arm.nx), t, pd, method="galpha", step=1e-3, rho_infinity=-0.1)
