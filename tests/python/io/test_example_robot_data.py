"""Every URDF of example-robot-data: when Pinocchio loads it, flexdyn loads it (fixed and floating
base) with Pinocchio's layout and joint order, and RNEA, ABA and CRBA agree at random states.
Physically inconsistent inertias are warnings (Python UserWarning and model.warnings), refused with
strict=True, made consistent with repair="clamp"."""
import re
import warnings

import numpy as np
import pytest

import flexdyn
from flexdyn.reference_data import example_robot_data_dir

N_STATES = 3
RTOL = 1e-8  # relative to the largest entry of Pinocchio's result (at least 1)

_DIR = example_robot_data_dir()
# when example-robot-data is absent, one placeholder id lets the `robots` fixture skip (or fail in CI)
FILES = sorted(str(p.relative_to(_DIR)) for p in _DIR.rglob("*.urdf")) if _DIR else ["example-robot-data"]

# Pinocchio loads these, but some joints move no mass or inertia (Romeo's massless hands, the
# grippers of romeo_laas_small without <inertial>): the mass matrix is singular and Pinocchio's ABA
# returns NaN. flexdyn refuses them, naming the link and the joint. romeo_laas_small also has bodies
# with indefinite inertias (its torso and hips), refused first unless repaired.
SINGULAR = {  # file: (error as written, error with repair="clamp")
    "romeo_description/urdf/romeo.urdf":
        (r"romeo\.urdf:1044: link 'LFinger21Link': has zero mass and no rotational inertia, nor does anything it "
         r"carries: joint 'LFinger21' .*singular.*\(singular about 24 joints in all: 'LFinger22'",) * 2,
    "romeo_description/urdf/romeo_laas_small.urdf":
        (r"romeo_laas_small\.urdf:\d+: link '(LHipPitch_link|body)': the body that joint '(LHipPitch_joint|root_joint)' "
         r"moves .* not positive semi-definite",
         r"romeo_laas_small\.urdf:46: link 'l_gripper': has no <inertial>, nor does anything it carries: "
         r"joint 'l_gripper_joint' .*singular"),
}


def load(path, floating_base, **options):
    """flexdyn.load_urdf, checking that every entry of model.warnings was issued as a UserWarning."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = flexdyn.load_urdf(path, floating_base=floating_base, **options)
    assert [str(w.message) for w in caught] == model.warnings
    assert all(w.category is UserWarning for w in caught)
    return model


def pin_load(pin, path, floating_base):
    return pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer()) if floating_base \
        else pin.buildModelFromUrdf(str(path))


def rel_error(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if b.size == 0:
        return 0.0
    return float(np.max(np.abs(a - b))) / max(1.0, float(np.max(np.abs(b))))


def max_errors(pin, fm, pm, seed):
    """Largest relative errors of RNEA, ABA and CRBA against Pinocchio at N_STATES random states."""
    fd, pd = fm.create_data(), pm.createData()
    rng = np.random.default_rng(seed)
    worst = {"rnea": 0.0, "aba": 0.0, "crba": 0.0}
    for k in range(N_STATES):
        q = flexdyn.random_configuration(fm, seed * 100 + k)  # Pinocchio's layout: (cos, sin), quaternions
        v, a, tau = rng.uniform(-1, 1, (3, fm.nv))
        worst["rnea"] = max(worst["rnea"], rel_error(flexdyn.rnea(fm, fd, q, v, a), pin.rnea(pm, pd, q, v, a)))
        worst["aba"] = max(worst["aba"], rel_error(flexdyn.aba(fm, fd, q, v, tau), pin.aba(pm, pd, q, v, tau)))
        Mp = pin.crba(pm, pd, q)
        worst["crba"] = max(worst["crba"], rel_error(flexdyn.crba(fm, fd, q), np.triu(Mp) + np.triu(Mp, 1).T))
    return worst


def rotational_inertia(model, j):
    """Rotational inertia of joint j's body about its centre of mass, from the 6x6 spatial inertia."""
    m, c = model.body_mass(j), np.asarray(model.body_com(j))
    cx = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    return model.body_inertia(j)[3:, 3:] + m * cx @ cx


@pytest.mark.parametrize("rel", FILES)
def test_flexdyn_loads_what_pinocchio_loads_and_agrees(pin, robots, rel):
    path = robots / rel
    for floating in (False, True):
        try:
            pm = pin_load(pin, path, floating)
        except (RuntimeError, ValueError):  # ur3.urdf: urdfdom finds no robot name; flexdyn uses urdfdom too
            with pytest.raises(flexdyn.UrdfError, match=re.escape(str(path)) + ": invalid URDF"):
                flexdyn.load_urdf(path, floating_base=floating)
            continue
        if rel in SINGULAR:
            with pytest.raises(flexdyn.UrdfError, match=SINGULAR[rel][0]):
                load(path, floating)
            with pytest.raises(flexdyn.UrdfError, match=SINGULAR[rel][1]):
                load(path, floating, repair="clamp")
            pd = pm.createData()
            M = pin.crba(pm, pd, pin.neutral(pm))
            eig = np.linalg.eigvalsh(np.triu(M) + np.triu(M, 1).T)
            assert eig[0] < 1e-12 * eig[-1], "flexdyn refuses a model whose mass matrix is regular"
            continue
        fm = load(path, floating)
        assert (fm.nq, fm.nv) == (pm.nq, pm.nv)
        assert fm.joint_names == list(pm.names)[1:]
        errors = max_errors(pin, fm, pm, seed=sum(map(ord, rel)) % 1000 + floating)
        for what, err in errors.items():
            assert err <= RTOL, f"{rel} floating={floating}: {what} relative error {err:.2e} > {RTOL:g}"


def test_strict_refuses_a_placeholder_inertia(robots):
    path = robots / "anymal_b_simple_description/robots/anymal.urdf"
    pattern = (r"anymal\.urdf:42: link 'base': rotational inertia violates the triangle inequality I1 \+ I2 >= I3 "
               r"\(principal moments .*, 3e-06 kg m\^2\); strict loading refuses")
    for floating in (False, True):
        with pytest.raises(flexdyn.UrdfError, match=pattern):
            flexdyn.load_urdf(path, floating_base=floating, strict=True)


def test_inconsistent_inertias_are_warned_and_listed(robots):
    path = robots / "anymal_b_simple_description/robots/anymal.urdf"
    pattern = r"anymal\.urdf:42: link 'base': rotational inertia violates the triangle inequality.*kept as written"
    with pytest.warns(UserWarning, match=pattern):
        m = flexdyn.load_urdf(path, floating_base=True)
    assert len(m.warnings) == 1 and re.search(pattern, m.warnings[0])
    with pytest.raises(AttributeError):
        m.warnings = []
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warnings as errors reach the caller as exceptions
        with pytest.raises(UserWarning, match=pattern):
            flexdyn.load_urdf(path)
    assert flexdyn.load_urdf(robots / "solo_description/robots/solo12.urdf").warnings == []


# robots whose links have inconsistent inertias (placeholders, sensors, cameras)
REPAIRED = ["anymal_b_simple_description/robots/anymal.urdf", "anymal_c_simple_description/urdf/anymal.urdf",
            "go1_description/urdf/go1.urdf", "hyq_description/robots/hyq_no_sensors.urdf",
            "pr2_description/urdf/pr2.urdf", "allegro_hand_description/urdf/allegro_left_hand.urdf",
            "tiago_description/robots/tiago.urdf", "romeo_description/urdf/romeo_small.urdf",
            "alex_description/urdf/alex_psyonic_hands.urdf"]


@pytest.mark.parametrize("rel", REPAIRED)
def test_repair_makes_every_inertia_consistent(pin, robots, rel):
    path = robots / rel
    as_written = load(path, True)
    assert as_written.warnings, "the robot was expected to have inconsistent inertias"
    m = load(path, True, repair="clamp")
    assert [w.split(";")[0] for w in m.warnings] == [w.split(";")[0] for w in as_written.warnings]
    assert all("; repaired (clamp) to (principal moments" in w for w in m.warnings)
    for j in range(1, m.njoints):
        lam = np.linalg.eigvalsh(rotational_inertia(m, j))
        assert lam[0] > 0, f"{m.joint_names[j - 1]}: not positive definite {lam}"
        assert lam[0] + lam[1] >= lam[2] * (1 - 1e-9), f"{m.joint_names[j - 1]}: triangle inequality {lam}"
    # only the inertias changed: Pinocchio with flexdyn's repaired inertias gives the same dynamics
    pm = pin_load(pin, path, True)
    for j in range(1, m.njoints):
        pm.inertias[j] = pin.Inertia(m.body_mass(j), np.asarray(m.body_com(j)), rotational_inertia(m, j))
    for what, err in max_errors(pin, m, pm, seed=3).items():
        assert err <= RTOL, f"{rel} repaired: {what} relative error {err:.2e}"


def test_repair_names_are_checked(robots):
    path = robots / "anymal_b_simple_description/robots/anymal.urdf"
    with pytest.raises(flexdyn.ArgumentError, match=r"unknown inertia repair 'fix' \(choices: 'none', 'clamp'\)"):
        flexdyn.load_urdf(path, repair="fix")
    with pytest.raises(flexdyn.ArgumentError, match="repair must be None or a string"):
        flexdyn.load_urdf(path, repair=1)
    with pytest.warns(UserWarning, match="kept as written"):
        flexdyn.load_urdf(path, repair="none")
