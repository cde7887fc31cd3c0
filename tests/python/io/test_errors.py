"""Bad input from Python raises a Python exception that names the problem, never a crash or NaN."""
import math

import numpy as np
import pytest

import flexdyn
from conftest import MODELS

GOOD_INERTIA = 'ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"'


def robot(body):
    return f'<?xml version="1.0"?>\n<robot name="r">\n<link name="base"/>\n{body}\n</robot>\n'


def joint(name, kind, child, axis="0 0 1"):
    return (f'<joint name="{name}" type="{kind}"><parent link="base"/><child link="{child}"/>'
            f'<axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n')


def link(name, mass, inertia=GOOD_INERTIA):
    return f'<link name="{name}"><inertial><mass value="{mass}"/><inertia {inertia}/></inertial></link>\n'


@pytest.fixture
def arm():
    m = flexdyn.load_urdf(str(MODELS / "planar_2r.urdf"))
    return m, m.create_data()


def test_missing_file():
    with pytest.raises(flexdyn.UrdfError, match=r"/nope/robot.urdf.*cannot open"):
        flexdyn.load_urdf("/nope/robot.urdf")


def test_malformed_xml_names_file_and_line(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text('<?xml version="1.0"?>\n<robot name="x">\n  <link name="a"\n</robot>\n')
    with pytest.raises(flexdyn.UrdfError, match=r"bad\.urdf:\d+:\d+: malformed XML"):
        flexdyn.load_urdf(str(p))


@pytest.mark.parametrize("xml,pattern", [
    (robot(joint("weird", "helical", "l1") + link("l1", 1)), r"t\.urdf.*weird"),
    (robot(joint("j1", "revolute", "l1") + link("l1", -1)), r"link 'l1'.*negative mass"),
    (robot(joint("p", "planar", "l1", axis="0 0 0") + link("l1", 1)), r"joint 'p'.*axis"),
    (robot(joint("z", "revolute", "l1", axis="0 0 0") + link("l1", 1)), r"joint 'z'.*axis"),
])
def test_bad_urdf_raises_named_error(xml, pattern):
    with pytest.raises(flexdyn.UrdfError, match=pattern):
        flexdyn.load_urdf_string(xml, source_name="t.urdf")
    assert issubclass(flexdyn.UrdfError, flexdyn.Error)


@pytest.mark.parametrize("xml,pattern", [
    # a moving link without <inertial>: the mass matrix is singular about its joint
    (robot(joint("j1", "revolute", "l1") + '<link name="l1"/>'), r"t\.urdf:5: link 'l1'.*no <inertial>.*joint 'j1'"),
    # a rotational inertia that is not positive semi-definite
    (robot(joint("j1", "revolute", "l1") + link("l1", 1, GOOD_INERTIA.replace('ixy="0"', 'ixy="0.5"'))),
     r"link 'l1'.*positive (semi-)?definite"),
])
def test_unphysical_links_are_warnings_naming_them_and_strict_refuses_them(xml, pattern):
    with pytest.warns(UserWarning, match=pattern):
        m = flexdyn.load_urdf_string(xml, source_name="t.urdf")
    assert any("link 'l1'" in w for w in m.warnings)
    with pytest.raises(flexdyn.UrdfError, match=pattern):
        flexdyn.load_urdf_string(xml, source_name="t.urdf", strict=True)


def test_inconsistent_inertia_is_a_warning_and_strict_refuses_it():
    # a violated triangle inequality is a warning (the algorithms handle it), an error when strict
    xml = robot(joint("j1", "revolute", "l1") + link("l1", 1, GOOD_INERTIA.replace('izz="0.1"', 'izz="0.5"')))
    pattern = r"t\.urdf:5: link 'l1'.*triangle inequality"
    with pytest.warns(UserWarning, match=pattern):
        m = flexdyn.load_urdf_string(xml, source_name="t.urdf")
    assert len(m.warnings) == 1
    with pytest.raises(flexdyn.UrdfError, match=pattern):
        flexdyn.load_urdf_string(xml, source_name="t.urdf", strict=True)


def test_wrong_sizes_and_nan_are_value_errors(arm):
    m, d = arm
    z = np.zeros(2)
    with pytest.raises(ValueError, match="rnea: q has size 3, expected 2"):
        flexdyn.rnea(m, d, np.zeros(3), z, z)
    with pytest.raises(ValueError, match=r"aba: tau has size 1"):
        flexdyn.aba(m, d, z, z, np.zeros(1))
    with pytest.raises(ValueError, match=r"v\[1\].*not finite"):
        flexdyn.rnea(m, d, z, np.array([0.0, math.nan]), z)
    with pytest.raises(ValueError, match=r"rnea: fext must have shape \(3, 6\), got \(2, 6\)"):
        flexdyn.rnea(m, d, z, z, z, np.zeros((2, 6)))
    with pytest.raises(ValueError, match="reference must be"):
        flexdyn.frame_jacobian(m, d, z, "tool", "globe")
    other = flexdyn.load_urdf_string(robot(joint("j1", "revolute", "l1") + link("l1", 1)))
    with pytest.raises(ValueError, match="data was not created for this model"):
        flexdyn.rnea(m, other.create_data(), z, z, z)


def test_unknown_names_are_model_errors(arm):
    m, d = arm
    with pytest.raises(flexdyn.ArgumentError, match="no frame named 'nose'"):
        flexdyn.frame_jacobian(m, d, np.zeros(2), "nose")
    with pytest.raises(flexdyn.ArgumentError, match="no joint named 'knee'"):
        m.joint_id("knee")
    with pytest.raises(ValueError, match="frame index 99 out of range"):
        flexdyn.frame_placement(m, d, 99)


def test_programmatic_model_errors():
    m = flexdyn.Model()
    with pytest.raises(ValueError, match="unknown joint type 'ball'"):
        m.add_joint(0, "ball", name="j")
    with pytest.raises(flexdyn.ModelError, match="parent index 5 does not exist"):
        m.add_joint(5, "revolute", name="j")
    j = m.add_joint(0, "revolute", name="j")
    with pytest.raises(flexdyn.ModelError, match="already exists"):
        m.add_joint(0, "revolute", name="j")
    with pytest.raises(flexdyn.ModelError, match="mass must be finite and >= 0"):
        m.append_body(j, -1.0, np.zeros(3), np.eye(3))
    with pytest.raises(flexdyn.ModelError, match="triangle inequality"):
        m.append_body(j, 1.0, np.zeros(3), np.diag([0.1, 0.1, 0.5]))
    with pytest.raises(ValueError, match="not a rotation"):
        m.add_joint(0, "revolute", placement=2 * np.eye(4), name="k")
    d = m.create_data()
    with pytest.raises(flexdyn.ModelError, match="joint 'j'"):  # massless: singular, named
        flexdyn.aba(m, d, np.zeros(1), np.zeros(1), np.zeros(1))


def test_array_arguments_are_checked(arm):
    m, d = arm
    z = np.zeros(2)
    for bad, pattern in [(np.zeros((1, 2)), r"1-D array, got shape \(1, 2\)"), (np.zeros((2, 1)), "1-D array"),
                         (np.array([1j, 2]), "real numbers"), (None, "is None"), ("ab", "real numbers")]:
        with pytest.raises(flexdyn.ArgumentError, match=pattern):
            flexdyn.rnea(m, d, bad, z, z)
    for frame in [2 ** 40, -1]:
        with pytest.raises(flexdyn.ArgumentError, match="out of range"):
            flexdyn.frame_placement(m, d, frame)
    with pytest.raises(flexdyn.ArgumentError, match="frame name .str. or index .int."):
        flexdyn.frame_placement(m, d, 1.5)
    with pytest.raises(flexdyn.ArgumentError, match="needs a velocity"):
        flexdyn.forward_kinematics(m, d, z, None, z)
    with pytest.raises(flexdyn.ArgumentError, match="seed must be an int"):
        flexdyn.random_configuration(m, -1)
    with pytest.raises(flexdyn.ArgumentError, match="fext"):
        flexdyn.rnea(m, d, z, z, z, np.full((3, 6), np.nan))


def test_model_attributes_are_checked(arm):
    m, d = arm
    with pytest.raises(flexdyn.ArgumentError, match="lower_position_limit has size 0, expected 2"):
        m.lower_position_limit = np.zeros(0)
    with pytest.raises(flexdyn.ArgumentError, match="finite"):
        m.gravity = [np.nan, 0, 0]
    mm = flexdyn.Model()
    with pytest.raises(flexdyn.ArgumentError, match="non-finite"):
        mm.add_joint(0, "revolute", placement=np.full((4, 4), np.nan), name="j")
    j = mm.add_joint(0, "revolute", name="j")
    with pytest.raises(flexdyn.ModelError, match="non-finite"):
        mm.append_body(j, 1.0, [np.nan, 0, 0], np.eye(3))


def test_unit_quaternions_are_required(pin, robots):
    m = flexdyn.load_urdf(robots / "solo_description/robots/solo12.urdf", floating_base=True)
    d = m.create_data()
    q = flexdyn.neutral(m)
    q[3:7] = [0, 0, 0, 2.0]
    with pytest.raises(flexdyn.ArgumentError, match="quaternion of joint 'root_joint' has norm 2"):
        flexdyn.rnea(m, d, q, np.zeros(m.nv), np.zeros(m.nv))
    q = flexdyn.normalize(m, q)
    flexdyn.rnea(m, d, q, np.zeros(m.nv), np.zeros(m.nv))


def test_loader_accepts_paths_and_rejects_directories(tmp_path):
    assert flexdyn.load_urdf(MODELS / "planar_2r.urdf").nv == 2
    with pytest.raises(flexdyn.UrdfError, match="is a directory"):
        flexdyn.load_urdf(tmp_path)


# a link name with a byte that is not UTF-8 (0xff): refused by the loader, which quotes the value in
# its error message, and that message (not UTF-8 either) is still a UrdfError
BAD_BYTE_LINK = b"l\xff1"


def _bad_byte_urdf(kind):
    """URDF bytes whose error names the link BAD_BYTE_LINK: a negative mass or a joint to a missing link."""
    xml = robot(joint("j1", "revolute", "LINK") + (link("LINK", -1) if kind == "negative_mass" else link("other", 1)))
    return xml.encode().replace(b"LINK", BAD_BYTE_LINK)


@pytest.mark.parametrize("kind", ["negative_mass", "missing_child"])
@pytest.mark.parametrize("loader", ["load_urdf", "load_urdf_string", "load_compliant_urdf", "load_compliant_urdf_string",
                                    "load_closed_link_urdf", "load_closed_link_urdf_string"])
def test_a_non_utf8_byte_in_an_error_message_is_still_a_urdf_error(tmp_path, loader, kind):
    xml = _bad_byte_urdf(kind)
    if loader.endswith("_string"):
        call = lambda: getattr(flexdyn, loader)(xml, source_name="t.urdf")  # noqa: E731  (bytes are accepted)
        source = "t.urdf"
    else:
        p = tmp_path / "bad_byte.urdf"
        p.write_bytes(xml)
        call = lambda: getattr(flexdyn, loader)(p)  # noqa: E731
        source = "bad_byte.urdf"
    with pytest.raises(flexdyn.UrdfError) as err:
        call()
    message = str(err.value)
    # the first attribute in document order that is not UTF-8: the joint's <child link=...> (line 4)
    assert f"{source}:4: attribute 'link' of <child> " in message, message
    # the byte is replaced (a backslash escape), the text around it is kept
    assert '"l\\xff1" is not valid UTF-8 (byte 0xff at offset 1 of it)' in message, message
