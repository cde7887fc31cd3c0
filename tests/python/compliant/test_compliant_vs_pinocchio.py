"""Compliant forward dynamics (exact mode) against an independent reference: the same arm in
Pinocchio with six extra joints per compliant joint (three prismatic, three revolute) plus a
rotor joint, the spring forces obtained by numerically differentiating the elastic potential
in Pinocchio's coordinates. Link spatial accelerations and rotor accelerations agree to 1e-8."""
import numpy as np
import pytest

import flexdyn
from conftest import random_inertial_xml


def chain_urdf(rng, n):
    parts = ['<robot name="chain"><link name="base"/>']
    for i in range(1, n + 1):
        parent = "base" if i == 1 else f"l{i - 1}"
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        xyz = " ".join(f"{x:.5f}" for x in rng.uniform(-0.4, 0.4, 3))
        rpy = " ".join(f"{x:.5f}" for x in rng.uniform(-1, 1, 3))
        ax = " ".join(f"{x:.9f}" for x in axis)
        parts.append(f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
                     f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{ax}"/>'
                     f'<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>')
        parts.append(f'<link name="l{i}">{random_inertial_xml(rng, rpy=(0.3, -0.2, 0.1))}</link>')
    parts.append("</robot>")
    return "".join(parts)


def params():
    p = flexdyn.CompliantJointParams()
    p.K_t = np.diag([4e3, 5e3, 6e3])
    p.K_r = np.array([[500.0, 50, 20], [50, 400, 30], [20, 30, 600]])
    p.rotor_inertia = np.diag([0.02, 0.02, 0.03])
    p.gear_ratio = 9.0
    return p


def rot(axis, angle):
    axis = np.asarray(axis, float)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def euler_xyz(R):
    """(alpha, beta, gamma) with R = Rx(alpha) Ry(beta) Rz(gamma)."""
    beta = np.arcsin(np.clip(R[0, 2], -1, 1))
    alpha = np.arctan2(-R[1, 2], R[2, 2])
    gamma = np.arctan2(-R[0, 1], R[0, 0])
    return np.array([alpha, beta, gamma])


def build_reference(pin, rigid_pm, axes, par):
    """Pinocchio model: per joint a rotor joint, then PX PY PZ RX RY RZ carrying the link."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0, 0, -9.81, 0, 0, 0]))
    link_of = {0: 0}
    chains = {}
    for i in range(1, rigid_pm.njoints):
        parent = link_of[rigid_pm.parents[i]]
        P = rigid_pm.jointPlacements[i]
        axis = axes[i]
        rotor = model.addJoint(parent, pin.JointModelRevoluteUnaligned(*axis), P, f"rotor{i}")
        model.appendBodyToJoint(rotor, pin.Inertia(0.0, np.zeros(3), par.rotor_inertia), pin.SE3.Identity())
        j = parent
        ids = []
        for k, jm in enumerate([pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
                                pin.JointModelRX(), pin.JointModelRY(), pin.JointModelRZ()]):
            j = model.addJoint(j, jm, P if k == 0 else pin.SE3.Identity(), f"def{i}_{k}")
            ids.append(j)
        model.appendBodyToJoint(j, rigid_pm.inertias[i], pin.SE3.Identity())
        link_of[i] = j
        chains[i] = (rotor, ids)
    return model, chains


def potential(par, axis, x, theta):
    """Elastic energy in Pinocchio's coordinates x = (px, py, pz, alpha, beta, gamma)."""
    import pinocchio as pin
    R_X = rot([1, 0, 0], x[3]) @ rot([0, 1, 0], x[4]) @ rot([0, 0, 1], x[5])
    R_D = R_X @ rot(axis, theta / par.gear_ratio).T
    delta = pin.log3(R_D)
    d = np.asarray(x[:3])
    return 0.5 * d @ par.K_t @ d + 0.5 * delta @ par.K_r @ delta


def derivative(f, y, h=1e-3):
    """Gradient by central differences with two Richardson steps (error O(h^6))."""
    g = np.zeros(len(y))
    for k in range(len(y)):
        def c(hh):
            e = np.zeros(len(y))
            e[k] = hh
            return (f(y + e) - f(y - e)) / (2 * hh)
        d1, d2, d3 = c(h), c(h / 2), c(h / 4)
        r1, r2 = (4 * d2 - d1) / 3, (4 * d3 - d2) / 3
        g[k] = (16 * r2 - r1) / 15
    return g


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_compliant_accelerations_match_pinocchio_with_extra_joints(pin, seed):
    rng = np.random.default_rng(seed)
    n = 3
    xml = chain_urdf(rng, n)
    rigid = flexdyn.load_urdf_string(xml)
    par = params()
    cm = flexdyn.CompliantModel(rigid, {name: par for name in rigid.joint_names})
    cd = cm.create_data()
    rigid_pm = pin.buildModelFromXML(xml)
    axes = {i: np.asarray(rigid.joint_axes[i - 1]) for i in range(1, rigid.njoints)}
    ref, chains = build_reference(pin, rigid_pm, axes, par)
    rdata = ref.createData()
    aug = cm.augmented
    for trial in range(5):
        qr = flexdyn.random_configuration(rigid, seed * 10 + trial)
        q = cm.undeformed_configuration(qr)
        dq = 0.2 * rng.normal(size=cm.nv)
        q = flexdyn.integrate(aug, q, dq)
        v = cm.undeformed_velocity(qr, rng.normal(size=rigid.nv)) + rng.normal(size=cm.nv)
        u = rng.normal(size=cm.nu)
        ddq = flexdyn.compliant_forward_dynamics(cm, cd, q, v, u)
        # flexdyn state -> Pinocchio state
        qp = np.zeros(ref.nq)
        vp = np.zeros(ref.nv)
        aux = aug.create_data()
        flexdyn.forward_kinematics(aug, aux, q, v)
        taup = np.zeros(ref.nv)
        for i in range(1, rigid.njoints):
            rotor, ids = chains[i]
            jl, jr = cm.link_joint[i], cm.rotor_joint[i]
            iq, iv = aug.idx_q[jl - 1], aug.idx_v[jl - 1]
            rq, rv = aug.idx_q[jr - 1], aug.idx_v[jr - 1]
            quat = q[iq + 3: iq + 7]
            R_X = pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix()
            x = np.concatenate([q[iq: iq + 3], euler_xyz(R_X)])
            for k, jid in enumerate(ids):
                qp[ref.joints[jid].idx_q] = x[k]
            qp[ref.joints[rotor].idx_q] = q[rq]
            vp[ref.joints[rotor].idx_v] = v[rv]
            # spring forces: minus the gradient of the potential (Richardson-extrapolated differences)
            axis = axes[i]
            y = np.concatenate([x, [q[rq]]])
            grad = derivative(lambda z: potential(par, axis, z[:6], z[6]), y)
            for k, jid in enumerate(ids):
                taup[ref.joints[jid].idx_v] = -grad[k]
            taup[ref.joints[rotor].idx_v] = -grad[6] + u[rigid.idx_v[i - 1]]
        # velocities: the deformation chain's local Jacobian maps its rates to the link's relative twist
        pin.computeJointJacobians(ref, rdata, qp)
        for i in range(1, rigid.njoints):
            rotor, ids = chains[i]
            jl = cm.link_joint[i]
            iv = aug.idx_v[jl - 1]
            J = pin.getJointJacobian(ref, rdata, ids[-1], pin.ReferenceFrame.LOCAL)
            cols = [ref.joints[jid].idx_v for jid in ids]
            # relative twist of the link w.r.t. its joint frame = J[:, cols] @ rates
            vp[cols] = np.linalg.solve(J[:, cols], v[iv: iv + 6])
        ddqp = pin.aba(ref, rdata, qp, vp, taup)
        pin.forwardKinematics(ref, rdata, qp, vp, ddqp)
        flexdyn.forward_kinematics(aug, aux, q, v, ddq)
        for i in range(1, rigid.njoints):
            rotor, ids = chains[i]
            jl, jr = cm.link_joint[i], cm.rotor_joint[i]
            # same link velocity (checks the state mapping)
            np.testing.assert_allclose(aux.v[jl], rdata.v[ids[-1]].vector, atol=1e-9)
            a_ref = rdata.a[ids[-1]].vector
            a_fd = aux.a[jl]
            scale = max(1.0, np.abs(a_ref).max())
            assert np.abs(a_fd - a_ref).max() / scale < 1e-8, (trial, i, a_fd, a_ref)
            rotor_acc_ref = ddqp[ref.joints[rotor].idx_v]
            assert abs(ddq[aug.idx_v[jr - 1]] - rotor_acc_ref) / max(1.0, abs(rotor_acc_ref)) < 1e-8

