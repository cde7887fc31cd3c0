"""Rigid contact dynamics and the impact map against Pinocchio 4's constraintDynamics and
impulseDynamics (an independent implementation) on example-robot-data robots: Talos standing on
both soles (two 6-D contacts, 12 rows) and Solo-12 on its four point feet (3-D contacts), random
states, agreement to 1e-8 relative."""
import numpy as np
import pytest

import flexdyn

RTOL = 1e-8
N_STATES = 20

ROBOTS = {  # name: (file, contacts (frame, flat?))
    "talos": ("talos_data/robots/talos_full_v2.urdf", [("left_sole_link", True), ("right_sole_link", True)]),
    "solo12": ("solo_description/robots/solo12.urdf", [(f, False) for f in ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")]),
}


def close(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.max(np.abs(b))))
    err = float(np.max(np.abs(a - b))) / scale
    assert err <= RTOL, f"{what}: relative error {err:.3e} > {RTOL:g}"


def models(pin, robots, name):
    rel, contacts = ROBOTS[name]
    xml = (robots / rel).read_text()
    fm = flexdyn.load_urdf_string(xml, floating_base=True)
    cm = flexdyn.ContactModel(fm)
    pm = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    pcm = pin.StdVec_RigidConstraintModel()
    for frame, flat in contacts:
        cm.add_contact(frame, frame, type="flat" if flat else "point")
        f = pm.frames[pm.getFrameId(frame)]
        kind = pin.ContactType.CONTACT_6D if flat else pin.ContactType.CONTACT_3D
        ref = pin.ReferenceFrame.LOCAL if flat else pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        pcm.append(pin.RigidConstraintModel(kind, pm, f.parentJoint, f.placement, ref))
    pcd = pin.StdVec_RigidConstraintData()
    for c in pcm:
        pcd.append(c.createData())
    pd = pm.createData()
    pin.initConstraintDynamics(pm, pd, pcm, pcd)
    return cm, pm, pd, pcm, pcd


@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_constrained_dynamics_and_impulses_match_pinocchio(pin, robots, robot):
    cm, pm, pd, pcm, pcd = models(pin, robots, robot)
    cd = cm.create_data()
    prox = pin.ProximalSettings(1e-14, 0.0, 1)  # mu = 0: the exact KKT solve
    stick = ["stick"] * cm.ncontacts
    rng = np.random.default_rng(7)
    for k in range(N_STATES):
        q = flexdyn.random_configuration(cm.robot, 100 + k)
        v = rng.uniform(-1, 1, cm.nv)
        tau = rng.uniform(-5, 5, cm.nv)
        a = flexdyn.contact_forward_dynamics(cm, cd, q, v, tau, stick)
        close(a, pin.constraintDynamics(pm, pd, q, v, tau, pcm, pcd, prox), f"{robot} accelerations, state {k}")
        # forces: the same rows (point rows t1, t2, n are world x, y, z for the ground's normal +z)
        close(cd.lambda_, pd.lambda_c, f"{robot} contact forces, state {k}")
        assert cd.rank == cm.rows(stick)
        vp = flexdyn.contact_impulse(cm, cd, q, v, stick)
        close(vp, pin.impulseDynamics(pm, pd, q, v, pcm, pcd, 0.0, prox), f"{robot} velocity after impact, state {k}")
        close(cd.lambda_, pd.impulse_c, f"{robot} impulses, state {k}")


def test_rows_are_the_frame_jacobians(pin, robots):
    """The rows and their drift against Pinocchio's frame Jacobian and classical acceleration."""
    cm, pm, pd, *_ = models(pin, robots, "solo12")
    cd = cm.create_data()
    q = flexdyn.random_configuration(cm.robot, 3)
    v = np.random.default_rng(3).uniform(-1, 1, cm.nv)
    J, Jf, drift = flexdyn.contact_rows(cm, cd, q, v, ["stick", "open", "open", "stick"])
    assert J.shape == (6, cm.nv) and np.array_equal(J, Jf)
    pin.forwardKinematics(pm, pd, q, v, np.zeros(cm.nv))
    pin.computeJointJacobians(pm, pd, q)
    pin.updateFramePlacements(pm, pd)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for rows, frame in ((slice(0, 3), "FL_FOOT"), (slice(3, 6), "HR_FOOT")):
        fid = pm.getFrameId(frame)
        close(J[rows], pin.getFrameJacobian(pm, pd, fid, lwa)[:3], f"{frame} Jacobian")
        close(drift[rows], pin.getFrameClassicalAcceleration(pm, pd, fid, lwa).linear, f"{frame} drift")
