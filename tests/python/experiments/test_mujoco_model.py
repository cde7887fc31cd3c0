"""The seed arm as MJCF (the MuJoCo peer of the work-precision study) is the same robot as flexdyn's
exact compliant model: the same static equilibrium and the same motion under the ch. 8 PD law, to
second order in the deformation; and what it cannot map is refused by name."""
import numpy as np
import pytest

import flexdyn
from flexdyn.experiments import _common as C
from flexdyn.experiments._mujoco_model import compliant_arm_mjcf, mujoco_qpos
from flexdyn.experiments.seed_ch8 import DQ, Q0, T_MOVE


@pytest.fixture(scope="module")
def arm(mujoco):
    cm, _ = C.seed_arm("8.2")
    q_static = flexdyn.static_deflection(cm, Q0).q
    m = mujoco.MjModel.from_xml_string(compliant_arm_mjcf(cm, qpos0=mujoco_qpos(cm, q_static)))
    return cm, q_static, m


def link_dofs(mujoco, m):
    return [m.jnt_dofadr[j] for j in range(m.njnt) if not mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j).startswith("theta_")]


def residual_force(mujoco, m, qpos):
    """The largest generalized force left on the links (N, N m) at qpos, at rest, with every rotor
    held by the torque that balances its gear spring."""
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_forward(m, d)
    theta = [m.jnt_dofadr[j] for j in range(m.njnt) if mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j).startswith("theta_")]
    d.ctrl[:] = d.qfrc_bias[theta] - d.qfrc_passive[theta]
    mujoco.mj_forward(m, d)
    return np.abs((d.qfrc_passive - d.qfrc_bias + d.qfrc_actuator)[link_dofs(mujoco, m)]).max()


def test_mjcf_has_the_arms_joints_and_start_state(mujoco, arm):
    cm, q_static, m = arm
    n = cm.rigid.njoints - 1
    assert (m.nq, m.nv, m.nu, m.ntendon) == (7 * n, 7 * n, n, n)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_kinematics(m, d)
    tool = flexdyn.end_effector_error(cm, q_static, "tool")["actual"][:3, 3]
    assert np.linalg.norm(d.site("tool").xpos - tool) < 1e-12  # the same deformed pose
    # the sag itself is tens of micrometres: the comparison above is not trivially satisfied
    rigid = cm.rigid
    rd = rigid.create_data()
    flexdyn.forward_kinematics(rigid, rd, Q0)
    assert 1e-5 < np.linalg.norm(tool - flexdyn.frame_placement(rigid, rd, "tool")[:3, 3]) < 1e-2


def test_mujoco_holds_flexdyns_static_deflection(mujoco, arm):
    """At the exact model's static deflection the forces on MuJoCo's links balance (to second order
    in the deformation: 1e-10 of the spring forces), where the undeformed arm is pulled by its weight."""
    cm, q_static, m = arm
    static = residual_force(mujoco, m, mujoco_qpos(cm, q_static))
    falling = residual_force(mujoco, m, mujoco_qpos(cm, cm.undeformed_configuration(Q0)))
    assert falling > 100.0
    assert static < 1e-9 * falling


def test_mujoco_follows_flexdyns_motion(mujoco, arm):
    """50 ms of the ch. 8 motion (RK4 at 0.1 ms, the PD law at every stage): the tool of MuJoCo's arm
    and of flexdyn's exact model stay within 0.2 micrometres (2e-8 m measured), while the tool moves 0.2 mm."""
    cm, q_static, m = arm
    traj = flexdyn.PointToPointTrajectory(Q0, Q0 + DQ, T_MOVE, "second_degree")
    rigid = cm.rigid
    rd = rigid.create_data()
    ratios = np.array([cm.params(rigid.joint_names[i - 1]).gear_ratio for i in range(1, rigid.njoints)])
    gains = [cm.params(rigid.joint_names[i - 1]) for i in range(1, rigid.njoints)]
    theta_q = [m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"theta_{rigid.joint_names[i - 1]}")]
               for i in range(1, rigid.njoints)]
    theta_v = [m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"theta_{rigid.joint_names[i - 1]}")]
               for i in range(1, rigid.njoints)]

    def control(model, data):  # flexdyn's PDController law on the rotor hinges
        qd, qd_dot, _ = traj(data.time)
        g = flexdyn.generalized_gravity(rigid, rd, qd)
        th, th_dot = data.qpos[theta_q], data.qvel[theta_v]
        for k, p in enumerate(gains):
            N = ratios[k]
            data.ctrl[k] = p.motor_constant * (p.kp * N * (qd[k] - th[k] / N) + p.kv * N * (qd_dot[k] - th_dot[k] / N)) \
                + g[k] / N

    t = np.linspace(0.0, 0.05, 51)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    m.opt.timestep = 1e-4
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    mujoco.set_mjcb_control(control)
    try:
        tool = []
        for k in range(len(t)):
            if k:
                for _ in range(10):
                    mujoco.mj_step(m, d)
            mujoco.mj_kinematics(m, d)
            tool.append(d.site("tool").xpos.copy())
    finally:
        mujoco.set_mjcb_control(None)
    pd = flexdyn.PDController(cm, traj, gravity_compensation=True, velocity_feedforward=True)
    res = flexdyn.simulate(cm, q_static, np.zeros(cm.nv), t, pd, method="cvode", rtol=1e-10, atol=1e-14)
    ours = np.array([flexdyn.end_effector_error(cm, q, "tool")["actual"][:3, 3] for q in res.q])
    moved = np.linalg.norm(ours - ours[0], axis=1).max()
    assert moved > 1e-4
    assert np.linalg.norm(np.array(tool) - ours, axis=1).max() < 2e-7


def test_unmappable_joints_are_refused_by_name():
    cm, _ = C.seed_arm("8.2")
    params = {j: cm.params(j) for j in cm.compliant_joints}
    p = params["joint3"]
    K = np.diag([1e6, 2e6, 3e6])
    K[0, 1] = K[1, 0] = 1e5
    p.K_r = K
    bad = flexdyn.CompliantModel(cm.rigid, params)
    with pytest.raises(ValueError, match="joint3.*K_r is not diagonal"):
        compliant_arm_mjcf(bad)
    params = {j: cm.params(j) for j in cm.compliant_joints if j != "joint2"}
    with pytest.raises(ValueError, match="joint2.*rigid"):
        compliant_arm_mjcf(flexdyn.CompliantModel(cm.rigid, params))
