"""simulate() from Python on the exact compliant model of real robots (example-robot-data): Panda
with its arm compliant and its fingers rigid, and Talos on a floating base, checked against
conservation laws; the PD controller made for the compliant model holds Panda."""
import numpy as np
import pytest

import flexdyn


def compliant_revolute_joints(rigid, k_axial, damping):
    """Every revolute joint compliant (gear drive), the others (fingers, the floating base) rigid."""
    spec = {}
    for name, kind, axis in zip(rigid.joint_names, rigid.joint_types, rigid.joint_axes):
        if kind not in ("revolute", "revolute_unbounded"):
            continue
        p = flexdyn.CompliantJointParams.isotropic(1e6, damping, 5e4, damping)
        a = np.asarray(axis)
        p.K_r = p.K_r + (k_axial - 5e4) * np.outer(a, a)
        p.rotor_inertia = 1e-4 * np.eye(3)
        p.gear_ratio = 50.0
        p.kp, p.kv = 0.2, 0.02
        spec[name] = p
    return flexdyn.CompliantModel(rigid, spec)


def test_panda_with_rigid_fingers_keeps_its_energy_and_is_held_by_pd(robots):
    panda = flexdyn.load_urdf(robots / "panda_description/urdf/panda.urdf")
    assert [t for t in panda.joint_types].count("prismatic") == 2  # the fingers stay rigid
    cm = compliant_revolute_joints(panda, 2e4, 0.0)
    assert len(cm.compliant_joints) == 7
    q_rigid = flexdyn.neutral(panda)
    q_rigid[:7] = [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8]
    q0, v0 = cm.undeformed_configuration(q_rigid), np.zeros(cm.nv)
    t = np.linspace(0.0, 0.02, 11)
    r = flexdyn.simulate(cm, q0, v0, t, rtol=1e-10, atol=1e-12)  # motors off: the springs ring
    assert r.q.shape == (11, cm.nq) and r.v.shape == (11, cm.nv) and r.u.shape == (11, cm.nu)
    cd = cm.create_data()
    u0 = np.zeros(cm.nu)
    E = [flexdyn.compliant_energy(cm, cd, r.q[k], r.v[k], u0) for k in range(len(t))]
    kinetic = max(e["kinetic"] for e in E)
    drift = max(abs(e["total"] - E[0]["total"]) for e in E)
    assert kinetic > 1e-3 and drift < 1e-6 * kinetic
    # a PD law with gravity feed-forward, made for this model, holds the arm near its target
    damped = compliant_revolute_joints(panda, 2e4, 2.0)
    hold = flexdyn.PointToPointTrajectory(q_rigid[:9], q_rigid[:9], 1.0)
    pd = flexdyn.PDController(damped, hold, gravity_compensation=True)
    assert len(pd.motors) == 9
    held = flexdyn.simulate(damped, damped.undeformed_configuration(q_rigid), v0, [0.0, 0.1, 0.2], pd,
                            rtol=1e-8, atol=1e-10)
    rotor = [damped.augmented.idx_q[damped.rotor_joint[damped.rigid.joint_id(n)] - 1] for n in damped.compliant_joints]
    motor_angles = held.q[-1, rotor] / 50.0
    assert np.abs(motor_angles - q_rigid[:7]).max() < 0.05
    with pytest.raises(flexdyn.ArgumentError, match="another model"):
        flexdyn.simulate(damped, q0, v0, t, flexdyn.PDController(cm, hold))


def test_talos_on_a_floating_base_keeps_its_energy_and_moves_its_base(robots):
    talos = flexdyn.load_urdf(robots / "talos_data/robots/talos_reduced.urdf", floating_base=True)
    talos.gravity = [0.0, 0.0, 0.0]
    cm = compliant_revolute_joints(talos, 5e3, 0.0)
    q_rigid = flexdyn.random_configuration(talos, seed=7)
    v_rigid = np.zeros(talos.nv)
    v_rigid[:6] = [0.3, -0.2, 0.1, 0.5, -0.4, 0.2]
    v_rigid[6:] = 0.5 * np.sin(np.arange(6, talos.nv))
    q0, v0 = cm.undeformed_configuration(q_rigid), cm.undeformed_velocity(q_rigid, v_rigid)
    t = np.linspace(0.0, 0.01, 6)
    r = flexdyn.simulate(cm, q0, v0, t, options=flexdyn.SimulationOptions(rtol=1e-10, atol=1e-12))
    cd = cm.create_data()
    u0 = np.zeros(cm.nu)
    E = [flexdyn.compliant_energy(cm, cd, r.q[k], r.v[k], u0) for k in range(len(t))]
    assert max(e["elastic"] for e in E) > 1e-6  # the joints deform
    assert max(abs(e["total"] - E[0]["total"]) for e in E) < 1e-6 * E[0]["total"]
    assert np.linalg.norm(r.q[-1, :3] - r.q[0, :3]) > 1e-3  # the floating base moved
    assert r.stats.steps > 0 and r.events == []
