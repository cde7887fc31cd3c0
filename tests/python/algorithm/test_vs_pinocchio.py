"""Cross-checks against Pinocchio (an independent implementation): RNEA, ABA, CRBA,
forward kinematics and frame Jacobians on example-robot-data robots and random trees,
100 random states each, agreement to 1e-9 relative."""
import numpy as np
import pytest

import flexdyn
from conftest import random_tree_urdf

RTOL = 1e-9
N_STATES = 100

ROBOTS = {  # name: (file, floating base, seed)
    "ur5": ("ur_description/urdf/ur5_robot.urdf", False, 11),
    "panda": ("panda_description/urdf/panda.urdf", False, 12),
    "talos": ("talos_data/robots/talos_full_v2.urdf", True, 13),
    "solo12": ("solo_description/robots/solo12.urdf", True, 14),
}
FRAME_TYPES = {"joint": "JOINT", "fixed_joint": "FIXED_JOINT", "body": "BODY", "operational": "OP_FRAME"}


def close(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    scale = max(1.0, float(np.max(np.abs(b))))
    err = float(np.max(np.abs(a - b))) / scale
    assert err <= RTOL, f"{what}: relative error {err:.3e} > {RTOL:g}"


def pin_model(pin, xml, floating):
    if floating:
        return pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    return pin.buildModelFromXML(xml)


def compare(pin, xml, floating, seed):
    fm = flexdyn.load_urdf_string(xml, floating_base=floating)
    fd = fm.create_data()
    pm = pin_model(pin, xml, floating)
    pd = pm.createData()
    assert (fm.nq, fm.nv) == (pm.nq, pm.nv)
    assert fm.joint_names == list(pm.names)[1:]
    # every frame, matched by (name, type)
    pin_frames = {(f.name, str(f.type).split(".")[-1]): i for i, f in enumerate(pm.frames)}
    fl_frames = {(n, FRAME_TYPES[t]): i for i, (n, t) in enumerate(zip(fm.frame_names, fm.frame_types))}
    assert set(pin_frames) == set(fl_frames)
    frames = sorted(fl_frames)
    rng = np.random.default_rng(seed)
    refs = {"world": pin.ReferenceFrame.WORLD, "local": pin.ReferenceFrame.LOCAL,
            "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED}
    for k in range(N_STATES):
        q = flexdyn.random_configuration(fm, seed * 1000 + k)
        v = rng.uniform(-2, 2, fm.nv)
        a = rng.uniform(-2, 2, fm.nv)
        tau = rng.uniform(-5, 5, fm.nv)
        close(flexdyn.rnea(fm, fd, q, v, a), pin.rnea(pm, pd, q, v, a), f"rnea state {k}")
        close(flexdyn.aba(fm, fd, q, v, tau), pin.aba(pm, pd, q, v, tau), f"aba state {k}")
        Mp = pin.crba(pm, pd, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        close(flexdyn.crba(fm, fd, q), Mp, f"crba state {k}")
        flexdyn.forward_kinematics(fm, fd, q)
        pin.forwardKinematics(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        for i in range(1, fm.njoints):
            close(fd.oMi[i], pd.oMi[i].homogeneous, f"oMi[{i}] state {k}")
        for key in frames:
            close(flexdyn.frame_placement(fm, fd, fl_frames[key]), pd.oMf[pin_frames[key]].homogeneous,
                  f"frame {key} state {k}")
        # Jacobians of every frame in the three conventions
        pin.computeJointJacobians(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        for key in frames:
            for ref, pref in refs.items():
                Jf = flexdyn.frame_jacobian(fm, fd, q, fl_frames[key], ref)
                Jp = pin.getFrameJacobian(pm, pd, pin_frames[key], pref)
                close(Jf, Jp, f"jacobian {key} {ref} state {k}")


@pytest.mark.parametrize("robot", sorted(ROBOTS))
def test_robot_matches_pinocchio(pin, robots, robot):
    rel, floating, seed = ROBOTS[robot]
    xml = (robots / rel).read_text()
    compare(pin, xml, floating, seed=seed)


@pytest.mark.parametrize("seed", range(6))
def test_random_tree_matches_pinocchio(pin, seed):
    rng = np.random.default_rng(seed)
    xml = random_tree_urdf(rng, n_links=int(rng.integers(3, 16)))
    compare(pin, xml, floating=bool(seed % 2), seed=seed)


def test_external_forces_match_pinocchio(pin, robots):
    xml = (robots / ROBOTS["ur5"][0]).read_text()
    fm = flexdyn.load_urdf_string(xml)
    fd = fm.create_data()
    pm = pin.buildModelFromXML(xml)
    pd = pm.createData()
    rng = np.random.default_rng(7)
    for k in range(20):
        q = flexdyn.random_configuration(fm, k)
        v, a = rng.normal(size=fm.nv), rng.normal(size=fm.nv)
        F = rng.normal(size=(fm.njoints, 6))
        fext = [pin.Force(F[i]) for i in range(fm.njoints)]
        close(flexdyn.rnea(fm, fd, q, v, a, F), pin.rnea(pm, pd, q, v, a, fext), "rnea fext")
        close(flexdyn.aba(fm, fd, q, v, a, F), pin.aba(pm, pd, q, v, a, fext), "aba fext")


@pytest.mark.parametrize("seed", range(4))
def test_armature_matches_pinocchio(pin, seed):
    """A geared rotor's reflected inertia (Model.armature, Pinocchio's model.armature) in rnea, aba,
    crba and the batched calls, on random trees with and without a free flyer (armature on its six
    dofs too)."""
    rng = np.random.default_rng(100 + seed)
    floating = bool(seed % 2)
    xml = random_tree_urdf(rng, n_links=int(rng.integers(3, 12)))
    fm = flexdyn.load_urdf_string(xml, floating_base=floating)
    fd = fm.create_data()
    pm = pin_model(pin, xml, floating)
    pd = pm.createData()
    np.testing.assert_array_equal(fm.armature, np.zeros(fm.nv))  # none unless set
    armature = rng.uniform(0.05, 3.0, fm.nv)
    fm.armature = armature
    pm.armature = armature
    qs, vs, as_ = [], [], []
    for k in range(20):
        q = flexdyn.random_configuration(fm, seed * 1000 + k)
        v, a, tau = rng.uniform(-2, 2, fm.nv), rng.uniform(-2, 2, fm.nv), rng.uniform(-5, 5, fm.nv)
        close(flexdyn.rnea(fm, fd, q, v, a), pin.rnea(pm, pd, q, v, a), f"rnea with armature, state {k}")
        close(flexdyn.aba(fm, fd, q, v, tau), pin.aba(pm, pd, q, v, tau), f"aba with armature, state {k}")
        Mp = pin.crba(pm, pd, q)
        close(flexdyn.crba(fm, fd, q), np.triu(Mp) + np.triu(Mp, 1).T, f"crba with armature, state {k}")
        qs.append(q), vs.append(v), as_.append(a)
    Q, V, A = np.array(qs), np.array(vs), np.array(as_)
    close(flexdyn.rnea_batch(fm, fd, Q, V, A, threads=2), [pin.rnea(pm, pd, *x) for x in zip(Q, V, A)],
          "rnea_batch with armature")
    # the armature is exactly the difference on the diagonal of M
    fm0 = flexdyn.load_urdf_string(xml, floating_base=floating)
    M0 = flexdyn.crba(fm0, fm0.create_data(), Q[0])
    close(flexdyn.crba(fm, fd, Q[0]) - M0, np.diag(armature), "crba armature difference")


def test_armature_setter_checks_its_argument():
    fm = flexdyn.load_urdf(flexdyn.models_dir() / "planar_2r.urdf")
    with pytest.raises(flexdyn.ArgumentError, match="armature"):
        fm.armature = np.ones(3)
    with pytest.raises(flexdyn.ArgumentError, match=">= 0"):
        fm.armature = np.array([0.1, -0.1])
    with pytest.raises(flexdyn.ArgumentError, match="armature"):
        fm.armature = np.array([0.1, np.nan])
    fm.armature = [0.5, 0.25]
    np.testing.assert_array_equal(fm.armature, [0.5, 0.25])


def planar_walker_urdf(axis="0 0 1"):
    """A planar base (URDF "planar", normal `axis`) carrying a hip body and two revolute legs."""
    inertia = '<inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0.002" izz="0.04"/>'
    return f"""<robot name="walker"><link name="world_anchor"/>
<link name="hip"><inertial><origin xyz="0.01 0.02 0.03"/><mass value="10"/>{inertia}</inertial></link>
<link name="leg1"><inertial><origin xyz="0 0 -0.25"/><mass value="5"/>{inertia}</inertial></link>
<link name="leg2"><inertial><origin xyz="0 0 -0.25"/><mass value="5"/>{inertia}</inertial></link>
<joint name="base" type="planar"><parent link="world_anchor"/><child link="hip"/><origin xyz="0.1 -0.2 0.3" rpy="0.2 -0.1 0.3"/><axis xyz="{axis}"/></joint>
<joint name="hip1" type="revolute"><parent link="hip"/><child link="leg1"/><origin xyz="0 0.1 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="5"/></joint>
<joint name="hip2" type="revolute"><parent link="hip"/><child link="leg2"/><origin xyz="0 -0.1 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="5"/></joint>
</robot>"""


def test_planar_joints_match_pinocchio(pin):
    """URDF planar joints (normal +z, Pinocchio's JointModelPlanar: q = (x, y, cos, sin), local
    velocities): every algorithm, frame and Jacobian as for the other joints."""
    compare(pin, planar_walker_urdf(), floating=False, seed=21)


def test_a_planar_joint_about_any_normal_is_its_plane_chain():
    """A planar joint with normal y moves like the chain prismatic u1, prismatic u2, revolute n
    (u1 = x, u2 = n x u1 = -z): the same placements, and the same kinetic energy for the same motion
    (the planar joint's velocity is local: (vx, vy) = R(theta)^T (x_dot, y_dot))."""
    fm = flexdyn.load_urdf_string(planar_walker_urdf("0 1 0"))
    assert (fm.nq, fm.nv) == (6, 5)
    chain = planar_walker_urdf("0 1 0").replace(
        '<joint name="base" type="planar"><parent link="world_anchor"/><child link="hip"/>',
        '<link name="px"/><link name="pz"/>'
        '<joint name="bx" type="prismatic"><parent link="world_anchor"/><child link="px"/>').replace(
        '<origin xyz="0.1 -0.2 0.3" rpy="0.2 -0.1 0.3"/><axis xyz="0 1 0"/></joint>',
        '<origin xyz="0.1 -0.2 0.3" rpy="0.2 -0.1 0.3"/><axis xyz="1 0 0"/><limit lower="-9" upper="9" effort="1" velocity="1"/></joint>'
        '<joint name="bz" type="prismatic"><parent link="px"/><child link="pz"/><axis xyz="0 0 -1"/><limit lower="-9" upper="9" effort="1" velocity="1"/></joint>'
        '<joint name="base" type="continuous"><parent link="pz"/><child link="hip"/><axis xyz="0 1 0"/></joint>', 1)
    cm = flexdyn.load_urdf_string(chain)
    fd, cd = fm.create_data(), cm.create_data()
    rng = np.random.default_rng(5)
    for _ in range(20):
        x, y, th, a1, a2 = rng.uniform(-1, 1, 5)
        qf = np.array([x, y, np.cos(th), np.sin(th), a1, a2])
        qc = np.array([x, y, np.cos(th), np.sin(th), a1, a2])
        vx, vy, w, d1, d2 = rng.uniform(-1, 1, 5)
        vf = np.array([vx, vy, w, d1, d2])
        vc = np.array([np.cos(th) * vx - np.sin(th) * vy, np.sin(th) * vx + np.cos(th) * vy, w, d1, d2])
        flexdyn.forward_kinematics(fm, fd, qf)
        flexdyn.forward_kinematics(cm, cd, qc)
        for link in ("hip", "leg1", "leg2"):
            np.testing.assert_allclose(flexdyn.frame_placement(fm, fd, link), flexdyn.frame_placement(cm, cd, link), atol=1e-12)
        Tf = 0.5 * vf @ flexdyn.crba(fm, fd, qf) @ vf
        Tc = 0.5 * vc @ flexdyn.crba(cm, cd, qc) @ vc
        np.testing.assert_allclose(Tf, Tc, rtol=1e-12)
        # the configuration's rate integrates to the next configuration (SE(2) exponential)
        h = 1e-6
        c, s = np.cos(th), np.sin(th)
        rate = np.array([c * vx - s * vy, s * vx + c * vy, -s * w, c * w, d1, d2])
        np.testing.assert_allclose((flexdyn.integrate(fm, qf, h * vf) - qf) / h, rate, atol=1e-5)
