"""Every URDF of example-robot-data: when Pinocchio loads it, flexdyn loads it (fixed and floating
base) with Pinocchio's layout and joint order, and RNEA, ABA and CRBA agree at random states.
Physically inconsistent inertias are warnings (Python UserWarning and model.warnings), refused with
strict=True, made consistent with repair="clamp". Joints about which the mass matrix is singular
(Romeo's massless hands) are warnings too: RNEA and CRBA agree with Pinocchio, ABA raises ModelError
naming the joint where Pinocchio's returns NaN, strict=True refuses them, and repair="clamp" gives
their bodies a tiny inertia (a 1 g sphere of radius 1 cm) so that ABA is defined."""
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
# returns NaN. flexdyn loads them with a warning per singular joint naming the link and the joint
# (strict=True refuses them); its ABA raises ModelError naming the joint. romeo_laas_small also has
# bodies with indefinite inertias (its base and hips): warnings, since the mass matrix stays positive
# definite about their joints (the hips' D = S^T I^A S >= 0.25 kg m^2 against principal moments of
# -0.0027 kg m^2).
SINGULAR = {  # file: (warnings as written, warning with repair="clamp" as written, strict error)
    "romeo_description/urdf/romeo.urdf":
        ((r"romeo\.urdf:1044: link 'LFinger21Link': has zero mass and no rotational inertia, nor does anything it "
          r"carries: joint 'LFinger21' .*singular",) * 2 +
         (r"romeo\.urdf:1044: link 'LFinger21Link': has zero mass and no rotational inertia, nor does anything it "
          r"carries: joint 'LFinger21' .*singular.*\(singular about 24 joints in all: 'LFinger22'.*strict",)),
    "romeo_description/urdf/romeo_laas_small.urdf":
        (r"romeo_laas_small\.urdf:\d+: link '(LHipPitch_link|body)': the body that joint '(LHipPitch_joint|root_joint)' "
         r"moves .* not positive semi-definite",
         r"romeo_laas_small\.urdf:46: link 'l_gripper': has no <inertial>, nor does anything it carries: "
         r"joint 'l_gripper_joint' .*singular",
         r"romeo_laas_small\.urdf:327: link 'body': rotational inertia is not positive semi-definite "
         r"\(principal moments -0\.0213.*strict loading refuses"),
}
SINGULAR_WARNING = (r":\d+: link '([^']+)': .*: joint '([^']+)' moves no mass or inertia that its own motion "
                    r"could act on, so the mass matrix is singular about joint '\2'; forward dynamics \(aba\) is "
                    r"undefined there")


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


def max_errors(pin, fm, pm, seed, algorithms=("rnea", "aba", "crba")):
    """Largest relative errors of RNEA, ABA and CRBA against Pinocchio at N_STATES random states."""
    fd, pd = fm.create_data(), pm.createData()
    rng = np.random.default_rng(seed)
    worst = dict.fromkeys(algorithms, 0.0)
    for k in range(N_STATES):
        q = flexdyn.random_configuration(fm, seed * 100 + k)  # Pinocchio's layout: (cos, sin), quaternions
        v, a, tau = rng.uniform(-1, 1, (3, fm.nv))
        if "rnea" in worst:
            worst["rnea"] = max(worst["rnea"], rel_error(flexdyn.rnea(fm, fd, q, v, a), pin.rnea(pm, pd, q, v, a)))
        if "aba" in worst:
            worst["aba"] = max(worst["aba"], rel_error(flexdyn.aba(fm, fd, q, v, tau), pin.aba(pm, pd, q, v, tau)))
        if "crba" in worst:
            Mp = pin.crba(pm, pd, q)
            worst["crba"] = max(worst["crba"], rel_error(flexdyn.crba(fm, fd, q), np.triu(Mp) + np.triu(Mp, 1).T))
    return worst


def rotational_inertia(model, j):
    """Rotational inertia of joint j's body about its centre of mass, from the 6x6 spatial inertia."""
    m, c = model.body_mass(j), np.asarray(model.body_com(j))
    cx = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    return model.body_inertia(j)[3:, 3:] + m * cx @ cx


def assert_repaired_inertias_consistent_and_pinocchio_agrees(pin, m, path, floating, seed, rel):
    """Every inertia of the repaired model m is positive definite and meets the triangle inequality,
    and only the inertias changed: Pinocchio given m's inertias has the same dynamics."""
    for j in range(1, m.njoints):
        lam = np.linalg.eigvalsh(rotational_inertia(m, j))
        assert lam[0] > 0, f"{m.joint_names[j - 1]}: not positive definite {lam}"
        assert lam[0] + lam[1] >= lam[2] * (1 - 1e-9), f"{m.joint_names[j - 1]}: triangle inequality {lam}"
    pm = pin_load(pin, path, floating)
    for j in range(1, m.njoints):
        pm.inertias[j] = pin.Inertia(m.body_mass(j), np.asarray(m.body_com(j)), rotational_inertia(m, j))
    for what, err in max_errors(pin, m, pm, seed=seed).items():
        assert err <= RTOL, f"{rel} repaired: {what} relative error {err:.2e}"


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
            check_singular_model(pin, path, rel, floating, pm)
            continue
        fm = load(path, floating)
        assert (fm.nq, fm.nv) == (pm.nq, pm.nv)
        assert fm.joint_names == list(pm.names)[1:]
        errors = max_errors(pin, fm, pm, seed=sum(map(ord, rel)) % 1000 + floating)
        for what, err in errors.items():
            assert err <= RTOL, f"{rel} floating={floating}: {what} relative error {err:.2e} > {RTOL:g}"


def singular_joints(model):
    """(link, joint) of each warning that the mass matrix is singular about a joint."""
    return [m.groups() for m in map(lambda w: re.search(SINGULAR_WARNING, w), model.warnings) if m]


def check_singular_model(pin, path, rel, floating, pm):
    """A model whose mass matrix is singular loads with a warning per singular joint; RNEA and CRBA agree
    with Pinocchio, ABA raises ModelError naming a singular joint where Pinocchio's returns NaN."""
    as_written, with_repair, strict_error = SINGULAR[rel]
    fm = load(path, floating)
    assert (fm.nq, fm.nv) == (pm.nq, pm.nv)
    assert fm.joint_names == list(pm.names)[1:]
    assert any(re.search(as_written, w) for w in fm.warnings), fm.warnings
    assert any(re.search(with_repair, w) for w in fm.warnings)
    # the singular joints are exactly those whose bodies Pinocchio has without mass (Romeo's hands)
    massless = [pm.names[j] for j in range(1, pm.njoints) if pm.inertias[j].mass == 0]
    assert [j for _, j in singular_joints(fm)] == massless
    assert len(massless) == (24 if rel.endswith("romeo.urdf") else 2)
    for w in fm.warnings:
        if "singular about joint" in w:
            assert re.match(re.escape(str(path)) + SINGULAR_WARNING, w) and "(aba raises ModelError; RNEA, CRBA" in w
    # RNEA and CRBA agree with Pinocchio (its mass matrix is singular too)
    errors = max_errors(pin, fm, pm, seed=sum(map(ord, rel)) % 1000 + floating, algorithms=("rnea", "crba"))
    for what, err in errors.items():
        assert err <= RTOL, f"{rel} floating={floating}: {what} relative error {err:.2e} > {RTOL:g}"
    q = flexdyn.random_configuration(fm, 7)
    v, tau = np.random.default_rng(7).uniform(-1, 1, (2, fm.nv))
    # kinematics and Jacobians agree too, down to the links of the singular joints
    fd, pd = fm.create_data(), pm.createData()
    flexdyn.forward_kinematics(fm, fd, q)
    pin.forwardKinematics(pm, pd, q)
    assert max(rel_error(fd.oMi[j], pd.oMi[j].homogeneous) for j in range(1, pm.njoints)) <= RTOL
    assert rel_error(flexdyn.compute_joint_jacobians(fm, fd, q), pin.computeJointJacobians(pm, pd, q)) <= RTOL
    pin.updateFramePlacements(pm, pd)
    for link, _ in singular_joints(fm):
        Jp = pin.getFrameJacobian(pm, pd, pm.getFrameId(link), pin.LOCAL_WORLD_ALIGNED)
        assert rel_error(flexdyn.frame_jacobian(fm, fd, q, link, "local_world_aligned"), Jp) <= RTOL, link
    M = pin.crba(pm, pm.createData(), q)
    eig = np.linalg.eigvalsh(np.triu(M) + np.triu(M, 1).T)
    assert eig[0] < 1e-12 * eig[-1], "flexdyn warns about a model whose mass matrix is regular"
    assert np.sum(eig < 1e-12 * eig[-1]) == len(massless)  # one null direction per singular joint
    # ABA: Pinocchio's divides by zero, flexdyn's names the first singular joint it meets (leaves first)
    assert np.isnan(pin.aba(pm, pm.createData(), q, v, tau)).any()
    with pytest.raises(flexdyn.ModelError, match=f"aba: the mass matrix is singular about joint '{massless[-1]}'"):
        flexdyn.aba(fm, fm.create_data(), q, v, tau)
    with pytest.raises(flexdyn.UrdfError, match=strict_error):
        flexdyn.load_urdf(path, floating_base=floating, strict=True)


@pytest.mark.parametrize("rel", sorted(SINGULAR))
@pytest.mark.parametrize("floating", [False, True])
def test_repair_regularizes_singular_joints(pin, robots, rel, floating):
    """repair="clamp" gives the body of each singular joint a 1 g solid sphere of radius 1 cm at the joint (and
    makes every inertia consistent): ABA is finite, and Pinocchio with the repaired inertias agrees."""
    path = robots / rel
    as_written = load(path, floating)
    m = load(path, floating, repair="clamp")
    singular = singular_joints(as_written)
    regularized = re.compile(r"; repaired \(clamp\): the body of joint '([^']+)' got a solid sphere of 0\.001 kg and "
                             r"radius 0\.01 m centred at the joint \(4e-08 kg m\^2 about every axis through it\), so aba "
                             r"is defined there; the dynamics change slightly$")
    assert [mt.group(1) for mt in map(regularized.search, m.warnings) if mt] == [j for _, j in singular]
    assert singular_joints(m) == singular  # each repaired warning starts as the warning as written
    assert not any("undefined there (aba raises" in w for w in m.warnings)
    for _, joint in singular:
        j = m.joint_names.index(joint) + 1
        assert m.body_mass(j) == pytest.approx(as_written.body_mass(j) + 1e-3, abs=1e-15)
    d = m.create_data()
    for k in range(N_STATES):
        q = flexdyn.random_configuration(m, 11 + k)
        v, tau = np.random.default_rng(k).uniform(-1, 1, (2, m.nv))
        assert np.isfinite(flexdyn.aba(m, d, q, v, tau)).all()
    assert_repaired_inertias_consistent_and_pinocchio_agrees(pin, m, path, floating, 5 + floating, rel)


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
    assert_repaired_inertias_consistent_and_pinocchio_agrees(pin, m, path, True, 3, rel)


def test_repair_names_are_checked(robots):
    path = robots / "anymal_b_simple_description/robots/anymal.urdf"
    with pytest.raises(flexdyn.ArgumentError, match=r"unknown inertia repair 'fix' \(choices: 'none', 'clamp'\)"):
        flexdyn.load_urdf(path, repair="fix")
    with pytest.raises(flexdyn.ArgumentError, match="repair must be None or a string"):
        flexdyn.load_urdf(path, repair=1)
    with pytest.warns(UserWarning, match="kept as written"):
        flexdyn.load_urdf(path, repair="none")
