"""The contact API from Python: building contacts, modes as lists or dicts, results, and the
refusals (missing frame, negative mu, restitution outside [0, 1], bad modes)."""
import numpy as np
import pytest

import flexdyn

BOX_URDF = """<robot name="box"><link name="box"><inertial><mass value="2.0"/>
<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/></inertial></link></robot>"""


@pytest.fixture()
def box():
    cm = flexdyn.ContactModel(flexdyn.load_urdf_string(BOX_URDF, floating_base=True))
    for i, (x, y) in enumerate([(-0.1, -0.05), (0.1, -0.05), (-0.1, 0.05), (0.1, 0.05)]):
        cm.add_contact(f"c{i}", "box", point=[x, y, -0.02], friction=0.8)
    return cm


def standing(cm):
    q = flexdyn.neutral(cm.robot)
    q[2] = 0.02
    return q


def test_a_standing_box_is_held_by_its_corners(box):
    d = box.create_data()
    q = standing(box)
    np.testing.assert_allclose(flexdyn.contact_gaps(box, d, q), 0, atol=1e-15)
    a = flexdyn.contact_forward_dynamics(box, d, q, np.zeros(6), np.zeros(6), ["stick"] * 4)
    np.testing.assert_allclose(a, 0, atol=1e-12)
    np.testing.assert_allclose(d.normal_force, 2.0 * 9.81 / 4, rtol=1e-12)
    assert d.rank == 6 and d.lambda_.shape == (12,)
    # a dict names the contacts that touch; the others are open: two diagonal corners hold it too
    a = flexdyn.contact_forward_dynamics(box, d, q, np.zeros(6), np.zeros(6), {"c0": "stick", "c3": "stick"})
    assert d.lambda_.shape == (6,)
    np.testing.assert_allclose(d.normal_force[[1, 2]], 0)
    np.testing.assert_allclose(d.normal_force.sum(), 2.0 * 9.81, rtol=1e-12)
    # no contact: free fall
    a = flexdyn.contact_forward_dynamics(box, d, q, np.zeros(6), np.zeros(6), {})
    np.testing.assert_allclose(a[:3], [0, 0, -9.81], atol=1e-12)


def test_a_landing_box_stops_on_its_corners(box):
    d = box.create_data()
    v = np.zeros(6)
    v[2] = -1.0
    vp = flexdyn.contact_impulse(box, d, standing(box), v, ["stick"] * 4)
    np.testing.assert_allclose(vp, 0, atol=1e-12)
    np.testing.assert_allclose(d.normal_force.sum(), 2.0, rtol=1e-12)  # m |v-|


def test_contact_description(box):
    c = box.contact("c1")
    assert c["type"] == "point" and c["frame"] == "box" and c["friction"] == 0.8
    np.testing.assert_allclose(c["basis"], np.eye(3))
    assert box.names == ["c0", "c1", "c2", "c3"] and box.contact_id("c2") == 2
    assert box.rows(["stick", "slide", "open", "stick"]) == 7
    assert "contacts=4" in repr(box)


@pytest.mark.parametrize("kwargs, message", [
    (dict(frame="nowhere"), "no frame"),
    (dict(friction=-0.5), "mu"),
    (dict(restitution=1.5), "restitution"),
    (dict(normal=[0, 0, 0]), "normal"),
    (dict(type="patch"), "unknown contact type"),
])
def test_bad_contacts_are_refused_by_name(box, kwargs, message):
    args = dict(name="foot", frame="box")
    args.update(kwargs)
    with pytest.raises(flexdyn.ArgumentError, match=message) as e:
        box.add_contact(**args)
    assert "foot" in str(e.value)


@pytest.mark.parametrize("modes, message", [
    (["stick"] * 3, "4 contacts"),
    (["stick", "stick", "stick", "hover"], "unknown contact mode 'hover'"),
    ({"c9": "stick"}, "no contact named 'c9'"),
    ("stick", "list of mode names"),
])
def test_bad_modes_are_refused(box, modes, message):
    d = box.create_data()
    with pytest.raises(flexdyn.ArgumentError, match=message):
        flexdyn.contact_forward_dynamics(box, d, standing(box), np.zeros(6), np.zeros(6), modes)


def turntable_and_box():
    """A turntable (revolute 'turn' about z, frame 'table') and a free box (frame 'box')."""
    m = flexdyn.Model()
    turn = m.add_joint(0, "revolute", [0, 0, 1], name="turn")
    m.append_body(turn, 5.0, [0, 0, -0.05], 0.3 * np.eye(3))
    m.add_frame("table", turn)
    box = m.add_joint(0, "free_flyer", name="base")
    m.append_body(box, 1.5, [0, 0, 0], 0.01 * np.eye(3))
    m.add_frame("box", box)
    return m


def test_a_box_on_a_turntable_touches_a_link_not_the_world():
    cm = flexdyn.ContactModel(turntable_and_box())
    for i, (x, y) in enumerate([(-0.05, -0.05), (-0.05, 0.05), (0.05, -0.05), (0.05, 0.05)]):
        cm.add_contact(f"c{i}", "box", point=[x, y, -0.05], surface="table", friction=0.8)
    assert cm.contact("c0")["surface"] == "table"
    r, w = 0.6, 2.5
    q = np.array([0.0, r, 0, 0.05, 0, 0, 0, 1])
    v = np.array([w, 0, w * r, 0, 0, 0, w])  # carried round with the table
    d = cm.create_data()
    flexdyn.contact_gaps(cm, d, q, v)
    assert np.abs(d.velocity).max() < 1e-12  # at rest relative to the table, though moving in the world
    a = flexdyn.contact_forward_dynamics(cm, d, q, v, np.zeros(7), ["stick"] * 4)
    assert np.abs(a).max() < 1e-9
    assert d.tangential_force[:, 0].sum() == pytest.approx(-1.5 * w * w * r, rel=1e-10)  # centripetal
    with pytest.raises(flexdyn.ArgumentError, match="on the contact's own link"):
        cm.add_contact("bad", "box", surface="box")


def test_a_pd_controller_drives_a_contact_models_joints():
    cm = flexdyn.ContactModel(turntable_and_box())
    cm.add_contact("c", "box", point=[0, 0, -0.05], surface="table")
    pd = flexdyn.PDController(cm, flexdyn.PointToPointTrajectory([0.0], [0.3], 0.5))
    assert np.allclose(pd.kp, 0.0)  # gains are the user's to set on a rigid robot
    pd.kp, pd.kv = np.array([10.0]), np.array([1.0])
    q0 = np.array([0.0, 0.0, 0.0, 0.05, 0, 0, 0, 1])
    t = np.linspace(0, 1.0, 11)
    res = flexdyn.simulate(cm, q0, np.zeros(7), t, pd, method="cvode", rtol=1e-9, atol=1e-11)
    qd = np.array([flexdyn.PointToPointTrajectory([0.0], [0.3], 0.5)(ti)[0][0] for ti in t])
    assert res.u[:, 0] == pytest.approx(10.0 * (qd - res.q[:, 0]) - 1.0 * res.v[:, 0], abs=1e-12)
    assert np.all(res.u[:, 1:] == 0)  # the free flyer is not driven
    assert res.q[-1, 0] > 0.1  # the table turned (the box riding on it)
    with pytest.raises(flexdyn.ArgumentError, match="gravity_compensation"):
        flexdyn.PDController(cm, flexdyn.PointToPointTrajectory([0.0], [0.3], 0.5), gravity_compensation=True)
