"""Closed kinematic chains from Python: the joint graph (builder and URDF), the seed's Table 9.3
joint sets, rigid-loop assembly against the four-bar's closed form, constrained dynamics and
parallel inverse dynamics, the compliant closed-link dynamics (energy conservation under
simulate), controllers (C++ PD and Python callables), the rigid-loop simulation, errors."""
import gc
import math
import weakref

import numpy as np
import pytest

import flexdyn
from flexdyn import _core as fd  # the closed-chain names (not all re-exported by flexdyn yet)
from conftest import MODELS
from flexdyn.experiments.parallel_arms import ParallelArm

A, B, C, D = 0.1, 0.35, 0.3, 0.4  # four-bar: crank, coupler, rocker, ground (m)
AXIS = np.array([0.0, -1.0, 0.0])  # x-z plane; positive angles turn x towards +z


def wrap(x):
    return math.atan2(math.sin(x), math.cos(x))


def four_bar_closed_form(th2, branch, a=A, b=B, c=C, d=D):
    """Absolute coupler and rocker angles (th3, th4) for the absolute crank angle th2: the rocker
    tip C = D + c (cos th4, sin th4) lies on the circle of radius b about the crank tip B."""
    Bp = np.array([a * math.cos(th2), a * math.sin(th2)])
    e = Bp - np.array([d, 0.0])
    r = np.linalg.norm(e)
    cos_gamma = (c * c + r * r - b * b) / (2 * c * r)
    gamma = math.acos(max(-1.0, min(1.0, cos_gamma)))
    th4 = math.atan2(e[1], e[0]) + branch * gamma
    Cp = np.array([d + c * math.cos(th4), c * math.sin(th4)])
    th3 = math.atan2(Cp[1] - Bp[1], Cp[0] - Bp[0])
    return th3, th4


def placement(x=0.0, z=0.0):
    T = np.eye(4)
    T[0, 3], T[2, 3] = x, z
    return T


def params(k_t, c_t, k_r, c_r, drive):
    p = flexdyn.CompliantJointParams.isotropic(k_t, c_t, k_r, c_r)
    p.drive = drive
    if drive == "gear":
        p.gear_ratio = 10.0
        p.rotor_inertia = 1e-4 * np.eye(3)
    return p


def build_four_bar(a=A, b=B, c=C, d=D, k_t=1e7, c_t=100.0, k_r=1e5, c_r=1.0, crank_drive="gear"):
    """The four-bar of models/four_bar.urdf, written with the builder (same inertias)."""
    m = fd.ClosedLinkModel()
    m.name = "four_bar_py"
    crank = m.add_link("crank_link", 0.5, [a / 2, 0, 0], np.diag([1e-4, 5e-4, 5e-4]))
    coupler = m.add_link("coupler", 1.0, [b / 2, 0, 0], np.diag([2e-4, 0.0103, 0.0103]))
    rocker = m.add_link("rocker_link", 0.8, [c / 2, 0, 0], np.diag([1.5e-4, 0.0061, 0.0061]))
    m.add_joint("crank", 0, crank, params=params(k_t, c_t, k_r, c_r, crank_drive), axis=AXIS)
    m.add_joint("crank_coupler", crank, "coupler", placement(a), params=params(k_t, c_t, k_r, c_r, "passive"), axis=AXIS)
    m.add_joint("rocker", 0, rocker, placement(d), params=params(k_t, c_t, k_r, c_r, "passive"), axis=AXIS)
    m.add_joint("coupler_rocker", rocker, coupler, placement(c), placement(b),
                params=params(k_t, c_t, k_r, c_r, "passive"), axis=AXIS)
    m.add_frame("coupler_point", coupler, placement(b / 2, 0.05))
    return m


def loop_error(rm, data, r):
    """max |phi| over the output configurations of a rigid-loop SimulationResult."""
    return max(np.abs(fd.loop_residual(rm, data, q)).max() for q in r.q)


def joint_angles(m, r):
    """Per output time (rows) the joint angles of a closed-link SimulationResult (one column per joint)."""
    data = fd.ClosedLinkData(m)
    return np.array([fd.closed_link_joint_angles(m, data, q) for q in r.q])


def assembled(rm, data, th2, branch=+1):
    th3, th4 = four_bar_closed_form(th2, branch)
    q = np.zeros(rm.nq)
    q[rm.dof("crank")], q[rm.dof("crank_coupler")], q[rm.dof("rocker")] = th2, th3 - th2, th4
    return fd.assemble(rm, data, q).q


@pytest.fixture(scope="module")
def four_bar():
    return fd.load_closed_link_urdf(MODELS / "four_bar.urdf")


@pytest.fixture(scope="module")
def rigid(four_bar):
    rm = fd.RigidLoopModel(four_bar)
    return rm, rm.create_data()


# ---- the joint graph --------------------------------------------------------------------------

def test_seed_model_has_table_9_3_joint_sets():
    m = fd.load_closed_link_urdf(str(MODELS / "seed_closed_link_3dof.urdf"))
    assert (m.nlinks, m.njoints, m.nrotors, m.ninputs) == (5, 6, 3, 3)
    names = m.joint_names

    def sets(i):
        return sorted(names[j] for j in m.plus[i]), sorted(names[j] for j in m.minus[i])

    table_9_3 = {"link1": (["joint2", "joint3"], ["joint1"]), "link2": (["joint5"], ["joint2"]),
                 "link3": (["joint4"], ["joint3"]), "link4": (["joint6"], ["joint4"]),
                 "link5": ([], ["joint5", "joint6"])}
    for link, expected in table_9_3.items():
        assert sets(m.link_index(link)) == expected, link
    # the sets and the joints' ir/it sides are the same graph
    for j, jt in enumerate(m.joints):
        assert j in m.plus[jt.ir] and j in m.minus[jt.it]
        for T in (jt.frame_ir, jt.frame_it):
            assert T.shape == (4, 4)
            np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-12)
    drives = {jt.name: jt.drive for jt in m.joints}
    assert drives == {"joint1": "gear", "joint2": "gear", "joint3": "gear",
                      "joint4": "passive", "joint5": "passive", "joint6": "passive"}
    assert m.links[0].name == "base" and sorted(m.link_names[1:]) == [f"link{i}" for i in range(1, 6)]
    assert all(m.joints[m.joint_index(n)].name == n for n in names)
    assert m.rotor[m.joint_index("joint4")] == -1 and sorted(m.input[m.joint_index(f"joint{i}")] for i in (1, 2, 3)) == [0, 1, 2]
    assert m.frame_index("end_effector") == 0 and m.frames[0].link == m.link_index("link5")
    # the rigid version: joints 1-3 actuated tree joints, joint 6 closes the loop, closed at q = 0
    rm = fd.RigidLoopModel(m)
    assert rm.loops == ["joint6"] and rm.dof("joint6") == -1
    assert len(rm.actuated) == 3 and rm.nv == 5 and rm.nc == 5
    assert sorted(rm.actuated + rm.passive) == list(range(rm.nv))
    assert isinstance(rm.tree, flexdyn.Model) and rm.tree.nv == rm.nv
    d = fd.RigidLoopData(rm)
    assert np.abs(fd.loop_residual(rm, d, np.zeros(rm.nq))).max() < 1e-12


def test_builder_reproduces_the_urdf_four_bar(four_bar):
    m = build_four_bar()
    assert (m.nlinks, m.njoints, m.nrotors, m.ninputs) == (3, 4, 1, 1)
    assert m.joint_names == four_bar.joint_names and m.plus == four_bar.plus and m.minus == four_bar.minus
    for ja, jb in zip(m.joints, four_bar.joints):
        assert (ja.ir, ja.it, ja.drive) == (jb.ir, jb.it, jb.drive)
        np.testing.assert_allclose(ja.frame_ir, jb.frame_ir, atol=1e-15)
        np.testing.assert_allclose(ja.frame_it, jb.frame_it, atol=1e-15)
        np.testing.assert_allclose(ja.axis, jb.axis)
    # joint frames are stored in the centre-of-mass frames: the crank_coupler joint sits at +a/2
    np.testing.assert_allclose(m.joints[1].frame_ir[:3, 3], [A / 2, 0, 0])
    np.testing.assert_allclose(m.com("coupler"), [B / 2, 0, 0])
    # the same dynamics at an arbitrary (deformed, moving) state
    rng = np.random.default_rng(1)
    x = fd.ClosedLinkState(m)
    x.r = [np.zeros(3)] + [rng.normal(scale=0.1, size=3) for _ in range(3)]
    x.v = [np.zeros(3)] + [rng.normal(size=3) for _ in range(3)]
    x.w = [np.zeros(3)] + [rng.normal(size=3) for _ in range(3)]
    Qs = [np.linalg.qr(rng.normal(size=(3, 3)))[0] for _ in range(3)]
    x.R = [np.eye(3)] + [Q if np.linalg.det(Q) > 0 else -Q for Q in Qs]
    x.theta, x.theta_dot = [0.3], [2.0]
    da = fd.closed_link_dynamics(m, fd.ClosedLinkData(m), x, [0.7])
    db = fd.closed_link_dynamics(four_bar, fd.ClosedLinkData(four_bar), x, np.array([0.7]))
    for key, val in da.as_dict().items():
        np.testing.assert_allclose(val, getattr(db, key), rtol=1e-12, atol=1e-9 * (1 + np.abs(val).max()), err_msg=key)
    assert fd.closed_link_energy(m, fd.ClosedLinkData(m), x) == pytest.approx(
        fd.closed_link_energy(four_bar, fd.ClosedLinkData(four_bar), x), rel=1e-12)
    # Newton's third law: the joint forces cancel over the whole mechanism (base included)
    np.testing.assert_allclose(da.force.sum(axis=0), 0, atol=1e-9 * np.abs(da.force).max())


def test_state_views_pack_and_unpack(four_bar):
    x = fd.ClosedLinkState(four_bar)
    assert len(x.r) == 4 and x.R[2].shape == (3, 3) and x.theta.shape == (1,)
    x.r[2][1] = 0.25  # the entries are views: writes go through
    x.theta[0] = 1.5
    assert x.r[2][1] == 0.25 and x.theta[0] == 1.5
    c = 0.6
    Ry = np.array([[math.cos(c), 0, -math.sin(c)], [0, 1, 0], [math.sin(c), 0, math.cos(c)]])
    x.R = [np.eye(3), Ry, np.eye(3), Ry.T]
    x.w = [np.zeros(3), [0, 1, 0], [0, 0, 2], [1, 0, 0]]
    q, v = fd.pack_closed_link_state(four_bar, x)
    assert (q.shape, v.shape) == ((four_bar.nq,), (four_bar.nv,)) == ((7 * 3 + 1,), (6 * 3 + 1,))
    np.testing.assert_allclose(q[7:10], [0, 0.25, 0])
    np.testing.assert_allclose(q[3:7], [math.cos(c / 2), 0, -math.sin(c / 2), 0], atol=1e-15)  # about -y
    np.testing.assert_allclose(v[6:12], [0, 0, 0, 0, 0, 2])  # link 2: v, w
    x2 = fd.unpack_closed_link_state(four_bar, q, v)
    for a, b in zip(x2.R + x2.r + x2.w, x.R + x.r + x.w):
        np.testing.assert_allclose(a, b, atol=1e-15)
    assert x2.theta[0] == 1.5
    cp = x.copy()
    cp.r[2][1] = 9.0
    assert x.r[2][1] == 0.25


# ---- rigid loops ---------------------------------------------------------------------------------

def test_four_bar_assembly_agrees_with_the_closed_form(rigid):
    rm, d = rigid
    assert rm.nv == 3 and rm.nc == 5 and rm.loops == ["coupler_rocker"]
    crank, coupler, rocker = rm.dof(0), rm.dof("crank_coupler"), rm.dof("rocker")
    assert rm.actuated == [crank]
    worst = 0.0
    for branch in (+1, -1):
        for th2 in np.linspace(0, 2 * np.pi, 24, endpoint=False):
            th3, th4 = four_bar_closed_form(th2, branch)
            guess = np.zeros(3)
            guess[crank], guess[coupler], guess[rocker] = th2, th3 - th2 + 0.05, th4 - 0.05
            r = fd.assemble(rm, d, guess, tolerance=1e-13)
            assert r.q[crank] == th2 and r.residual <= 1e-13 and r.iterations > 0
            worst = max(worst, abs(wrap(r.q[coupler] - (th3 - th2))), abs(wrap(r.q[rocker] - th4)))
    assert worst < 1e-9
    # the branches differ, and the default tolerance is the C++ one
    a3, a4 = four_bar_closed_form(0.3, +1)
    b3, b4 = four_bar_closed_form(0.3, -1)
    assert abs(wrap(a4 - b4)) > 0.5
    # an iteration budget of zero cannot assemble a wrong guess
    with pytest.raises(fd.LoopClosureError, match="coupler_rocker"):
        fd.assemble(rm, d, np.array([0.3, 0.0, 0.0]), max_iterations=0)


def test_velocity_acceleration_and_constrained_dynamics(rigid):
    rm, d = rigid
    crank, rocker = rm.dof("crank"), rm.dof("rocker")
    tree, td = rm.tree, rm.tree.create_data()
    rng = np.random.default_rng(7)
    for th2 in (0.4, 1.9, -2.5):
        q = assembled(rm, d, th2)
        # velocity level against the closed form's derivative d th4 / d th2
        v = fd.assemble_velocity(rm, d, q, [1.0])
        h = 1e-6
        dth4 = (four_bar_closed_form(th2 + h, +1)[1] - four_bar_closed_form(th2 - h, +1)[1]) / (2 * h)
        assert v[crank] == 1.0 and v[rocker] == pytest.approx(dth4, rel=1e-6)
        J = fd.loop_jacobian(rm, d, q)
        assert J.shape == (5, 3) and np.abs(J @ v).max() < 1e-12
        np.testing.assert_allclose(d.J, J)
        # acceleration level and constrained forward dynamics
        v = 3.0 * v
        a = fd.assemble_acceleration(rm, d, q, v, [-2.0])
        bias = fd.loop_bias_acceleration(rm, d, q, v)
        assert a[crank] == -2.0 and np.abs(J @ a + bias).max() < 1e-10
        tau = rng.uniform(-1, 1, 3)
        a = fd.constrained_forward_dynamics(rm, d, q, v, tau)
        lam = d.lambda_
        assert d.rank == 2 and lam.shape == (5,) and np.array_equal(d.ddq, a)
        assert np.abs(J @ a + bias).max() < 1e-9
        # d'Alembert: no virtual work along the admissible direction G; M a + h - tau = J^T lambda
        G = fd.assemble_velocity(rm, d, q, [1.0])
        residual = flexdyn.rnea(tree, td, q, v, a) - tau
        assert abs(G @ residual) < 1e-9 * (1 + np.linalg.norm(tau))
        np.testing.assert_allclose(residual, J.T @ lam, atol=1e-9)
        # parallel inverse dynamics: the crank torque for a crank acceleration of 2 rad/s^2 gives it back
        u = fd.loop_inverse_dynamics(rm, d, q, [q[crank]], [v[crank]], [2.0])
        pid_q, pid_v = d.q, d.v
        assert np.array_equal(d.u, u) and d.ddq[crank] == pytest.approx(2.0, rel=1e-12)
        tau_a = np.zeros(3)
        tau_a[crank] = u[0]
        back = fd.constrained_forward_dynamics(rm, d, pid_q, pid_v, tau_a)
        assert back[crank] == pytest.approx(2.0, rel=1e-8)
        np.testing.assert_allclose(pid_q, q, atol=1e-9)
    # projection onto the constraints in the kinetic-energy metric
    q = assembled(rm, d, 0.7) + np.array([0.0, 0.01, -0.02])
    qp, vp, iterations = fd.project_to_constraints(rm, d, q, np.ones(3))
    assert iterations >= 1 and np.abs(fd.loop_residual(rm, d, qp)).max() <= 1e-12
    assert np.abs(fd.loop_jacobian(rm, d, qp) @ vp).max() < 1e-10


def test_frame_placement_on_the_undeformed_state(rigid, four_bar):
    rm, d = rigid
    th2 = 0.9
    th3, th4 = four_bar_closed_form(th2, +1)
    q = assembled(rm, d, th2)
    x = fd.undeformed_closed_link_state(rm, d, q)
    T = fd.closed_link_frame_placement(four_bar, x, "coupler_point")
    # the URDF puts the point at (0.175, 0, 0.05) in the coupler's frame, which starts at the crank tip
    Bp = A * np.array([math.cos(th2), math.sin(th2)])
    P = Bp + 0.175 * np.array([math.cos(th3), math.sin(th3)]) + 0.05 * np.array([-math.sin(th3), math.cos(th3)])
    np.testing.assert_allclose(T[[0, 2], 3], P, atol=1e-9)
    np.testing.assert_allclose(T[:3, 1], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(T[:3, 0], [math.cos(th3), 0, math.sin(th3)], atol=1e-9)
    np.testing.assert_allclose(T, fd.closed_link_frame_placement(four_bar, x, four_bar.frame_index("coupler_point")))
    # the tree's frame for it agrees (the module's Model functions work on rm.tree)
    tree, td = rm.tree, rm.tree.create_data()
    flexdyn.forward_kinematics(tree, td, q)
    np.testing.assert_allclose(flexdyn.frame_placement(tree, td, rm.frame[0]), T, atol=1e-12)
    # undeformed: no spring energy, the rotor angle is N times the crank angle
    data = fd.closed_link_dynamics(four_bar, fd.ClosedLinkData(four_bar), x, np.zeros(four_bar.nu))
    assert data.potential.sum() < 1e-12 and x.theta[0] == pytest.approx(10 * th2)
    expected = [th2, th3 - th2, th4]
    assert max(abs(wrap(data.joint_angle[k] - expected[k])) for k in range(3)) < 1e-9


# ---- simulation -----------------------------------------------------------------------------------

def test_undamped_compliant_four_bar_conserves_energy():
    m = build_four_bar(k_t=2e5, c_t=0.0, k_r=2e3, c_r=0.0)
    rm = fd.RigidLoopModel(m)
    d = rm.create_data()
    x0 = fd.undeformed_closed_link_state(rm, d, assembled(rm, d, 0.4), np.zeros(3))
    x0.theta_dot[0] = 20.0  # the rotor spins up the crank through the gear spring
    kinetic0 = 0.5 * 1e-4 * 20.0 ** 2
    gravity0 = sum(m.links[i].mass * 9.81 * x0.r[i][2] for i in range(1, 4))
    work = fd.ClosedLinkData(m)
    E0 = fd.closed_link_energy(m, work, x0)
    assert E0 == pytest.approx(kinetic0 + gravity0, rel=1e-12)
    t = np.linspace(0, 0.05, 6)
    r = fd.simulate(m, x0, t, rtol=1e-10, atol=1e-12)
    ja = joint_angles(m, r)
    assert r.q.shape == (6, 22) and r.v.shape == (6, 19) and r.u.shape == (6, 1) and ja.shape == (6, 4)
    assert r.stats.steps > 0 and r.stats.jacobian_evals > 0 and np.array_equal(r.t, t)
    drift = deformed = unit = 0.0
    for k in range(len(t)):
        x = fd.unpack_closed_link_state(m, r.q[k], r.v[k])
        drift = max(drift, abs(fd.closed_link_energy(m, work, x) - E0))
        deformed = max(deformed, work.potential.sum())
        unit = max(unit, max(abs(np.linalg.norm(r.q[k, 7 * i + 3:7 * i + 7]) - 1) for i in range(3)))
    assert deformed > 1e-3 * kinetic0  # the springs take up energy: the check is not trivial
    assert drift < 1e-6 * kinetic0
    assert unit < 1e-12
    assert abs(ja[-1, 0] - 0.4) > 1e-3  # the crank moved


def test_python_controller_is_called_and_matches_the_cpp_pd_law(four_bar):
    rm = fd.RigidLoopModel(four_bar)
    d = rm.create_data()
    x0 = fd.undeformed_closed_link_state(rm, d, assembled(rm, d, 0.4))
    tr = flexdyn.PointToPointTrajectory([0.4], [0.6], 0.1)
    t = np.linspace(0, 0.1, 5)
    pd = fd.PDController(four_bar, tr, velocity_feedforward=True)
    np.testing.assert_array_equal(pd.kp, [0.0])  # the URDF's gains
    pd.kp, pd.kv = [0.5], [0.02]
    ref = fd.simulate(four_bar, x0, t, pd, rtol=1e-9, atol=1e-11)
    calls = []

    def law(time, q, v):
        calls.append(time)
        assert isinstance(q, np.ndarray) and q.shape == (four_bar.nq,) and v.shape == (four_bar.nv,)
        x = fd.unpack_closed_link_state(four_bar, q, v)
        assert isinstance(x, fd.ClosedLinkState)
        qd, qd_dot, _ = tr(time)
        return 0.5 * (10 * qd - x.theta) + 0.02 * (10 * qd_dot - x.theta_dot)

    py = fd.simulate(four_bar, x0, t, controller=law, rtol=1e-9, atol=1e-11)
    assert len(calls) > 20
    np.testing.assert_allclose(joint_angles(four_bar, py), joint_angles(four_bar, ref), atol=1e-8)
    np.testing.assert_allclose(py.u, ref.u, atol=1e-5 * np.abs(ref.u).max())
    # the input changes the motion: without it the crank falls under gravity, with it it follows the target
    q0, v0 = fd.pack_closed_link_state(four_bar, x0)
    free = fd.simulate(four_bar, q0, v0, t)
    assert np.abs(free.u).max() == 0.0
    err_ctrl, err_free = abs(joint_angles(four_bar, py)[-1, 0] - 0.6), abs(joint_angles(four_bar, free)[-1, 0] - 0.6)
    assert err_ctrl < 0.05 < err_free


def test_rigid_loop_simulation_energy_projection_and_torques():
    rm = fd.RigidLoopModel(build_four_bar(crank_drive="passive"))
    d = rm.create_data()
    assert rm.actuated == []
    q0 = assembled(rm, d, 0.4)
    v0 = np.zeros(3)
    E0 = fd.loop_energy(rm, d, q0, v0)
    t = np.linspace(0, 1.0, 11)
    r = fd.simulate(rm, q0, v0, t, method="rk4", step=1e-3)
    drift = max(abs(fd.loop_energy(rm, d, r.q[k], r.v[k]) - E0) for k in range(len(t)))
    assert drift < 1e-6 * (2.3 * 9.81 * 0.3)
    assert loop_error(rm, d, r) < 1e-11 and np.linalg.norm(r.q[-1] - r.q[0]) > 0.1
    # without projection and Baumgarte terms the constraints drift; Baumgarte terms hold them back
    free = fd.simulate(rm, q0, v0, t, method="rk4", step=1e-2, project=False)
    assert loop_error(rm, d, free) > 100 * loop_error(rm, d, r)
    stab = fd.simulate(rm, q0, v0, t, method="rk4", step=1e-2, project=False,
                       baumgarte_alpha=20.0, baumgarte_beta=20.0)
    assert loop_error(rm, d, stab) < loop_error(rm, d, free)
    # a Python torque function is called and drives the crank; a constant array gives the same motion
    crank = rm.dof("crank")
    seen = []

    def tau(time, q, v):
        seen.append(time)
        out = np.zeros(3)
        out[crank] = 2.0
        return out

    t2 = np.linspace(0, 0.2, 3)
    driven = fd.simulate(rm, q0, v0, t2, tau, method="rk4", step=1e-3)
    const = np.zeros(3)
    const[crank] = 2.0
    same = fd.simulate(rm, q0, v0, t2, const, method="rk4", step=1e-3)
    passive = fd.simulate(rm, q0, v0, t2, method="rk4", step=1e-3)
    assert len(seen) >= 4 * 200
    np.testing.assert_allclose(driven.q, same.q, atol=1e-14)
    assert driven.q[-1, crank] - passive.q[-1, crank] > 0.05
    # the work done by the torque is the energy gained
    gain = fd.loop_energy(rm, d, driven.q[-1], driven.v[-1]) - E0
    assert gain == pytest.approx(2.0 * (driven.q[-1, crank] - q0[crank]), rel=1e-5)


def test_controller_and_loop_data_keep_the_model_alive():
    m = fd.load_closed_link_urdf(MODELS / "four_bar.urdf")
    alive = weakref.ref(m)
    pd = fd.PDController(m, flexdyn.PointToPointTrajectory([0.0], [0.1], 1.0))
    rm = fd.RigidLoopModel(m)
    del m
    gc.collect()
    assert alive() is not None  # the controller holds a C++ reference to it
    del pd
    gc.collect()
    assert alive() is None  # the RigidLoopModel copied the graph
    ralive = weakref.ref(rm)
    d = fd.RigidLoopData(rm)
    del rm
    gc.collect()
    assert ralive() is not None
    del d
    gc.collect()
    assert ralive() is None


# ---- errors ------------------------------------------------------------------------------------------

def test_urdf_loop_joint_with_a_missing_link():
    text = (MODELS / "four_bar.urdf").read_text()
    bad = text.replace('<parent link="rocker_link"/>\n    <child link="coupler"/>\n    <origin xyz="0.3 0 0"/>',
                       '<parent link="rocker_lnk"/>\n    <child link="coupler"/>\n    <origin xyz="0.3 0 0"/>')
    assert bad != text
    with pytest.raises(flexdyn.UrdfError, match=r"bad\.urdf:\d+.*coupler_rocker.*rocker_lnk|bad\.urdf:\d+.*rocker_lnk.*coupler_rocker") as e:
        fd.load_closed_link_urdf_string(bad, "bad.urdf")
    assert isinstance(e.value, flexdyn.ModelError)
    with pytest.raises(flexdyn.UrdfError, match="cannot open"):
        fd.load_closed_link_urdf("/nope/closed.urdf")


def test_unreachable_closure_raises_loop_closure_error():
    rm = fd.RigidLoopModel(build_four_bar(b=0.05))  # the coupler cannot reach the rocker
    d = rm.create_data()
    with pytest.raises(fd.LoopClosureError, match="coupler_rocker.*cannot close|cannot close.*coupler_rocker") as e:
        fd.assemble(rm, d, np.zeros(3))
    assert isinstance(e.value, flexdyn.Error) and not isinstance(e.value, ValueError)
    # a parallelogram folded flat: the passive rates are not determined
    par = fd.RigidLoopModel(build_four_bar(a=0.2, b=0.4, c=0.2, d=0.4))
    pd = par.create_data()
    with pytest.raises(fd.LoopClosureError, match="singular"):
        fd.assemble_velocity(par, pd, np.zeros(3), [1.0])


def test_graph_and_builder_errors():
    m = fd.ClosedLinkModel()
    with pytest.raises(flexdyn.ModelError, match="link 'l'.*mass"):
        m.add_link("l", -1.0, [0, 0, 0], np.eye(3))
    with pytest.raises(flexdyn.ModelError, match="triangle"):
        m.add_link("l", 1.0, [0, 0, 0], np.diag([1.0, 1.0, 5.0]))
    with pytest.raises(flexdyn.ArgumentError, match=r"inertia must have shape \(3, 3\), got \(2, 2\)"):
        m.add_link("l", 1.0, [0, 0, 0], np.eye(2))
    link = m.add_link("l", 1.0, [0, 0, 0], np.eye(3))
    p = params(1.0, 0.0, 1.0, 0.0, "passive")
    with pytest.raises(flexdyn.ModelError, match="joint 'j'.*out of range"):
        m.add_joint("j", 0, 7, params=p)
    with pytest.raises(flexdyn.ModelError, match="no link named 'nope'"):
        m.add_joint("j", 0, "nope", params=p)
    m.add_link("floating", 1.0, [0, 0, 0], np.eye(3))
    m.add_joint("j", 0, link, params=p)
    with pytest.raises(flexdyn.ModelError, match="'floating'.*not connected"):
        m.validate()
    with pytest.raises(flexdyn.ModelError, match="'floating'.*not connected"):
        fd.RigidLoopModel(m)
    with pytest.raises(flexdyn.ArgumentError, match="no joint named 'x'"):
        m.joint_index("x")
    with pytest.raises(flexdyn.ArgumentError, match="not a rotation"):
        m.add_frame("f", link, np.diag([2.0, 1.0, 1.0, 1.0]))


def test_wrong_sizes_raise_argument_errors(four_bar, rigid):
    rm, d = rigid
    x = fd.ClosedLinkState(four_bar)
    with pytest.raises(flexdyn.ArgumentError, match="closed_link_dynamics: u has size 2, expected 1"):
        fd.closed_link_dynamics(four_bar, fd.ClosedLinkData(four_bar), x, np.zeros(2))
    seed = fd.load_closed_link_urdf(MODELS / "seed_closed_link_3dof.urdf")
    with pytest.raises(flexdyn.ArgumentError, match="does not match the model"):
        fd.closed_link_dynamics(seed, fd.ClosedLinkData(seed), x, np.zeros(3))
    with pytest.raises(flexdyn.ArgumentError, match="data was not created for this model"):
        fd.closed_link_dynamics(four_bar, fd.ClosedLinkData(seed), x, [0.0])
    with pytest.raises(flexdyn.ArgumentError, match=r"ClosedLinkState.r: r must have shape \(4, 3\), got \(3, 3\)"):
        x.r = [np.zeros(3)] * 3
    with pytest.raises(flexdyn.ArgumentError, match="ClosedLinkState.v: v is not an array of numbers.*inhomogeneous"):
        x.v = [np.zeros(3), np.zeros(2), np.zeros(3), np.zeros(3)]
    with pytest.raises(flexdyn.ArgumentError, match="entry 2 is not a rotation"):
        x.R = [np.eye(3), np.eye(3), 2 * np.eye(3), np.eye(3)]
    with pytest.raises(flexdyn.ArgumentError, match="theta has size 3, expected 1"):
        x.theta = np.zeros(3)
    with pytest.raises(flexdyn.ArgumentError, match="q and v have sizes 5 and 19, expected 22 and 19"):
        fd.unpack_closed_link_state(four_bar, np.zeros(5), np.zeros(19))
    with pytest.raises(flexdyn.ArgumentError, match="assemble: q_guess has size 2, expected 3"):
        fd.assemble(rm, d, np.zeros(2))
    with pytest.raises(flexdyn.ArgumentError, match="v_actuated has size 2, expected 1"):
        fd.assemble_velocity(rm, d, np.zeros(3), np.zeros(2))
    with pytest.raises(flexdyn.ArgumentError, match="loop_energy: v has size 1, expected 3"):
        fd.loop_energy(rm, d, np.zeros(3), np.zeros(1))
    with pytest.raises(flexdyn.ArgumentError, match="loop_bias_acceleration: v has size 4"):
        fd.loop_bias_acceleration(rm, d, np.zeros(3), np.zeros(4))
    with pytest.raises(flexdyn.ArgumentError, match="tolerance must be positive"):
        fd.assemble(rm, d, np.zeros(3), tolerance=-1.0)
    with pytest.raises(flexdyn.ArgumentError, match="data was not created for this model"):
        fd.loop_residual(fd.RigidLoopModel(seed), d, np.zeros(5))
    with pytest.raises(flexdyn.ArgumentError, match="frame index 3 out of range"):
        fd.closed_link_frame_placement(four_bar, x, 3)
    with pytest.raises(flexdyn.ArgumentError, match="joint index 9 out of range"):
        rm.dof(9)
    with pytest.raises(flexdyn.ArgumentError, match="trajectory has 2 joints, the ClosedLinkModel 1 motors"):
        fd.PDController(four_bar, flexdyn.PointToPointTrajectory([0, 0], [1, 1], 1.0))
    pd = fd.PDController(four_bar, flexdyn.PointToPointTrajectory([0.0], [1.0], 1.0))
    with pytest.raises(flexdyn.ArgumentError, match="kp has size 2, expected 1"):
        pd.kp = [1.0, 2.0]
    seed_x0 = fd.ClosedLinkState(seed)
    with pytest.raises(flexdyn.ArgumentError, match="controller was made for another model"):
        fd.simulate(seed, seed_x0, [0.0, 1e-3], pd)


def test_simulation_errors(four_bar, rigid):
    rm, d = rigid
    x0 = fd.undeformed_closed_link_state(rm, d, assembled(rm, d, 0.4))
    t = [0.0, 1e-3]
    with pytest.raises(flexdyn.ArgumentError, match="u returned by the controller has size 2, expected 1"):
        fd.simulate(four_bar, x0, t, lambda time, q, v: np.zeros(2))
    with pytest.raises(ZeroDivisionError):
        fd.simulate(four_bar, x0, t, lambda time, q, v: 1 / 0)
    with pytest.raises(flexdyn.ArgumentError, match="controller"):
        fd.simulate(four_bar, x0, t, 42)
    with pytest.raises(flexdyn.ArgumentError, match="simulate: q0 has size 3, expected 22"):
        fd.simulate(four_bar, np.zeros(3), np.zeros(19), t)
    with pytest.raises(flexdyn.ArgumentError, match="unknown integration method"):
        fd.simulate(four_bar, x0, t, method="euler")
    with pytest.raises(flexdyn.ArgumentError, match="backlash.events"):
        fd.simulate(four_bar, x0, t, backlash_events=True)
    with pytest.raises(flexdyn.SimulationError, match="CV_TOO_MUCH_WORK"):
        fd.simulate(four_bar, x0, [0.0, 1.0], max_steps=3)
    with pytest.raises(flexdyn.ArgumentError, match="simulate: q0 has size 2, expected 3"):
        fd.simulate(rm, np.zeros(2), np.zeros(3), t)
    with pytest.raises(flexdyn.ArgumentError, match="u returned by the controller has size 1, expected 3"):
        fd.simulate(rm, assembled(rm, d, 0.4), np.zeros(3), t, lambda time, q, v: [1.0])


def test_parallel_arm_measures_and_optimum():
    """The redundant parallel-driven 3-DOF arm from Python: the motor-space Jacobian's Yoshikawa
    measure equals the Cauchy-Binet closed form of absolute link angles, its autodiff gradient
    equals differences through the assembly, and the optimiser keeps the end-effector in place."""
    g = flexdyn.load_closed_link_urdf(MODELS / "parallel_3dof.urdf")
    rm = flexdyn.RigidLoopModel(g)
    d = flexdyn.RigidLoopData(rm)
    L = (0.5, 0.4, 0.25)

    def assembled(m):
        q = np.zeros(rm.nq)
        vals = {"motor1": m[0], "motor2": m[1], "crank2_rod2": m[0] - m[1], "elbow": m[1] + np.pi - m[0],
                "motor3": m[2], "crank3_rod3": m[0] - m[2], "bell_pivot": m[2] - m[0],
                "bell_rod4": m[1] + np.pi - m[2], "wrist": m[2] - m[1] - np.pi}
        for name, v in vals.items():
            if rm.dof(name) >= 0:
                q[rm.dof(name)] = v
        return flexdyn.assemble(rm, d, q).q

    motors = np.array([0.8, 2.6, 0.4])
    q = assembled(motors)
    phi = [motors[0], motors[1] + np.pi, motors[2]]
    w2 = sum((L[i] * L[j] * np.sin(phi[i] - phi[j])) ** 2 for i in range(3) for j in range(i + 1, 3))
    Ja = flexdyn.task_jacobian(rm, d, q, task=[0, 2])
    assert np.isclose(flexdyn.manipulability(Ja), np.sqrt(w2), rtol=1e-9)
    grad = flexdyn.manipulability_gradient(rm, d, q, task=[0, 2])
    h = 1e-6
    fd = [(flexdyn.manipulability(flexdyn.task_jacobian(rm, d, assembled(motors + h * e), task=[0, 2])) -
           flexdyn.manipulability(flexdyn.task_jacobian(rm, d, assembled(motors - h * e), task=[0, 2]))) / (2 * h)
          for e in np.eye(3)]
    assert np.allclose(grad, fd, rtol=1e-5, atol=1e-8)
    opt = flexdyn.optimize_redundant_configuration(rm, d, q, task=[0, 2])
    assert opt["measure"] > opt["initial_measure"]
    tree = rm.tree
    td = tree.create_data()
    flexdyn.forward_kinematics(tree, td, q)
    p0 = flexdyn.frame_placement(tree, td, rm.frame[g.frame_index("end_effector")])[:3, 3]
    flexdyn.forward_kinematics(tree, td, opt["q"])
    p1 = flexdyn.frame_placement(tree, td, rm.frame[g.frame_index("end_effector")])[:3, 3]
    assert np.allclose(p0[[0, 2]], p1[[0, 2]], atol=1e-9)


# ---- the rotors of the rigid loops ------------------------------------------------------------

def rotor_terms(g, rm):
    """Per tree dof, from the graph's joint parameters: N^2 I_a (reflected inertia) and N^2 c (damping)."""
    inertia, damping = np.zeros(rm.nv), np.zeros(rm.nv)
    for j in g.joints:
        if j.active:
            p, a = j.params, np.asarray(j.axis)
            inertia[rm.dof(j.name)] = p.gear_ratio ** 2 * a @ np.asarray(p.rotor_inertia) @ a
            damping[rm.dof(j.name)] = p.gear_ratio ** 2 * p.rotor_damping
    return inertia, damping


@pytest.mark.parametrize("file", ["four_bar.urdf", "seed_closed_link_3dof.urdf", "parallel_3dof.urdf"])
def test_undeformed_closed_link_energy_equals_loop_energy_with_rotors(file):
    g = fd.load_closed_link_urdf(MODELS / file)
    rm = fd.RigidLoopModel(g)
    d = rm.create_data()
    inertia, damping = rotor_terms(g, rm)
    np.testing.assert_allclose(rm.tree.armature, inertia, rtol=1e-15)
    np.testing.assert_allclose(rm.rotor_damping, damping, rtol=1e-15)
    if file == "parallel_3dof.urdf":
        q = ParallelArm(file).configuration([0.3, 0.5, 0.1])
    else:
        q = fd.assemble(rm, d, np.array([0.4, -0.5, 1.6]) if file == "four_bar.urdf" else np.zeros(rm.nq)).q
    rng = np.random.default_rng(2)
    v = fd.assemble_velocity(rm, d, q, rng.uniform(-1, 1, len(rm.actuated)))
    x = fd.undeformed_closed_link_state(rm, d, q, v)
    E_rigid = fd.loop_energy(rm, d, q, v)
    E_compliant = fd.closed_link_energy(g, fd.ClosedLinkData(g), x)
    assert 0.5 * v @ (inertia * v) > 1e-3  # the rotors carry energy
    assert abs(E_compliant - E_rigid) < 1e-10 * (1 + abs(E_rigid))


def test_parallel_inverse_dynamics_includes_the_rotors():
    """u = G^T (rnea of the bare tree + N^2 I_a a + N^2 c v) on the seed's closed-link arm, with the rotor
    terms computed here from the graph's joint parameters (G: the loop velocity map)."""
    g = fd.load_closed_link_urdf(MODELS / "seed_closed_link_3dof.urdf")
    rm = fd.RigidLoopModel(g)
    d = rm.create_data()
    inertia, damping = rotor_terms(g, rm)
    assert inertia.max() > 10  # N^2 I_a of the seed's arm: 14-25 kg m^2
    bare = rm.tree
    bare.armature = np.zeros(rm.nv)
    rng = np.random.default_rng(5)
    for _ in range(3):
        qa, va, aa = rng.uniform(-0.3, 0.3, 3), rng.uniform(-1, 1, 3), rng.uniform(-2, 2, 3)
        u = fd.loop_inverse_dynamics(rm, d, np.zeros(rm.nq), qa, va, aa)
        q, v, a = d.q, d.v, d.ddq
        G = fd.loop_velocity_map(rm, d, q)
        tau = fd.rnea(bare, bare.create_data(), q, v, a) + inertia * a + damping * v
        np.testing.assert_allclose(u, G.T @ tau, rtol=1e-9, atol=1e-9 * np.abs(tau).max())
        # and the constrained forward dynamics under those torques gives the actuated accelerations back
        tau_tree = np.zeros(rm.nv)
        tau_tree[rm.actuated] = u
        back = fd.constrained_forward_dynamics(rm, d, q, v, tau_tree)
        np.testing.assert_allclose(back[rm.actuated], aa, rtol=1e-8, atol=1e-8)
