"""Jacobian performance measures from Python: closed forms, the rank formula, densities,
gradients, the dynamic ellipsoid, errors."""
import numpy as np
import pytest

import flexdyn
from conftest import MODELS

XZ = [0, 2]  # the planar 2R arm moves in the xz plane


@pytest.fixture(scope="module")
def arm():
    m = flexdyn.load_urdf(MODELS / "planar_2r.urdf")
    return m, m.create_data()


def test_planar_closed_form_and_singularity(arm):
    m, d = arm
    for q2 in (-2.0, 0.5, 1.5):
        J = flexdyn.task_jacobian(m, d, [0.3, q2], "tool", task=XZ)
        assert flexdyn.manipulability(J) == pytest.approx(0.5 * abs(np.sin(q2)), rel=1e-12)
    Js = flexdyn.task_jacobian(m, d, [0.3, 0.0], "tool", task=XZ)
    for kind in ("yoshikawa", "inverse_condition", "min_singular", "harmonic_mean"):
        w = flexdyn.manipulability(Js, kind=kind)
        assert np.isfinite(w) and w == pytest.approx(0.0, abs=1e-12)
    assert flexdyn.stochastic_singularity_measure(Js) == pytest.approx(0.5)
    e = flexdyn.manipulability_ellipsoid(flexdyn.task_jacobian(m, d, [0.3, 1.0], "tool", task=XZ))
    assert e["rank"] == 2 and e["axes"].shape == (2,)


def test_rank_formula_and_densities():
    rng = np.random.default_rng(2)
    for mdim in (2, 3, 6):
        for r in range(mdim + 1):
            J = rng.normal(size=(mdim, r)) @ rng.normal(size=(r, mdim + 1))
            assert flexdyn.stochastic_singularity_measure(J) == pytest.approx((mdim - r) / mdim, abs=1e-12)
    J = np.array([[1.0, 0.0], [0.0, 0.0]])  # loses the y direction
    e_uniform = flexdyn.stochastic_singularity_measure(J, density=lambda x: 1.0)
    assert e_uniform == pytest.approx(0.5, rel=1e-8)
    # a density favouring y makes the loss larger; the deviation family tends to it as g grows
    e_y = flexdyn.stochastic_singularity_measure(J, density=lambda x: np.exp(4 * x[1] ** 2))
    assert e_y > 0.7
    dev = [flexdyn.stochastic_singularity_measure(J, density=("deviation", g, [0.0, 1.0])) for g in (0.0, 2.0, 10.0)]
    assert dev[0] == pytest.approx(0.5, abs=1e-6) and dev[0] < dev[1] < dev[2] < 1.0
    S, err = flexdyn.direction_second_moment(2, lambda x: 1.0 + x[0], tol=1e-10)
    assert err < 1e-10 and np.trace(S) == pytest.approx(1.0)
    with pytest.raises(flexdyn.ArgumentError, match="density must be"):
        flexdyn.stochastic_singularity_measure(J, density=42)
    with pytest.raises(flexdyn.ArgumentError, match="unknown manipulability kind"):
        flexdyn.manipulability(J, kind="volume")


def test_gradient_matches_finite_differences(arm):
    m, d = arm
    q = np.array([0.3, 1.1])
    for kind in ("yoshikawa", "inverse_condition", "min_singular", "harmonic_mean"):
        g = flexdyn.manipulability_gradient(m, q, "tool", kind=kind, task=XZ)
        h = 1e-6
        fd = [(flexdyn.manipulability(flexdyn.task_jacobian(m, d, q + h * e, "tool", task=XZ), kind=kind) -
               flexdyn.manipulability(flexdyn.task_jacobian(m, d, q - h * e, "tool", task=XZ), kind=kind)) / (2 * h)
              for e in np.eye(2)]
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-9)


def test_dynamic_manipulability(arm):
    m, d = arm
    q, v = np.array([0.3, 1.1]), np.array([0.5, -0.2])
    r = flexdyn.dynamic_manipulability(m, d, q, v, frame="tool", task=XZ)
    J = flexdyn.task_jacobian(m, d, q, "tool", task=XZ)
    M = flexdyn.crba(m, d, q)
    np.testing.assert_allclose(r["JMinv"], J @ np.linalg.inv(M), atol=1e-12)
    assert r["measure"] == pytest.approx(np.sqrt(np.linalg.det(r["JMinv"] @ r["JMinv"].T)), rel=1e-10)
    # at rest the centre is the gravity-driven acceleration of the tool: J aba(q, 0, 0)
    r0 = flexdyn.dynamic_manipulability(m, d, q, frame="tool", task=XZ)
    np.testing.assert_allclose(r0["center"], J @ flexdyn.aba(m, d, q, np.zeros(2), np.zeros(2)), atol=1e-12)


def test_stochastic_manipulability(arm):
    m, d = arm
    J = flexdyn.task_jacobian(m, d, [0.3, 1.2], "tool", task=XZ)
    s = np.linalg.svd(J, compute_uv=False)
    a, b = s
    for _ in range(40):
        a, b = (a + b) / 2, np.sqrt(a * b)
    assert flexdyn.stochastic_manipulability(J, tol=1e-10) == pytest.approx(s[0] * s[1] / a, rel=1e-9)
    assert flexdyn.stochastic_manipulability(J, density=lambda x: 1 + x[0] ** 2) > 0
    e = flexdyn.stochastic_dynamic_manipulability(m, d, [0.3, 1.2], frame="tool", task=XZ)
    assert np.isfinite(e) and e >= 0


def test_measure_gradient_every_measure(arm):
    """measure_gradient of the kinematic, dynamic and stochastic measures against central differences;
    the planar 2R closed form w = l1 l2 |sin q2| gives dw/dq = (0, l1 l2 cos q2)."""
    m, d = arm
    q = np.array([0.4, 1.1])
    g = flexdyn.measure_gradient(m, q, "tool", "yoshikawa", task=XZ)
    assert np.allclose(g, [0.0, 1.0 * 0.5 * np.cos(1.1)], atol=1e-9)
    v = np.array([0.3, -0.2])
    measures = {
        "dynamic": lambda x: flexdyn.dynamic_manipulability(m, d, x, v, "tool", task=XZ)["measure"],
        "stochastic": lambda x: flexdyn.stochastic_manipulability(flexdyn.task_jacobian(m, d, x, "tool", XZ), tol=1e-10),
        "stochastic_singularity": lambda x: flexdyn.stochastic_singularity_measure(
            flexdyn.task_jacobian(m, d, x, "tool", XZ), damping=0.1),
    }
    for name, f in measures.items():
        g = flexdyn.measure_gradient(m, q, "tool", name, task=XZ, v=v, damping=0.1, tol=1e-8)
        h = 1e-6
        fd = [(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(2)]
        assert np.allclose(g, fd, rtol=1e-4, atol=1e-7), name
    with pytest.raises(flexdyn.ArgumentError):
        flexdyn.measure_gradient(m, q, "tool", "no_such_measure", task=XZ)
