"""Compliant joints from Python: the seed arm from URDF, static deflection, inverse/forward
dynamics consistency, energy balance, errors."""
import numpy as np
import pytest

import flexdyn
from conftest import MODELS


@pytest.fixture(scope="module")
def seed_arm():
    return flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf")


def test_seed_arm_loads_with_table_8_2(seed_arm):
    cm = seed_arm
    assert cm.compliant_joints == [f"joint{i}" for i in range(1, 7)]
    assert (cm.nq, cm.nv, cm.nu) == (6 * 8, 6 * 7, 6)
    p = cm.params("joint2")
    assert p.gear_ratio == 60 and p.drive == "gear"
    np.testing.assert_allclose(np.diag(p.K_t), 1.26e7)
    assert p.kp == pytest.approx(62.2) and p.kv == pytest.approx(31.7)


def test_static_deflection_and_holding_torques(seed_arm):
    cm = seed_arm
    q = np.array([0.3, -0.5, 0.8, 0.2, -0.4, 0.1])
    res = flexdyn.static_deflection(cm, q)
    assert res.iterations <= 6
    rigid = cm.rigid
    g = flexdyn.generalized_gravity(rigid, rigid.create_data(), q)
    np.testing.assert_allclose(60 * res.u, g, rtol=2e-2, atol=1e-2)  # stiff joints: near rigid (deflection moves the arm)
    cd = cm.create_data()
    a = flexdyn.compliant_forward_dynamics(cm, cd, res.q, np.zeros(cm.nv), res.u)
    assert np.abs(a).max() < 1e-6  # an equilibrium
    fp = flexdyn.static_deflection(cm, q, method="fixed_point", max_iterations=200)
    np.testing.assert_allclose(fp.q, res.q, atol=1e-9)


def test_inverse_then_forward_dynamics_reproduces_the_motion(seed_arm):
    cm = seed_arm
    cd = cm.create_data()
    rng = np.random.default_rng(0)
    qr = flexdyn.random_configuration(cm.rigid, 1)
    q = cm.undeformed_configuration(qr)
    v = cm.undeformed_velocity(qr, rng.normal(size=6))
    qdd = rng.normal(size=6)
    u, ddq = flexdyn.compliant_inverse_dynamics(cm, cd, q, v, qdd)
    ddq_fd = flexdyn.compliant_forward_dynamics(cm, cd, q, v, u)
    np.testing.assert_allclose(ddq_fd, ddq, rtol=1e-7, atol=1e-6)
    aug = cm.augmented
    for i in range(1, 7):
        assert ddq_fd[aug.idx_v[cm.rotor_joint[i] - 1]] == pytest.approx(60 * qdd[i - 1], rel=1e-8)


def test_energy_balance_reports(seed_arm):
    cm = seed_arm
    cd = cm.create_data()
    q = cm.undeformed_configuration(np.zeros(6))
    e = flexdyn.compliant_energy(cm, cd, q, np.zeros(cm.nv), np.zeros(6))
    assert e["kinetic"] == 0 and e["elastic"] == 0 and e["dissipation"] == 0
    assert e["total"] == pytest.approx(e["gravity"])


def test_compliance_errors():
    rigid = flexdyn.load_urdf(MODELS / "planar_2r.urdf")
    p = flexdyn.CompliantJointParams.isotropic(1e5, 0, 1e3, 0)
    with pytest.raises(flexdyn.ModelError, match="needs the rotor.s inertia, and none is given"):
        flexdyn.CompliantModel(rigid, {"shoulder": p})
    p.rotor_inertia = 0.01 * np.eye(3)
    p.backlash = -1
    with pytest.raises(flexdyn.ModelError, match="joint 'shoulder': backlash must be finite and >= 0"):
        flexdyn.CompliantModel(rigid, {"shoulder": p})
    with pytest.raises(ValueError, match="backlash_law must be"):
        p.backlash_law = "sticky"
    with pytest.raises(flexdyn.ArgumentError, match="no joint named 'knee'"):
        flexdyn.CompliantModel(rigid, {"knee": p})
    p.backlash = 0
    cm = flexdyn.CompliantModel(rigid, {"shoulder": p})
    with pytest.raises(flexdyn.ConvergenceError, match="did not converge in 1 iterations"):
        flexdyn.static_deflection(cm, [0.3, 0.2], max_iterations=1)
    q = cm.undeformed_configuration([0.0, 0.0])
    q[0] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        flexdyn.compliant_forward_dynamics(cm, cm.create_data(), q, np.zeros(cm.nv), np.zeros(cm.nu))


def _friction_arm():
    """The seed arm with Coulomb rotor friction and Stribeck bearing friction on joints 2 and 3."""
    cm = flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf")
    spec = {}
    for name in cm.compliant_joints:
        p = cm.params(name)
        if name in ("joint2", "joint3"):
            p.rotor_friction = flexdyn.FrictionLaw.coulomb_viscous(0.05, 1e-4)
            p.joint_friction = flexdyn.FrictionLaw.stribeck(2.0, 3.0, 0.05)
            p.friction_epsilon = 1e-2
        spec[name] = p
    return flexdyn.CompliantModel(cm.rigid, spec)


def test_rotor_and_joint_friction_from_python():
    cm = _friction_arm()
    p = cm.params("joint2")
    assert p.rotor_friction.kind == "coulomb" and p.joint_friction.breakaway == pytest.approx(3.0)
    assert p.friction_epsilon == 1e-2
    cd = cm.create_data()
    rng = np.random.default_rng(3)
    qr = rng.uniform(-1, 1, 6)
    q, v = cm.undeformed_configuration(qr), cm.undeformed_velocity(qr, rng.normal(size=6))
    e = flexdyn.compliant_energy(cm, cd, q, v, np.zeros(6))
    # friction adds its positive share to what the dampers dissipate without it
    plain = flexdyn.load_compliant_urdf(MODELS / "seed_elbow_6dof.urdf")
    e0 = flexdyn.compliant_energy(plain, plain.create_data(), q, v, np.zeros(6))
    assert e["friction"] > 0 and e0["friction"] == 0
    assert e["dissipation"] == pytest.approx(e0["dissipation"] + e["friction"], rel=1e-12)
    assert e["total"] == pytest.approx(e0["total"], rel=1e-12)
    # the rotor friction torque is the law's, regularised: compare with the arm without friction
    tau_f = flexdyn.compliant_generalized_forces(cm, cd, q, v, np.zeros(6))
    tau_0 = flexdyn.compliant_generalized_forces(plain, plain.create_data(), q, v, np.zeros(6))
    iv = cm.augmented.idx_v[cm.rotor_joint[2] - 1]
    law = p.rotor_friction
    assert tau_f[iv] - tau_0[iv] == pytest.approx(-law.level(abs(v[iv])) * np.tanh(v[iv] / 1e-2) - 1e-4 * v[iv], rel=1e-9)
    with pytest.raises(flexdyn.ModelError, match="LuGre"):
        p.joint_friction = flexdyn.FrictionLaw.lugre(1.0, 2.0, 0.1, 1e4, 10.0)
        flexdyn.CompliantModel(cm.rigid, {"joint2": p})


def test_linearize_the_exact_compliant_model_with_friction():
    cm = _friction_arm()
    cd = cm.create_data()
    rng = np.random.default_rng(4)
    qr = rng.uniform(-1, 1, 6)
    q = flexdyn.integrate(cm.augmented, cm.undeformed_configuration(qr), 1e-4 * rng.normal(size=cm.nv))
    v = cm.undeformed_velocity(qr, 0.3 * rng.normal(size=6)) + 1e-3 * rng.normal(size=cm.nv)
    u = rng.normal(size=6)
    A, B, C, D = flexdyn.linearize(cm, q, v, u)
    n = cm.nv
    assert A.shape == (2 * n, 2 * n) and B.shape == (2 * n, 6) and np.array_equal(C, np.eye(2 * n)) and not D.any()
    np.testing.assert_array_equal(A[:n, n:], np.eye(n))

    def accel(xi, vv, uu):
        return np.asarray(flexdyn.compliant_forward_dynamics(cm, cd, flexdyn.integrate(cm.augmented, q, xi), vv, uu))

    h = 1e-7
    cols = []
    for c in range(2 * n + 6):
        dx, dv, du = np.zeros(n), np.zeros(n), np.zeros(6)
        (dx if c < n else dv if c < 2 * n else du)[c % n if c < 2 * n else c - 2 * n] = h
        cols.append((accel(dx, v + dv, u + du) - accel(-dx, v - dv, u - du)) / (2 * h))
    J = np.array(cols).T
    scale = np.abs(J).max()
    assert np.abs(A[n:] - J[:, :2 * n]).max() < 1e-5 * scale
    assert np.abs(B[n:] - J[:, 2 * n:]).max() < 1e-5 * (1 + np.abs(J[:, 2 * n:]).max())


def test_static_deflection_brings_loaded_joints_across_their_backlash_gaps():
    """Cases 20 and 31 of the tolerance Monte-Carlo on the exact model: loaded joints start inside
    their gaps (undeformed), where the axial stiffness is zero; the Jacobian of the same robot
    without clearances carries them across (before, Newton stalled with 102 N m left at joint 3).
    The arm held at the result does not accelerate, and its tool is where the small-deformation
    model's balance puts it."""
    from flexdyn.experiments import tolerance_monte_carlo as M
    from flexdyn.experiments.seed_ch8 import Q0

    cases = M.design(120, 2026)
    for idx in (20, 31):
        c = cases.iloc[idx]
        sm = M.arm([c[f"k{j}"] for j in range(1, 7)], [c[f"b{j}"] for j in range(1, 7)])
        cm = sm.compliant
        rest = flexdyn.static_deflection(cm, Q0)
        assert rest.iterations <= 10
        a = flexdyn.compliant_forward_dynamics(cm, cm.create_data(), rest.q, np.zeros(cm.nv), rest.u)
        assert np.abs(a).max() < 1e-5
        small = flexdyn.static_deflection(sm, Q0)
        q_small, _ = flexdyn.small_to_exact_state(sm, small.q, np.zeros(sm.nx))
        tool = flexdyn.end_effector_error(cm, rest.q, "tool")["actual"][:3, 3]
        tool_small = flexdyn.end_effector_error(cm, q_small, "tool")["actual"][:3, 3]
        # x and z: joint 1 (the vertical axis) carries no load, so any angle in its gap balances, and
        # the two formulations rest it at different places (that turns the tool about z, along y)
        assert abs(tool[0] - tool_small[0]) < 5e-6 and abs(tool[2] - tool_small[2]) < 5e-6
