"""simulate() of a ContactModel from Python: the event log (touchdowns with the velocities around
the impact, lift-offs, their causes), the contact forces and modes in the result, controllers as
callables, the walkers module's models; and the refusals."""
import numpy as np
import pytest

import flexdyn
from flexdyn import walkers

BALL = """<robot name="ball"><link name="ball"><inertial><mass value="0.5"/>
<inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link></robot>"""


def ball(restitution=0.8, friction=0.0):
    cm = flexdyn.ContactModel(flexdyn.load_urdf_string(BALL, floating_base=True))
    cm.add_contact("bottom", "ball", point=[0, 0, -0.1], friction=friction, restitution=restitution)
    return cm


def drop(cm, height):
    q0 = flexdyn.neutral(cm.robot)
    q0[2] = 0.1 + height
    return q0, np.zeros(6)


def test_a_ball_bounces_to_the_closed_form_apex_heights():
    cm, e, h = ball(0.8), 0.8, 0.5
    q0, v0 = drop(cm, h)
    t = np.linspace(0, 2.5, 25001)
    res = flexdyn.simulate(cm, q0, v0, t, method="erk", rtol=1e-11, atol=1e-12)
    kinds = [ev.kind for ev in res.events[:4]]
    assert kinds == ["touchdown", "lift_off", "touchdown", "lift_off"]
    assert res.events[0].contact_name == "bottom" and res.events[0].contact_index == 0
    assert "gap closed" in res.events[0].cause and "bounces off" in res.events[1].cause
    td = res.events[0]
    np.testing.assert_allclose(-td.v_before[2], np.sqrt(2 * 9.81 * h), rtol=1e-9)
    np.testing.assert_allclose(td.v_after[2], e * np.sqrt(2 * 9.81 * h), rtol=1e-9)
    np.testing.assert_allclose(td.normal_impulse, 0.5 * (1 + e) * np.sqrt(2 * 9.81 * h), rtol=1e-9)
    # apex k between landings k and k+1: h e^(2k)
    landings = [ev.t for ev in res.events if ev.kind == "touchdown"]
    for k in range(1, 4):
        sel = (t > landings[k - 1]) & (t < landings[k])
        np.testing.assert_allclose(res.q[sel, 2].max() - 0.1, h * e ** (2 * k), rtol=1e-4)
    # while flying, no force; the modes and forces have one column per contact
    assert res.contact_mode.shape == (len(t), 1) and res.normal_force.shape == (len(t), 1)
    assert res.tangential_force.shape == (len(t), 2)
    assert np.all(res.normal_force[res.contact_mode[:, 0] == 0] == 0)


def test_a_callable_controller_pushes_a_sled_along():
    # a sled: the contact point at the centre of mass, on the plane z = 0.1 (friction makes no moment)
    cm = flexdyn.ContactModel(flexdyn.load_urdf_string(BALL, floating_base=True))
    cm.add_contact("runner", "ball", friction=0.5, offset=0.1)
    q0, v0 = drop(cm, 0.0)
    # 1 N along x, below mu m g = 2.45 N: it sticks; 4 N: it slides at (4 - 2.45) / 0.5 m/s^2
    for force, accel in [(1.0, 0.0), (4.0, (4.0 - 0.5 * 0.5 * 9.81) / 0.5)]:
        def controller(t, q, v, f=force):
            u = np.zeros(6)
            u[0] = f
            return u

        res = flexdyn.simulate(cm, q0, v0, np.linspace(0, 1, 11), controller, method="erk", rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(res.q[-1, 0], 0.5 * accel, atol=1e-9)
        np.testing.assert_allclose(res.u[:, 0], force)
        np.testing.assert_allclose(res.normal_force[-1, 0], 0.5 * 9.81, rtol=1e-9)
        assert res.contact_mode[-1, 0] == (1 if accel == 0 else 2)
        assert [e.kind for e in res.events] == ([] if accel == 0 else ["slip"])


def test_walker_models_and_their_refusals():
    w = walkers.rimless_wheel(spokes=6, slope=0.1)
    assert w.model.ncontacts == 6 and w.model.nv == 3
    q0, v0 = walkers.rimless_wheel_state(w, 1.0)
    d = w.model.create_data()
    gaps = flexdyn.contact_gaps(w.model, d, q0, v0)
    assert abs(gaps[0]) < 1e-14 and abs(gaps[5]) < 1e-14 and np.all(gaps[1:5] > 0.1)
    assert d.velocity[0] @ d.velocity[0] < 1e-24   # the stance foot is at rest
    assert d.velocity[5, 2] > 0                    # the trailing foot leaves the ground
    with pytest.raises(flexdyn.ArgumentError, match="spokes"):
        walkers.rimless_wheel(spokes=2)
    with pytest.raises(flexdyn.ArgumentError, match="mass"):
        walkers.rimless_wheel(mass=-1)


def test_simulation_refusals():
    cm = ball()
    q0, v0 = drop(cm, -0.01)
    with pytest.raises(flexdyn.ArgumentError, match="'bottom'.*inside its plane"):
        flexdyn.simulate(cm, q0, v0, [0, 0.1])
    q0, v0 = drop(cm, 0.1)
    with pytest.raises(flexdyn.ArgumentError, match="contact_rest_speed"):
        flexdyn.simulate(cm, q0, v0, [0, 0.1], contact_rest_speed=-1.0)
    with pytest.raises(flexdyn.ArgumentError, match="cvode, erk, dirk, rk4 or auto"):
        flexdyn.simulate(cm, q0, v0, [0, 0.1], method="newmark")


def test_compliant_contact_from_python():
    """The same sled on compliant contact: Hunt-Crossley springs, no events; the static penetration
    (m g / k)^(2/3) and the creep of a regularised friction below the sliding force."""
    cm = flexdyn.ContactModel(flexdyn.load_urdf_string(BALL, floating_base=True))
    cm.add_contact("runner", "ball", friction=0.5, offset=0.1, stiffness=1e5, dissipation=10.0, stiction_speed=1e-4)
    c = cm.contact("runner")
    assert (c["stiffness"], c["dissipation"], c["stiction_speed"]) == (1e5, 10.0, 1e-4)
    q0, v0 = drop(cm, 0.0)
    res = flexdyn.simulate(cm, q0, v0, np.linspace(0, 1, 11), method="cvode", rtol=1e-9, atol=1e-12,
                           contact_model="compliant")
    assert not res.events
    np.testing.assert_allclose(0.1 - res.q[-1, 2], (0.5 * 9.81 / 1e5) ** (2 / 3), rtol=1e-5)
    np.testing.assert_allclose(res.normal_force[-1, 0], 0.5 * 9.81, rtol=1e-6)
    d = cm.create_data()
    a = flexdyn.compliant_contact_dynamics(cm, d, res.q[-1], res.v[-1], np.zeros(6))
    np.testing.assert_allclose(a, 0, atol=1e-4)
    with pytest.raises(flexdyn.ArgumentError, match="'rigid' or 'compliant'"):
        flexdyn.simulate(cm, q0, v0, [0, 0.1], contact_model="soft")
    with pytest.raises(flexdyn.ArgumentError, match="stiffness"):
        cm.add_contact("bad", "ball", stiffness=-1.0)
