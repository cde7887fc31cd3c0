"""Contact on a robot with compliant joints (flexdyn.ContactModel(CompliantModel)) on the landing leg of
flexdyn.walkers.compliant_leg: the impact against the closed form of the shank alone, the energy of an
undamped leg through its stance, the approach to the rigid leg as the joints stiffen, and the refusals."""
import numpy as np
import pytest

import flexdyn
from flexdyn import walkers
from flexdyn.experiments.compliant_landing import shank_inverse_inertia

POSTURE = (-0.5, 1.0)


def drop(leg, w, t, drop=0.1, **opts):
    q0, v0 = leg.rigid_state(POSTURE, drop) if w is leg.rigid else leg.compliant_state(POSTURE, drop)
    return flexdyn.simulate(w, q0, v0, t, leg.controller(w, POSTURE), method="cvode",
                            rtol=opts.get("rtol", 1e-9), atol=opts.get("atol", 1e-11))


def test_a_joint_spring_carries_no_impulse_the_shank_lands_alone():
    leg = walkers.compliant_leg()
    t = np.linspace(0, 0.2, 201)
    res = drop(leg, leg.model, t)
    land = res.events[0]
    assert land.kind == "touchdown"
    v_fall = np.sqrt(2 * 9.81 * 0.1)
    assert land.t == pytest.approx(np.sqrt(2 * 0.1 / 9.81), rel=1e-7)  # free fall, the leg undeformed
    # the plastic impact of one free rigid body at a point: Lambda = -K^-1 v, K = 1/m - [r]x I^-1 [r]x
    q_rigid = np.array([land.q[0], *leg.joint_angles(leg.model, land.q)[0]])
    K = shank_inverse_inertia(leg, q_rigid)
    d = leg.model.create_data()
    flexdyn.contact_gaps(leg.model, d, land.q, land.v_before)
    v_foot = leg.model.contact("foot")["basis"] @ d.velocity[0]  # world axes
    assert v_foot == pytest.approx([0, 0, -v_fall], abs=1e-6)
    impulse = -np.linalg.solve(K, v_foot)
    assert land.normal_impulse == pytest.approx(impulse[2], rel=1e-10)
    # the trunk and thigh keep their velocities: the slider's velocity is unchanged
    assert land.v_after[0] == pytest.approx(land.v_before[0], abs=1e-12)
    # the rigid leg stops as a whole: a larger impulse (joints' velocities jump)
    rig = drop(leg, leg.rigid, t)
    assert rig.events[0].normal_impulse > 2 * land.normal_impulse


def test_an_undamped_compliant_leg_keeps_its_energy_in_flight_and_while_its_foot_sticks():
    leg = walkers.compliant_leg(gear_damping_ratio=0.0, bearing_damping_ratio=0.0, pd_damping=0.0, friction=5.0)
    cm = leg.model.compliance
    q0, v0 = leg.compliant_state(POSTURE, 0.1)
    t_land = np.sqrt(2 * 0.1 / 9.81)
    # the flight, then the first 7 ms of the stance (undamped, the leg soon bounces and slips)
    t = np.concatenate([np.linspace(0.0, t_land - 1e-4, 50), np.linspace(t_land + 1e-4, t_land + 0.007, 70)])
    res = flexdyn.simulate(leg.model, q0, v0, t, leg.controller(leg.model, POSTURE), method="cvode",
                           rtol=1e-11, atol=1e-13)
    assert [e.kind for e in res.events] == ["touchdown"]  # sticking: the ground does no work
    cd = flexdyn.CompliantData(cm)

    def energy(q, v, u):  # the robot's, and the PD's spring K (q_d - q_m)^2 / 2
        qm = leg.motor_angles(leg.model, q)[0]
        return (flexdyn.compliant_energy(cm, cd, q, v, u)["total"] +
                0.5 * leg.pd_stiffness * np.sum((np.asarray(POSTURE) - qm) ** 2))
    E = np.array([energy(q, v, u) for q, v, u in zip(res.q, res.v, res.u)])
    flight, stance = E[:50], E[50:]
    assert np.ptp(flight) < 1e-8 * np.abs(E).max()
    assert np.ptp(stance) < 1e-7 * np.abs(E).max()
    # the impact took the shank's kinetic energy, the closed form's: E(before) - E(after)
    land = res.events[0]
    q_rigid = np.array([land.q[0], *leg.joint_angles(leg.model, land.q)[0]])
    K = shank_inverse_inertia(leg, q_rigid)
    v = np.array([0.0, 0.0, -np.sqrt(2 * 9.81 * 0.1)])
    assert flight[-1] - stance[0] == pytest.approx(0.5 * v @ np.linalg.solve(K, v), rel=1e-6)


def test_stiffer_joints_land_closer_to_the_rigid_leg():
    t = np.linspace(0, 0.5, 501)
    rigid = walkers.compliant_leg()
    z_rigid = np.asarray(drop(rigid, rigid.rigid, t).q)[:, 0]
    diffs = []
    for s in (0.2, 1.0, 5.0):
        leg = walkers.compliant_leg(gear_stiffness=5000.0 * s, bearing_stiffness=1e6 * s, tilt_stiffness=1e4 * s)
        res = drop(leg, leg.model, t, rtol=1e-8, atol=1e-10)
        diffs.append(np.abs(np.asarray(res.q)[:, 0] - z_rigid).max())
        # it ends standing, the ground carrying the weight (the softest leg still sways a little)
        assert res.contact_mode[-1, 0] != 0
        assert res.normal_force[-1, 0] == pytest.approx(leg.total_mass * 9.81, rel=0.05)
    assert diffs[0] > 2 * diffs[1] > 4 * diffs[2]
    assert diffs[2] < 1e-3


def test_compliant_contact_models_are_refused_where_they_do_not_apply_and_inputs_are_sized():
    leg = walkers.compliant_leg()
    m = leg.model
    assert m.nu == 3 and m.nv == 15 and m.compliance is not None and leg.rigid.compliance is None
    q0, v0 = leg.compliant_state(POSTURE, 0.1)
    t = np.linspace(0, 0.01, 3)
    with pytest.raises(flexdyn.ArgumentError, match="u returned by the controller has size 15, expected 3"):
        flexdyn.simulate(m, q0, v0, t, lambda t, q, v: np.zeros(m.nv))
    with pytest.raises(flexdyn.ArgumentError, match="made for another model"):
        flexdyn.simulate(m, q0, v0, t, flexdyn.PDController(
            flexdyn.CompliantModel(leg.rigid.robot, {}), flexdyn.PointToPointTrajectory([0.0] * 3, [0.0] * 3, 1.0)))
    with pytest.raises(flexdyn.ArgumentError, match="compliant joints"):
        flexdyn.OutputFollowingController(m, np.eye(m.nv)[:, :1], [], kp=np.ones(1), kd=np.ones(1))
    with pytest.raises(flexdyn.ArgumentError, match="no frame .* named 'toe'"):
        m.add_contact("toe", "toe", point=[0, 0, 0], normal=[0, 0, 1])
    with pytest.raises(flexdyn.ArgumentError, match="gear_stiffness must be positive"):
        walkers.compliant_leg(gear_stiffness=0.0)
    d = m.create_data()
    tau = flexdyn.contact_joint_forces(m, d, q0, v0, np.zeros(3))
    assert np.allclose(tau, 0.0, atol=1e-9)  # undeformed, at rest: no spring force
