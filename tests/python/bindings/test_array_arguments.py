"""Every array argument of every public binding, in every dtype, byte order and layout: converted
to the same numbers or refused with flexdyn.ArgumentError (docs/python.md#array-arguments).

ENTRIES is the one list of the public functions, methods, constructors and property setters that
take arrays, each with canonical float64 C-contiguous arguments. For every array argument of every
entry the test generates the variants of VARIANTS and checks that the call either

- gives the result of the canonical call with the same numbers (the argument as a float64
  C-contiguous array of the variant's values: the canonical argument itself for the layouts,
  its float32 rounding for float32, its rounding for int64) to 1e-12, or raises what that call
  raises, or
- raises flexdyn.ArgumentError whose message names the argument,

and that the variants that are not real arrays of the right shape (complex, object, strings,
bytes, long double, wrong shape, one dimension too many, 0-d, None) raise ArgumentError. Another
exception type, or different numbers, fails. test_the_table_lists_every_public_name_taking_arrays
keeps ENTRIES complete: every public callable, class, method and property setter of flexdyn whose
signature has an array argument (numpy.typing.ArrayLike) is in ENTRIES with all of them, and every
other one is in EXCLUDED with the reason it takes none."""
import functools
import inspect
import re
import types

import numpy as np
import pytest

import flexdyn
from conftest import MODELS

# ---- the models the entries run on (built once) --------------------------------------------------


@functools.lru_cache(maxsize=None)
def rigid():
    m = flexdyn.load_urdf(MODELS / "planar_2r.urdf")
    return m, m.create_data()


def fresh_rigid():
    return flexdyn.load_urdf(MODELS / "planar_2r.urdf")


def contact_model():
    """The planar 2R arm's tool as a point contact against a plane far below (open) and one
    through its start position (touching), for the contact entries."""
    cm = flexdyn.ContactModel(rigid()[0])
    cm.add_contact("far", "tool", normal=[0, 0, 1], offset=-10.0, friction=0.5)
    return cm


def joint_params():
    p = flexdyn.CompliantJointParams.isotropic(2e4, 2.0, 1e3, 0.5)
    p.rotor_inertia = np.diag([1e-4, 2e-4, 1e-4])  # the planar arm turns about y
    p.gear_ratio = 10.0
    p.kp, p.kv, p.motor_constant = 20.0, 1.0, 1.0
    return p


@functools.lru_cache(maxsize=None)
def compliant():
    """The planar 2R arm with both joints compliant (gear drive): small and fast."""
    c = flexdyn.CompliantModel(rigid()[0], {"shoulder": joint_params(), "elbow": joint_params()})
    return c, c.create_data()


@functools.lru_cache(maxsize=None)
def small():
    s = flexdyn.SmallDeformationModel(compliant()[0])
    return s, s.create_data()


@functools.lru_cache(maxsize=None)
def closed():
    g = flexdyn.load_closed_link_urdf(MODELS / "four_bar.urdf")
    return g, flexdyn.ClosedLinkData(g)


@functools.lru_cache(maxsize=None)
def closed_state():
    """An undeformed state of the four-bar at crank angle 0.6 (through the rigid loop)."""
    g = closed()[0]
    rm = flexdyn.RigidLoopModel(g)
    d = rm.create_data()
    q = np.zeros(rm.nq)
    q[rm.dof("crank")] = 0.6
    q = flexdyn.assemble(rm, d, q + 0.3).q
    return flexdyn.undeformed_closed_link_state(rm, d, q, np.full(rm.nv, 0.0))


@functools.lru_cache(maxsize=None)
def loop():
    """The redundant parallel-driven 3-DOF arm as a rigid loop, and an assembled configuration."""
    rm = flexdyn.RigidLoopModel(flexdyn.load_closed_link_urdf(MODELS / "parallel_3dof.urdf"))
    d = rm.create_data()
    m = (0.8, 2.6, 0.4)
    vals = {"motor1": m[0], "motor2": m[1], "crank2_rod2": m[0] - m[1], "elbow": m[1] + np.pi - m[0],
            "motor3": m[2], "crank3_rod3": m[0] - m[2], "bell_pivot": m[2] - m[0],
            "bell_rod4": m[1] + np.pi - m[2], "wrist": m[2] - m[1] - np.pi}
    q = np.zeros(rm.nq)
    for name, v in vals.items():
        if rm.dof(name) >= 0:
            q[rm.dof(name)] = v
    q = flexdyn.assemble(rm, d, q).q
    v = flexdyn.assemble_velocity(rm, d, q, np.linspace(0.3, -0.2, len(rm.actuated)))
    return rm, d, q, v


def _placement4(angle, p):
    """A 4x4 placement: a rotation by `angle` about z, then p."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, p[0]], [s, c, 0, p[1]], [0, 0, 1, p[2]], [0, 0, 0, 1.0]])


def cal_robot():
    return flexdyn.calibration.DHRobot([(0.1, 0.2, 0.3, 0.4), (0.0, 0.1, 0.2, -0.5)])


def cal_robot_fingerprint(r):
    return [r.rows, r.base, r.tool]


def cal_compliance(masses=(1.0, 0.5), coms=((-0.1, 0.0, 0.0), (0.0, 0.02, -0.1)), inertias=None,
                   axial_stiffness=(800.0, 900.0), tilt_stiffness=(4000.0, 5000.0), payload_com=None, gravity=None):
    return flexdyn.calibration.DHCompliance(masses, coms, inertias, axial_stiffness=axial_stiffness,
                                            tilt_stiffness=tilt_stiffness, payload_mass=0.2, payload_com=payload_com,
                                            gravity=gravity)


def cal_compliance_fingerprint(c):
    return [c.axial_stiffness, c.tilt_stiffness, c.masses, flexdyn.calibration.deflected_pose(cal_robot(), c, [0.3, -0.4])]


def cal_samples():
    return np.column_stack([np.linspace(-1, 1, 6), np.cos(np.arange(6.0))])


def cal_measurements():
    r = cal_robot().with_parameters(cal_robot().parameters + np.r_[0, 0, 1e-3, 0, 0, 0, 0, -1e-3, 0, 0, np.zeros(12)])
    return np.array([r.pose(q)[:3, 3] for q in cal_samples()])


@functools.lru_cache(maxsize=None)
def drivetrain():
    """Two inertias geared through a spring, a DC motor and a torque input; Coulomb friction on the load."""
    d = flexdyn.DrivetrainModel("pair")
    d.add_inertia("rotor", 0.01, flexdyn.FrictionLaw.coulomb_viscous(0.0, 0.02))
    d.add_inertia("load", 0.2, flexdyn.FrictionLaw.coulomb_viscous(0.05))
    d.add_coupling("shaft", "rotor", "load", stiffness=50.0, damping=0.3, ratio=4.0)
    d.add_motor("m", "rotor", resistance=1.5, torque_constant=0.2, back_emf=0.2)
    d.add_torque_input("tau", "load")
    return d


def ekf_arrays():
    return dict(H=np.eye(4)[:2], Q=np.diag(vec(4, 1e-3, 2e-3)), R=np.diag(vec(2, 1e-4, 2e-4)), x0=vec(4, 0.01, 0.02),
                P0=np.diag(vec(4, 1e-2, 2e-2)))


def drivetrain_ekf(H, Q, R, x0, P0):
    return flexdyn.ExtendedKalmanFilter.drivetrain(drivetrain(), H, Q, R, x0, P0, 0.01)


def vec(n, start=0.3, stop=-0.7):
    return np.linspace(start, stop, n)


def rotation(angle=0.4, axis=(0.36, 0.48, 0.8)):
    """A 3x3 rotation (Rodrigues), not axis-aligned."""
    k = np.asarray(axis) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def placement(angle=0.4, p=(0.1, -0.2, 0.3)):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = rotation(angle), p
    return T


def rigid_fingerprint(m):
    """Numbers that depend on every part of a Model built by hand: placements and the mass matrix."""
    d = m.create_data()
    q = vec(m.nq, 0.2, -0.4) if m.nq else np.zeros(0)
    flexdyn.forward_kinematics(m, d, q)
    return [np.array(T) for T in d.oMf] + ([flexdyn.crba(m, d, q)] if m.nv else [])


def closed_fingerprint(g):
    return ([np.array(x) for x in (g.gravity,)] + [np.array(l.inertia) for l in g.links] +
            [np.array(f.placement) for f in g.frames] + [np.array(j.frame_ir) for j in g.joints] +
            [np.array(j.frame_it) for j in g.joints] + [np.array(j.axis) for j in g.joints])


def state_fingerprint(x):
    return [np.array(getattr(x, k)) for k in ("r", "v", "w", "R", "theta", "theta_dot")]


def result_numbers(r):
    """The numbers of a result (arrays, tuples, dicts, flexdyn result objects) as a flat list."""
    if isinstance(r, (list, tuple)):
        return [y for x in r for y in result_numbers(x)]
    if isinstance(r, dict):
        return [y for k in sorted(r) for y in result_numbers(r[k])]
    if isinstance(r, (flexdyn.StaticDeflectionResult, flexdyn.AssemblyResult)):
        return result_numbers([r.q, r.iterations, r.residual])
    if isinstance(r, flexdyn.SimulationResult):
        return result_numbers([r.t, r.q, r.v, r.u])
    if isinstance(r, flexdyn.ClosedLinkState):
        return result_numbers(state_fingerprint(r))
    if isinstance(r, flexdyn.ClosedLinkData):
        return result_numbers(r.as_dict())
    if isinstance(r, flexdyn.Trajectory):
        return result_numbers([r(t) for t in (-0.1, 0.3, 0.55, 2.0)])
    if r is None:
        return []
    return [np.array(r, dtype=float)]  # a copy: some results are views into flexdyn objects


# ---- the table ---------------------------------------------------------------------------------

class Entry:
    """A public name taking arrays. name: 'function', 'Class.method', 'Class' (the constructor) or
    'Class.attribute' (a property setter); overload: a text of the overload's signature when the
    name has several (e.g. the model's class); arrays: argument name -> canonical value; call:
    f(**arrays) -> result; free: arguments of any length (no 'one entry too many' variant);
    extra: array arguments the signature types as object (a controller's constant inputs, a task's
    rows, a density's direction), varied as well; optional: arguments for which None is a value
    (no 'none' variant)."""

    def __init__(self, name, arrays, call, overload=None, free=(), extra=(), optional=(), refused=()):
        self.name, self.arrays, self.call, self.overload = name, arrays, call, overload
        self.free, self.extra, self.optional, self.refused = set(free), set(extra), set(optional), set(refused)

    def canonical(self):
        """The canonical arguments (without those the name always refuses)."""
        return {k: v for k, v in self.arrays.items() if k not in self.refused}

    @property
    def id(self):
        return self.name + (f"[{self.overload}]" if self.overload else "")


def _options():
    return dict(method="rk4", step=2e-4)


def entries():
    m, d = rigid()
    c, cd = compliant()
    s, sd = small()
    g, gd = closed()
    rm, rd, lq, lv = loop()
    nq, nv = m.nq, m.nv
    fext = np.linspace(-1, 1, 6 * m.njoints).reshape(m.njoints, 6)
    cq = compliant()[0].undeformed_configuration(vec(2))
    cq = cq + 1e-3 * np.sin(np.arange(c.nq))  # deformed, quaternions no longer unit: normalised below
    cq = flexdyn.normalize(c.augmented, cq)
    cv = vec(c.nv, 0.1, -0.2)
    sx = s.undeformed_state(vec(2)) + 1e-4 * np.cos(np.arange(s.nx))
    sxd = vec(s.nx, 0.01, -0.02)
    gq, gv = flexdyn.pack_closed_link_state(g, closed_state())
    na = len(rm.actuated)
    N = 5
    Q, V, A = (np.linspace(-0.5, 0.5, N * nq).reshape(N, nq), np.linspace(0.2, -0.3, N * nv).reshape(N, nv),
               np.linspace(1, -1, N * nv).reshape(N, nv))
    t = np.linspace(0.0, 0.01, 3)
    traj = flexdyn.PointToPointTrajectory(np.zeros(2), vec(2), 1.0)
    pd = flexdyn.PDController(c, traj)
    params = flexdyn.CompliantJointParams()
    state = flexdyn.ClosedLinkState(g)
    setter_model, setter_closed = fresh_rigid(), flexdyn.load_closed_link_urdf(MODELS / "four_bar.urdf")
    L1 = g.nlinks + 1
    ctm = contact_model()
    ctd = ctm.create_data()
    # output following: the arm's second joint tracks a ramp, its tool off the far plane (no stance)
    ofc_C, ofc_S = np.array([[0.0, 1.0]]), np.array([[0.0], [1.0]])
    ofc_traj = flexdyn.PointToPointTrajectory([0.0], [0.5], 1.0)
    ofc_phase = flexdyn.OutputPhase("p", [], ofc_C, ofc_traj)
    ofc = flexdyn.OutputFollowingController(ctm, ofc_S, [ofc_phase], np.array([4.0]), np.array([2.0]))
    ofc.set_modes(ctm, 0.0, ["open"])
    ct_res = flexdyn.simulate(ctm, vec(nq), vec(nv, 0.5, 2.0), t, None, **_options())  # for gait: no strikes

    def ofc_call(c):
        c.set_modes(ctm, 0.0, ["open"])
        return c.compute(0.01, vec(nq), vec(nv, 0.5, 2.0))

    def setter(obj, attr):
        def set_and_read(**kw):
            setattr(obj, attr, kw[attr])
            return getattr(obj, attr)
        return set_and_read

    def model_add_joint(axis, placement):
        mo = flexdyn.Model()
        j = mo.add_joint(0, "revolute", axis, placement, name="j")
        mo.append_body(j, 1.0, [0.1, 0.0, 0.0], 0.01 * np.eye(3))
        return rigid_fingerprint(mo) + [np.array(mo.joint_axes)]

    def model_append_body(com, inertia, placement):
        mo = flexdyn.Model()
        j = mo.add_joint(0, "revolute", [0.0, 0.0, 1.0], name="j")
        mo.append_body(j, 1.5, com, inertia, placement)
        return [mo.body_inertia(j)] + rigid_fingerprint(mo)

    def model_add_frame(placement):
        mo = fresh_rigid()
        mo.add_frame("extra", 1, placement)
        return rigid_fingerprint(mo)

    def closed_add_link(com, inertia):
        go = flexdyn.ClosedLinkModel()
        i = go.add_link("l", 2.0, com, inertia)
        return [go.com(i), go.links[i].inertia]

    def closed_add_joint(placement_ir, placement_it, axis):
        go = flexdyn.ClosedLinkModel()
        go.add_link("l", 2.0, [0.1, 0.0, 0.0], 0.01 * np.eye(3))
        go.add_joint("j", 0, "l", placement_ir, placement_it, params=joint_params(), axis=axis)
        return closed_fingerprint(go)

    def closed_add_frame(placement):
        go = flexdyn.ClosedLinkModel()
        go.add_link("l", 2.0, [0.1, 0.0, 0.0], 0.01 * np.eye(3))
        go.add_frame("f", "l", placement)
        return closed_fingerprint(go)

    I3 = np.array([[0.02, 0.001, 0.0], [0.001, 0.03, 0.002], [0.0, 0.002, 0.025]])
    E = Entry
    return [
        # model/: Model, Data, configurations, kinematics, Jacobians
        E("Model.add_joint", dict(axis=np.array([0.36, 0.48, 0.8]), placement=placement()), model_add_joint,
          optional=("axis", "placement")),
        E("Model.append_body", dict(com=np.array([0.1, -0.05, 0.2]), inertia=I3, placement=placement(0.7)),
          model_append_body, optional=("placement",)),
        E("Model.add_frame", dict(placement=placement()), model_add_frame, optional=("placement",)),
        *[E(f"Model.{a}", {a: vec(nq if "position" in a else nv, 1.5, 2.5)}, setter(setter_model, a))
          for a in ("lower_position_limit", "upper_position_limit", "velocity_limit", "effort_limit", "damping",
                    "friction", "armature")],
        E("Model.gravity", dict(gravity=np.array([0.1, -0.2, -9.7])), setter(setter_model, "gravity")),
        E("forward_kinematics", dict(q=vec(nq), v=vec(nv, 0.5, 2.0), a=vec(nv, 1.0, -3.0)),
          lambda q, v, a: (flexdyn.forward_kinematics(m, d, q, v, a), d.oMf, d.v, d.a)[1:], optional=("v", "a")),
        E("compute_joint_jacobians", dict(q=vec(nq)), lambda q: flexdyn.compute_joint_jacobians(m, d, q)),
        E("frame_jacobian", dict(q=vec(nq)), lambda q: flexdyn.frame_jacobian(m, d, q, "tool", "local")),
        E("integrate", dict(q=vec(nq), v=vec(nv, 0.5, 2.0)), lambda q, v: flexdyn.integrate(m, q, v)),
        E("normalize", dict(q=vec(nq)), lambda q: flexdyn.normalize(m, q)),
        # algorithm/
        E("rnea", dict(q=vec(nq), v=vec(nv, 0.5, 2.0), a=vec(nv, 1.0, -3.0), fext=fext),
          lambda q, v, a, fext: flexdyn.rnea(m, d, q, v, a, fext), optional=("fext",)),
        E("aba", dict(q=vec(nq), v=vec(nv, 0.5, 2.0), tau=vec(nv, 1.0, -3.0), fext=fext),
          lambda q, v, tau, fext: flexdyn.aba(m, d, q, v, tau, fext), optional=("fext",)),
        E("crba", dict(q=vec(nq)), lambda q: flexdyn.crba(m, d, q)),
        E("linearize", dict(q=vec(nq), v=vec(nv, 0.5, 2.0), tau=vec(nv, 1.0, -3.0)), overload="_core.Model,",
          call=lambda q, v, tau: flexdyn.linearize(m, q, v, tau)),
        E("nonlinear_effects", dict(q=vec(nq), v=vec(nv, 0.5, 2.0)), lambda q, v: flexdyn.nonlinear_effects(m, d, q, v)),
        E("generalized_gravity", dict(q=vec(nq)), lambda q: flexdyn.generalized_gravity(m, d, q)),
        E("rnea_derivatives", dict(q=vec(nq), v=vec(nv, 0.5, 2.0), a=vec(nv, 1.0, -3.0)),
          lambda q, v, a: flexdyn.rnea_derivatives(m, q, v, a)),
        E("aba_derivatives", dict(q=vec(nq), v=vec(nv, 0.5, 2.0), tau=vec(nv, 1.0, -3.0)),
          lambda q, v, tau: flexdyn.aba_derivatives(m, q, v, tau)),
        E("rnea_batch", dict(q=Q, v=V, a=A), lambda q, v, a: flexdyn.rnea_batch(m, d, q, v, a)),
        E("aba_batch", dict(q=Q, v=V, tau=A), lambda q, v, tau: flexdyn.aba_batch(m, d, q, v, tau, threads=2)),
        # compliance/, compliant/
        *[E(f"CompliantJointParams.{a}", {a: I3 * 10}, setter(params, a))
          for a in ("K_t", "B_t", "K_r", "B_r", "rotor_inertia")],
        E("CompliantModel.undeformed_configuration", dict(q_rigid=vec(2)), lambda q_rigid: c.undeformed_configuration(q_rigid)),
        E("CompliantModel.undeformed_velocity", dict(q_rigid=vec(2), v_rigid=vec(2, 0.5, 2.0)),
          lambda q_rigid, v_rigid: c.undeformed_velocity(q_rigid, v_rigid)),
        E("compliant_forward_dynamics", dict(q=cq, v=cv, u=vec(2, 0.1, 0.2)),
          lambda q, v, u: flexdyn.compliant_forward_dynamics(c, cd, q, v, u)),
        E("compliant_generalized_forces", dict(q=cq, v=cv, u=vec(2, 0.1, 0.2)),
          lambda q, v, u: flexdyn.compliant_generalized_forces(c, cd, q, v, u)),
        E("compliant_inverse_dynamics", dict(q=cq, v=cv, qdd_motor=vec(2, 0.1, 0.2)),
          lambda q, v, qdd_motor: flexdyn.compliant_inverse_dynamics(c, cd, q, v, qdd_motor)),
        E("compliant_energy", dict(q=cq, v=cv, u=vec(2, 0.1, 0.2)),
          lambda q, v, u: flexdyn.compliant_energy(c, cd, q, v, u)),
        E("linearize", dict(q=cq, v=cv, u=vec(2, 0.1, 0.2)), overload="CompliantModel",
          call=lambda q, v, u: flexdyn.linearize(c, q, v, u)),
        E("sensed_configuration", dict(q=cq), lambda q: flexdyn.sensed_configuration(c, q)),
        E("end_effector_error", dict(q=cq), lambda q: flexdyn.end_effector_error(c, q, "tool")),
        E("compliant_forward_dynamics_batch", dict(q=np.tile(cq, (3, 1)), v=np.tile(cv, (3, 1)), u=np.ones((3, 2))),
          lambda q, v, u: flexdyn.compliant_forward_dynamics_batch(c, cd, q, v, u)),
        E("static_deflection", dict(q_rigid=vec(2), wrench=vec(6, 1.0, -2.0)), overload="CompliantModel",
          call=lambda q_rigid, wrench: flexdyn.static_deflection(c, q_rigid, frame="tool", wrench=wrench)),
        # small_deformation/
        E("SmallDeformationModel.undeformed_state", dict(q_rigid=vec(2)), lambda q_rigid: s.undeformed_state(q_rigid)),
        E("SmallDeformationModel.undeformed_rate", dict(v_rigid=vec(2)), lambda v_rigid: s.undeformed_rate(v_rigid)),
        E("small_deformation_forward_dynamics", dict(x=sx, xd=sxd, u=vec(2, 0.1, 0.2)),
          lambda x, xd, u: flexdyn.small_deformation_forward_dynamics(s, sd, x, xd, u)),
        E("linearize", dict(x=sx, xd=sxd, u=vec(2, 0.1, 0.2)), overload="SmallDeformationModel",
          call=lambda x, xd, u: flexdyn.linearize(s, x, xd, u)),
        E("small_deformation_inverse_dynamics", dict(x=sx, xd=sxd, qdd=vec(2, 0.1, 0.2)),
          lambda x, xd, qdd: flexdyn.small_deformation_inverse_dynamics(s, sd, x, xd, qdd)),
        E("small_deformation_forward_dynamics_batch", dict(x=np.tile(sx, (3, 1)), xd=np.tile(sxd, (3, 1)),
                                                           u=np.ones((3, 2))),
          lambda x, xd, u: flexdyn.small_deformation_forward_dynamics_batch(s, sd, x, xd, u, threads=2)),
        E("static_deflection", dict(q_rigid=vec(2), wrench=vec(6)), overload="SmallDeformationModel", refused=("wrench",), optional=("wrench",),
          call=lambda q_rigid, wrench=None: flexdyn.static_deflection(s, q_rigid, wrench=wrench)),
        E("small_to_exact_state", dict(x=sx, xd=sxd), lambda x, xd: flexdyn.small_to_exact_state(s, x, xd)),
        E("exact_to_small_state", dict(q=cq, v=cv), lambda q, v: flexdyn.exact_to_small_state(s, q, v)),
        # closed_chain/: compliant closed links
        E("ClosedLinkModel.gravity", dict(gravity=np.array([0.1, -0.2, -9.7])), setter(setter_closed, "gravity")),
        E("ClosedLinkModel.add_link", dict(com=np.array([0.1, -0.05, 0.2]), inertia=I3), closed_add_link),
        E("ClosedLinkModel.add_joint", dict(placement_ir=placement(), placement_it=placement(-0.3, (0.0, 0.1, 0.0)),
                                            axis=np.array([0.36, 0.48, 0.8])), closed_add_joint,
          optional=("placement_ir", "placement_it", "axis")),
        E("ClosedLinkModel.add_frame", dict(placement=placement()), closed_add_frame, optional=("placement",)),
        *[E(f"ClosedLinkState.{a}", {a: np.linspace(-1, 1, 3 * L1).reshape(L1, 3)}, setter(state, a))
          for a in ("r", "v", "w")],
        E("ClosedLinkState.R", dict(R=np.array([rotation(0.1 * i) for i in range(L1)])), setter(state, "R")),
        *[E(f"ClosedLinkState.{a}", {a: vec(g.nrotors)}, setter(state, a)) for a in ("theta", "theta_dot")],
        E("closed_link_dynamics", dict(u=vec(g.nu, 0.1, 0.2)),
          lambda u: flexdyn.closed_link_dynamics(g, gd, closed_state(), u).as_dict()),
        E("unpack_closed_link_state", dict(q=gq, v=gv), lambda q, v: flexdyn.unpack_closed_link_state(g, q, v)),
        E("closed_link_joint_angles", dict(q=gq), lambda q: flexdyn.closed_link_joint_angles(g, gd, q)),
        # closed_chain/: rigid loops
        E("loop_residual", dict(q=lq), lambda q: flexdyn.loop_residual(rm, rd, q)),
        E("loop_jacobian", dict(q=lq), lambda q: flexdyn.loop_jacobian(rm, rd, q)),
        E("loop_bias_acceleration", dict(q=lq, v=lv), lambda q, v: flexdyn.loop_bias_acceleration(rm, rd, q, v)),
        E("assemble", dict(q_guess=lq + 0.01), lambda q_guess: flexdyn.assemble(rm, rd, q_guess)),
        E("assemble_velocity", dict(q=lq, v_actuated=vec(na)), lambda q, v_actuated: flexdyn.assemble_velocity(rm, rd, q, v_actuated)),
        E("assemble_acceleration", dict(q=lq, v=lv, a_actuated=vec(na)),
          lambda q, v, a_actuated: flexdyn.assemble_acceleration(rm, rd, q, v, a_actuated)),
        E("constrained_forward_dynamics", dict(q=lq, v=lv, tau=vec(rm.nv, 1.0, -1.0)),
          lambda q, v, tau: flexdyn.constrained_forward_dynamics(rm, rd, q, v, tau)),
        E("loop_inverse_dynamics", dict(q_guess=lq, q_a=lq[rm.actuated], v_a=vec(na), a_a=vec(na, 1.0, 2.0)),
          lambda q_guess, q_a, v_a, a_a: flexdyn.loop_inverse_dynamics(rm, rd, q_guess, q_a, v_a, a_a)),
        E("project_to_constraints", dict(q=lq + 0.01, v=lv + 0.1),
          lambda q, v: flexdyn.project_to_constraints(rm, rd, q, v)),
        E("loop_energy", dict(q=lq, v=lv), lambda q, v: flexdyn.loop_energy(rm, rd, q, v)),
        E("undeformed_closed_link_state", dict(q=lq, v=lv), lambda q, v: flexdyn.undeformed_closed_link_state(rm, rd, q, v),
          optional=("v",)),
        E("loop_velocity_map", dict(q=lq), lambda q: flexdyn.loop_velocity_map(rm, rd, q)),
        # contact/
        E("ContactModel.add_contact", dict(point=vec(3, 0.1, 0.2), normal=vec(3, 0.3, 1.0)),
          lambda point, normal: contact_model().add_contact("new", "tool", point=point, normal=normal)),
        E("ContactData.set_slip_direction", dict(direction=vec(2, 1.0, 0.5)),
          lambda direction: ctd.set_slip_direction(0, direction)),
        E("contact_gaps", dict(q=vec(nq), v=vec(nv, 0.5, 2.0)), lambda q, v: flexdyn.contact_gaps(ctm, ctd, q, v),
          optional=("v",)),
        E("contact_rows", dict(q=vec(nq), v=vec(nv, 0.5, 2.0)),
          lambda q, v: flexdyn.contact_rows(ctm, ctd, q, v, ["stick"])),
        E("contact_forward_dynamics", dict(q=vec(nq), v=vec(nv, 0.5, 2.0), tau=vec(nv, 1.0, -1.0)),
          lambda q, v, tau: flexdyn.contact_forward_dynamics(ctm, ctd, q, v, tau, ["stick"])),
        E("compliant_contact_dynamics", dict(q=vec(nq), v=vec(nv, 0.5, 2.0), tau=vec(nv, 1.0, -1.0)),
          lambda q, v, tau: flexdyn.compliant_contact_dynamics(ctm, ctd, q, v, tau)),
        E("contact_acceleration_response", dict(X=ofc_S),
          lambda X: (flexdyn.contact_forward_dynamics(ctm, ctd, vec(nq), vec(nv, 0.5, 2.0), vec(nv, 1.0, -1.0), ["stick"]),
                     flexdyn.contact_acceleration_response(ctm, ctd, X))[1], free=("X",)),  # any number of columns
        E("contact_joint_forces", dict(q=vec(nq), v=vec(nv, 0.5, 2.0), u=vec(nv, 1.0, -1.0)),
          lambda q, v, u: flexdyn.contact_joint_forces(ctm, ctd, q, v, u)),
        E("contact_impulse", dict(q=vec(nq), v_before=vec(nv, 0.5, 2.0)),
          lambda q, v_before: flexdyn.contact_impulse(ctm, ctd, q, v_before, ["stick"])),
        E("simulate", dict(q0=vec(nq), v0=vec(nv, 0.5, 2.0), t=t, controller=vec(nv, 0.1, 0.2)), overload="ContactModel",
          extra=("controller",), optional=("controller",), free=("t",),
          call=lambda q0, v0, t, controller: flexdyn.simulate(ctm, q0, v0, t, controller, **_options())),
        E("OutputPhase", dict(C=ofc_C, spring=vec(nv, 0.2, 0.3)),  # its sizes are checked by the controller
          lambda C, spring: ofc_call(flexdyn.OutputFollowingController(
              ctm, ofc_S, [flexdyn.OutputPhase("p", [], C, ofc_traj, spring=spring, spring_stiffness=2.0)],
              np.array([4.0]), np.array([2.0]))), optional=("spring",)),
        E("compute_gait", dict(actuator_power=np.linspace(0.5, -1.0, 2 * len(t)).reshape(len(t), 2)),
          lambda actuator_power: (lambda g: [g.total_mass, g.gravity, len(g.steps)])(
              flexdyn.compute_gait(ctm, ct_res, actuator_power)), free=("actuator_power",), optional=("actuator_power",)),
        E("mechanical_energy", dict(q=vec(nq), v=vec(nv, 0.5, 2.0)), lambda q, v: flexdyn.mechanical_energy(m, q, v)),
        E("contact_position", dict(q=vec(nq)), lambda q: flexdyn.contact_position(ctm, q, "far")),
        E("OutputFollowingController", dict(S=ofc_S, kp=vec(1, 4.0, 5.0), kd=vec(1, 2.0, 3.0)),
          lambda S, kp, kd: ofc_call(flexdyn.OutputFollowingController(ctm, S, [ofc_phase], kp, kd))),
        E("OutputFollowingController.compute", dict(q=vec(nq), v=vec(nv, 0.5, 2.0)), lambda q, v: ofc.compute(0.01, q, v)),
        E("SaturatedController", dict(limit=vec(nv, 0.5, 3.0)),  # clips some of the ramp's inputs
          lambda limit: flexdyn.simulate(ctm, vec(nq), vec(nv, 0.5, 2.0), np.array([0.0, 0.01]),
                                         flexdyn.SaturatedController(ofc, limit), **_options()).u),
        E("OutputFollowingController.scalar_coordinates", dict(q=vec(nq)), lambda q: ofc.scalar_coordinates(q)),
        # simulation/
        E("PointToPointTrajectory", dict(q0=vec(2), q1=vec(2, 1.0, 2.0)),
          lambda q0, q1: flexdyn.PointToPointTrajectory(q0, q1, 0.5)),
        E("SplineTrajectory", dict(times=np.array([0.0, 0.2, 0.5, 1.0]), points=np.linspace(0, 1, 8).reshape(4, 2) ** 2),
          lambda times, points: flexdyn.SplineTrajectory(times, points), free=("points",)),
        *[E(f"PDController.{a}", {a: vec(2, 3.0, 4.0)}, setter(pd, a)) for a in ("kp", "kv", "km", "scale")],
        *[E(f"SimulationOptions.{a}", {a: vec(3, 1e-6, 2e-6)}, setter(flexdyn.SimulationOptions(), a), free=(a,))
          for a in ("atol_q", "atol_v")],
        E("simulate", dict(q0=cq, v0=cv, t=t, controller=vec(2, 0.1, 0.2)), overload="CompliantModel", extra=("controller",), optional=("controller",), free=("t",),
          call=lambda q0, v0, t, controller: flexdyn.simulate(c, q0, v0, t, controller, **_options())),
        E("simulate", dict(q0=sx, v0=sxd, t=t, controller=vec(2, 0.1, 0.2)), overload="SmallDeformationModel",
          extra=("controller",), optional=("controller",), free=("t",), call=lambda q0, v0, t, controller: flexdyn.simulate(s, q0, v0, t, controller, **_options())),
        E("simulate", dict(t=t, controller=vec(g.nu, 0.1, 0.2)), overload="state: flexdyn._core.ClosedLinkState",
          extra=("controller",), optional=("controller",), free=("t",), call=lambda t, controller: flexdyn.simulate(g, closed_state(), t, controller, **_options())),
        E("simulate", dict(q0=gq, v0=gv, t=t, controller=vec(g.nu, 0.1, 0.2)), overload="model: flexdyn._core.ClosedLinkModel, q0",
          extra=("controller",), optional=("controller",), free=("t",), call=lambda q0, v0, t, controller: flexdyn.simulate(g, q0, v0, t, controller, **_options())),
        E("simulate", dict(q0=lq, v0=lv, t=t, controller=vec(rm.nv, 0.1, 0.2)), overload="RigidLoopModel",
          extra=("controller",), optional=("controller",), free=("t",), call=lambda q0, v0, t, controller: flexdyn.simulate(rm, q0, v0, t, controller, **_options())),
        E("simulate_prescribed", dict(q0=sx, v0=sxd, t=t),
          lambda q0, v0, t: flexdyn.simulate_prescribed(s, traj, q0, v0, t, **_options()), free=("t",)),
        # calibration/
        E("DHRobot", dict(rows=np.array([[0.1, 0.2, 0.3, 0.4], [0.0, 0.1, 0.2, -0.5]]),
                                      base=_placement4(0.1, [0.0, 0.0, 0.2]), tool=_placement4(-0.2, [0.05, 0.0, 0.1])),
          lambda rows, base, tool: cal_robot_fingerprint(flexdyn.calibration.DHRobot(rows, "standard", base, tool)),
          optional=("base", "tool"), free=("rows",)),
        E("DHRobot.pose", dict(q=vec(2, 0.3, -0.4)), lambda q: cal_robot().pose(q)),
        E("DHRobot.poses", dict(q_samples=cal_samples()), lambda q_samples: cal_robot().poses(q_samples),
          free=("q_samples",)),
        E("DHRobot.to_model", dict(masses=np.array([1.0, 0.5]), coms=np.array([[-0.1, 0, 0], [0, 0.02, -0.1]]),
                                   inertias=np.array([0.01 * np.eye(3), 0.02 * np.eye(3)])),
          lambda masses, coms, inertias: [cal_robot().to_model(masses, coms, inertias).body_com(j) for j in (1, 2)],
          optional=("masses", "coms", "inertias")),
        E("DHCompliance", dict(masses=np.array([1.0, 0.5]), coms=np.array([[-0.1, 0, 0], [0, 0.02, -0.1]]),
                               inertias=np.array([0.01 * np.eye(3), 0.02 * np.eye(3)]),
                               axial_stiffness=np.array([800.0, 900.0]), tilt_stiffness=np.array([4000.0, 5000.0]),
                               payload_com=np.array([0.0, 0.0, 0.03]), gravity=np.array([0.0, 0.0, -9.81])),
          lambda **a: cal_compliance_fingerprint(cal_compliance(**a)), optional=("inertias", "payload_com", "gravity")),
        E("DHCompliance.with_stiffness", dict(axial_stiffness=np.array([700.0, 600.0]),
                                              tilt_stiffness=np.array([3000.0, 2000.0])),
          lambda axial_stiffness, tilt_stiffness: cal_compliance_fingerprint(
              cal_compliance().with_stiffness(axial_stiffness, tilt_stiffness))),
        E("deflected_pose", dict(q=vec(2, 0.3, -0.4)),
          lambda q: flexdyn.calibration.deflected_pose(cal_robot(), cal_compliance(), q)),
        E("deflected_poses", dict(q_samples=cal_samples()),
          lambda q_samples: flexdyn.calibration.deflected_poses(cal_robot(), cal_compliance(), q_samples),
          free=("q_samples",)),
        E("DHRobot.with_parameters", dict(p=cal_robot().parameters + 1e-3),
          lambda p: cal_robot_fingerprint(cal_robot().with_parameters(p))),
        E("identification_jacobian", dict(q=vec(2, 0.3, -0.4)),
          lambda q: flexdyn.calibration.identification_jacobian(cal_robot(), q, True)),
        E("select_poses", dict(candidates=np.linspace(-1, 1, 40).reshape(20, 2)),
          lambda candidates: flexdyn.calibration.select_poses(cal_robot(), candidates, 4, ["a[1]", "a[2]"]),
          free=("candidates",)),
        E("calibrate", dict(q_samples=cal_samples(), measurements=cal_measurements()),
          lambda q_samples, measurements: (lambda r: [r.residuals, r.covariance])(
              flexdyn.calibration.calibrate(cal_robot(), q_samples, measurements, ["a[1]", "a[2]"])),
          free=("q_samples", "measurements")),
        # drivetrain/, estimation/ and sampled control
        E("drivetrain_rates", dict(x=vec(drivetrain().nx, 0.1, 0.4), u=vec(2, 1.0, -0.5)),
          lambda x, u: flexdyn.drivetrain_rates(drivetrain(), x, u, 0.01)),
        E("drivetrain_energy", dict(x=vec(drivetrain().nx, 0.1, 0.4)), lambda x: flexdyn.drivetrain_energy(drivetrain(), x)),
        E("linearize", dict(x=vec(drivetrain().nx - 5, 0.1, 0.4), u=vec(2, 1.0, -0.5)), overload="DrivetrainModel",
          call=lambda x, u: flexdyn.linearize(drivetrain(), x, u, 0.01)),
        E("sector_small_gain", dict(A=np.array([[-2.0, 1.0], [-1.0, -3.0]]), B=np.array([[0.0], [1.0]]),
                                    C=np.array([[1.0, 0.5]]), omegas=np.array([0.0, 0.5, 2.0])),
          lambda A, B, C, omegas: (lambda r: [r.omegas, r.sigma, r.peak])(flexdyn.sector_small_gain(A, B, C, -0.2, 0.4, omegas)),
          optional=("omegas",), free=("omegas",)),
        E("simulate", dict(q0=vec(2), v0=vec(2, 0.5, 2.0), t=t, controller=vec(2, 0.1, 0.2)),
          overload="model: flexdyn._core.DrivetrainModel, q0", extra=("controller",), optional=("controller",), free=("t",),
          call=lambda q0, v0, t, controller: flexdyn.simulate(drivetrain(), q0, v0, t, controller, **_options())),
        E("simulate", dict(x0=vec(drivetrain().nx, 0.1, 0.4), t=t, controller=vec(2, 0.1, 0.2)),
          overload="model: flexdyn._core.DrivetrainModel, *, x0", extra=("controller",), optional=("controller",), free=("t",),
          call=lambda x0, t, controller: flexdyn.simulate(drivetrain(), x0=x0, t=t, controller=controller, **_options())),
        E("simulate_sampled", dict(x0=vec(drivetrain().nx, 0.1, 0.4), H=np.eye(4)[:2], noise_std=vec(2, 1e-3, 2e-3)),
          lambda x0, H, noise_std: flexdyn.simulate_sampled(drivetrain(), x0, 0.003, 1e-3, lambda t, y: [0.5, -0.1], H,
                                                            noise_std, 1, **_options()),
          optional=("noise_std",), free=("H",)),
        E("ExtendedKalmanFilter.drivetrain", ekf_arrays(),
          lambda H, Q, R, x0, P0: (lambda f: [f.state, f.covariance])(drivetrain_ekf(H, Q, R, x0, P0)), free=("H",)),
        E("ExtendedKalmanFilter.rigid", dict(H=np.eye(2 * nv)[:nv], Q=np.eye(2 * nv), R=np.eye(nv), x0=vec(2 * nv),
                                             P0=np.eye(2 * nv)),
          lambda H, Q, R, x0, P0: (lambda f: [f.state, f.covariance])(flexdyn.ExtendedKalmanFilter.rigid(m, H, Q, R, x0, P0)),
          free=("H",)),
        E("ExtendedKalmanFilter.small_deformation", dict(H=np.eye(2 * s.nx)[:2], Q=np.eye(2 * s.nx), R=np.eye(2),
                                                         x0=np.concatenate([sx, sxd]), P0=np.eye(2 * s.nx)),
          lambda H, Q, R, x0, P0: (lambda f: [f.state, f.covariance])(
              flexdyn.ExtendedKalmanFilter.small_deformation(s, H, Q, R, x0, P0)), free=("H",)),
        E("ExtendedKalmanFilter.compliant", dict(H=np.eye(c.nq + c.nv)[:2], Q=np.eye(c.nq + c.nv), R=np.eye(2),
                                                x0=np.concatenate([cq, cv]), P0=np.eye(c.nq + c.nv)),
          lambda H, Q, R, x0, P0: (lambda f: [f.state, f.covariance])(
              flexdyn.ExtendedKalmanFilter.compliant(c, H, Q, R, x0, P0)), free=("H",)),
        E("ExtendedKalmanFilter.predict", dict(u=vec(2, 1.0, -0.5)),
          lambda u: (lambda f: (f.predict(1e-3, u), [f.state, f.covariance])[1])(drivetrain_ekf(**ekf_arrays()))),
        E("ExtendedKalmanFilter.update", dict(y=vec(2, 0.02, 0.03)),
          lambda y: (lambda f: (f.update(y), [f.state, f.covariance])[1])(drivetrain_ekf(**ekf_arrays()))),
        E("ExtendedKalmanFilter.step", dict(u=vec(2, 1.0, -0.5), y=vec(2, 0.02, 0.03)),
          lambda u, y: (lambda f: (f.step(1e-3, u, y), [f.state, f.covariance])[1])(drivetrain_ekf(**ekf_arrays()))),
        E("ExtendedKalmanFilter.set_state", dict(x=vec(4, 0.01, 0.02), P=np.diag(vec(4, 1e-2, 2e-2))),
          lambda x, P: (lambda f: (f.set_state(x, P), [f.state, f.covariance])[1])(drivetrain_ekf(**ekf_arrays()))),
        E("ExtendedKalmanFilter.rates", dict(x=vec(4, 0.01, 0.02), u=vec(2, 1.0, -0.5)),
          lambda x, u: drivetrain_ekf(**ekf_arrays()).rates(x, u)),
        E("EstimatedStateFeedback", dict(K=np.array([[0.0, 2.0, 0.05, 0.1], [0.1, 0.0, 0.0, 0.2]]), K_I=np.array([[2.0], [0.5]]),
                                         C_c=np.array([[0.0, 1.0, 0.0, 0.0]]), p=vec(4, 1.0, 4.0), w=vec(4, 0.0, 1.0)),
          lambda K, K_I, C_c, p, w: flexdyn.EstimatedStateFeedback(
              drivetrain_ekf(**ekf_arrays()), K, K_I, C_c, flexdyn.ReversalTrajectory(0.5, np.pi), p, w, 1e-3).sample(0.1, [0.01, 0.02]),
          free=("K", "K_I", "C_c")),
        E("SampledController.sample", dict(y=vec(2, 0.01, 0.02)),
          lambda y: flexdyn.PiController(flexdyn.ReversalTrajectory(0.5, np.pi), 1, 1e-3, 10.0, 5.0).sample(0.1, y), free=("y",)),
        # analysis/
        E("manipulability", dict(J=np.array([[0.3, -0.2, 0.5], [0.1, 0.7, -0.4]])), free=("J",),
          call=lambda J: flexdyn.manipulability(J, "inverse_condition")),
        E("manipulability_ellipsoid", dict(J=np.array([[0.3, -0.2, 0.5], [0.1, 0.7, -0.4]])), free=("J",),
          call=lambda J: flexdyn.manipulability_ellipsoid(J)),
        E("task_jacobian", dict(q=vec(nq), task=np.array([0, 2])), overload="model: flexdyn._core.Model", extra=("task",), free=("task",),
          call=lambda q, task: flexdyn.task_jacobian(m, d, q, "tool", task=task)),
        E("dynamic_manipulability", dict(q=vec(nq), v=vec(nv, 0.5, 2.0)), overload="model: flexdyn._core.Model",
          call=lambda q, v: flexdyn.dynamic_manipulability(m, d, q, v, frame="tool", task=[0, 2]), optional=("v",)),
        E("manipulability_gradient", dict(q=vec(nq)), overload="model: flexdyn._core.Model",
          call=lambda q: flexdyn.manipulability_gradient(m, q, "tool", task=[0, 2])),
        E("measure_gradient", dict(q=vec(nq), v=vec(nv, 0.5, 2.0)),
          lambda q, v: flexdyn.measure_gradient(m, q, "tool", "dynamic", task=[0, 2], v=v), optional=("v",)),
        E("stochastic_singularity_measure", dict(J=np.array([[0.3, -0.2, 0.5], [0.1, 0.7, -0.4]]), direction=vec(2)),
          free=("J",), extra=("direction",),
          call=lambda J, direction: flexdyn.stochastic_singularity_measure(J, ("deviation", 2.0, direction), damping=0.1)),
        E("stochastic_manipulability", dict(J=np.array([[0.3, -0.2, 0.5], [0.1, 0.7, -0.4]])), free=("J",),
          call=lambda J: flexdyn.stochastic_manipulability(J, tol=1e-4)),
        E("stochastic_dynamic_manipulability", dict(q=vec(nq), v=vec(nv, 0.5, 2.0)),
          lambda q, v: flexdyn.stochastic_dynamic_manipulability(m, d, q, v, frame="tool", task=[0, 2], tol=1e-4),
          optional=("v",)),
        E("task_jacobian", dict(q=lq), overload="RigidLoopModel",
          call=lambda q: flexdyn.task_jacobian(rm, rd, q, task=[0, 2])),
        E("dynamic_manipulability", dict(q=lq, v=lv), overload="RigidLoopModel",
          call=lambda q, v: flexdyn.dynamic_manipulability(rm, rd, q, v, task=[0, 2]), optional=("v",)),
        E("manipulability_gradient", dict(q=lq), overload="RigidLoopModel",
          call=lambda q: flexdyn.manipulability_gradient(rm, rd, q, task=[0, 2])),
        E("optimize_redundant_configuration", dict(q0=lq),
          lambda q0: flexdyn.optimize_redundant_configuration(rm, rd, q0, task=[0, 2], max_iterations=2)),
    ]


# Public names that take no array argument, with the reason (the completeness test checks the
# signatures of the bound ones: no numpy.typing.ArrayLike parameter).
EXCLUDED = {
    "flexdyn.models_dir": "no arguments",
    "flexdyn.calibration": "gathers the core's calibration names (DHRobot, calibrate, ...), which are in the table",
    "CalibrationResult": "a result (read-only)",
    "to_compliant_model": "takes a DHRobot and a DHCompliance (their arrays are in the table)",
    "flexdyn.reference_data": "a module locating test-only data: no arrays",
    "flexdyn.sweeps": "the sweep module (docs/sweeps.md): grids are dicts, lists of dicts or DataFrames",
    "flexdyn.sweep": "fn and a grid (a dict of lists, a list of dicts or a DataFrame): no arrays",
    "flexdyn.random_design": "a dict of distributions (tuples, lists, callables) and a count",
    "flexdyn.case_seed": "two integers",
    "flexdyn.viz": "the meshcat viewer (docs/viz.md): takes models and SimulationResults, whose arrays are checked "
                   "by the entries of simulate",
    "flexdyn.experiments": "the experiment scripts (python -m flexdyn.experiments.<name>): no API; they call the "
                           "bindings of this table",
    "Model": "Model() and its methods take names and indices; arrays only in the entries Model.<name>",
    "Data": "Data(model); read-only results",
    "CompliantJointParams": "CompliantJointParams() and isotropic(k_t, c_t, k_r, c_r) take numbers; the 3x3 fields "
                            "are entries",
    "CompliantModel": "CompliantModel(rigid, {joint: params}): a model and a dict of CompliantJointParams",
    "CompliantData": "CompliantData(model); read-only results",
    "SmallDeformationModel": "SmallDeformationModel(compliant_model); axis_frame(joint) takes an index",
    "SmallDeformationData": "SmallDeformationData(model); read-only results",
    "StaticDeflectionResult": "a result (read-only)",
    "ClosedLinkBody": "a read-only copy", "ClosedLinkJoint": "a read-only copy", "ClosedLinkFrame": "a read-only copy",
    "ClosedLinkModel": "ClosedLinkModel() and name lookups; arrays only in the entries ClosedLinkModel.<name>",
    "ClosedLinkState": "ClosedLinkState(model), copy(); arrays only in the property entries",
    "ClosedLinkData": "ClosedLinkData(model); read-only results",
    "RigidLoopModel": "RigidLoopModel(graph), dof(joint), create_data()",
    "RigidLoopData": "RigidLoopData(model); read-only results",
    "ContactModel": "ContactModel(robot), contact_id(name), contact(name), rows(modes), lock_at_impact(joint), "
                    "create_data(); arrays only in "
                    "the entry ContactModel.add_contact",
    "ContactData": "ContactData(model); read-only results; arrays only in the entry ContactData.set_slip_direction",
    "flexdyn.walkers": "planar walkers built in Python on the bindings of this table: numbers in, models out",
    "flexdyn.gait": "the gait descriptors' Python module: the bindings compute_gait, mechanical_energy, contact_position and "
                    "zero_moment_point of this table, and zmp over arrays of them",
    "Gait": "a result (read-only)", "GaitStep": "a result (read-only)",
    **{name: "numbers in, numbers out (a scalar law)" for name in (
        "FrictionLaw", "FrictionLaw.none", "FrictionLaw.coulomb_viscous", "FrictionLaw.rubber", "FrictionLaw.stribeck",
        "FrictionLaw.lugre", "FrictionLaw.level", "FrictionLaw.torque", "FrictionLaw.regularised_torque",
        "FrictionLaw.lugre_bristle_rate", "FrictionLaw.lugre_torque")},
    "zero_moment_point": "two numbers",
    "StackedTrajectory": "StackedTrajectory(parts): a list of Trajectory objects",
    "OutputFollowingController.set_modes": "a model, a time and contact modes (names)",
    "AssemblyResult": "a result (read-only)",
    "SimulationOptions": "numbers, strings and booleans; arrays only in the entries SimulationOptions.<name>",
    "SimulationStats": "a result (read-only)", "SimulationEvent": "a result (read-only)",
    "SimulationResult": "a result (read-only)",
    "Trajectory": "__call__(t) takes a number",
    "Controller": "an abstract base class",
    "PDController": "PDController(model, desired, ...) takes a model and a Trajectory; the gains are entries",
    "ComputedTorqueController": "a model, a Trajectory and two numbers",
    "closed_link_energy": "a model, a data and a ClosedLinkState",
    "pack_closed_link_state": "a model and a ClosedLinkState",
    "closed_link_frame_placement": "a model, a ClosedLinkState and a frame",
    "frame_placement": "a model, a data and a frame",
    "neutral": "a model", "random_configuration": "a model and a seed",
    "direction_expectation": "a dimension and callables", "direction_second_moment": "a dimension and a callable",
    "load_urdf": "a path", "load_urdf_string": "URDF text", "load_compliant_urdf": "a path",
    "load_compliant_urdf_string": "URDF text", "load_closed_link_urdf": "a path",
    "load_closed_link_urdf_string": "URDF text",
    "inertia_repair_from_name": "a name",
    "DrivetrainModel": "DrivetrainModel(name) and add_* / set_friction / inertia_index take names and numbers",
    "DrivetrainInertia": "a read-only view", "DrivetrainCoupling": "a read-only view", "DcMotor": "a read-only view",
    "load_drivetrain": "a path", "parse_drivetrain": "the file format's text",
    "ReversalTrajectory": "numbers (theta0, omega, alpha, beta, t0)",
    "PiController": "a Trajectory, a channel and numbers",
    "SampledController": "an abstract base class; arrays only in the entry SampledController.sample",
    "SectorSmallGain": "a result (read-only)",
    "ExtendedKalmanFilter": "made by its factories; arrays only in the entries ExtendedKalmanFilter.<name>",
}
EXCEPTIONS = ("Error", "ModelError", "UrdfError", "ArgumentError", "ConvergenceError", "SimulationError",
              "LoopClosureError")

ENTRIES = entries()


# ---- the variants ------------------------------------------------------------------------------

def _strided(x):
    wide = np.zeros((2 * x.shape[0],) + x.shape[1:], dtype=x.dtype)
    wide[::2] = x
    return wide[::2]


def _read_only(x):
    y = x.copy()
    y.setflags(write=False)
    return y


def _misaligned(x):
    buf = np.zeros(x.nbytes + 1, dtype=np.uint8)
    y = np.frombuffer(buf.data, dtype=x.dtype, count=x.size, offset=1).reshape(x.shape)
    y[...] = x
    return y


# name -> (make the variant from the canonical array, or None when it does not apply;
#          True when it must be refused)
VARIANTS = {
    "float32": (lambda x: x.astype(np.float32), False),
    "float16": (lambda x: x.astype(np.float16), False),
    "big_endian": (lambda x: x.astype(x.dtype.newbyteorder(">")), False),
    "little_endian": (lambda x: x.astype(x.dtype.newbyteorder("<")), False),
    "strided": (_strided, False),
    "reversed_view": (lambda x: x[::-1].copy()[::-1], False),
    "fortran": (lambda x: np.asfortranarray(x) if x.ndim >= 2 else None, False),
    "transposed_view": (lambda x: np.ascontiguousarray(x.T).T if x.ndim >= 2 else None, False),
    "read_only": (_read_only, False),
    "misaligned": (_misaligned, False),
    "big_endian_strided_read_only": (lambda x: _read_only(_strided(x.astype(x.dtype.newbyteorder(">")))), False),
    "list": (lambda x: x.tolist(), False),
    "int64": (lambda x: np.round(x).astype(np.int64), False),
    "int32_big_endian": (lambda x: np.round(x).astype(">i4"), False),
    "bool": (lambda x: x != 0, False),
    "complex": (lambda x: x.astype(complex), True),
    "complex_list": (lambda x: (x + 0j).tolist(), True),
    "longdouble": (lambda x: x.astype(np.longdouble) if np.finfo(np.longdouble).bits > 64 else None, True),
    "object": (lambda x: x.astype(object), True),
    "string": (lambda x: x.astype(str), True),
    "bytes": (lambda x: x.astype(bytes), True),
    "structured": (lambda x: np.zeros(x.shape, dtype=[("a", "f8")]), True),
    "datetime": (lambda x: np.zeros(x.shape, dtype="datetime64[s]"), True),
    "one_more_entry": (lambda x: np.concatenate([x, x[..., :1]], axis=-1), True),
    "one_more_dimension": (lambda x: x[np.newaxis], True),
    "one_less_dimension": (lambda x: x[0] if x.ndim >= 2 else None, True),
    "zero_d": (lambda x: np.array(x.flat[0]), True),
    "scalar": (lambda x: float(x.flat[0]), True),
    "none": (lambda x: None, True),
}


def _values_as_canonical(variant):
    """The canonical argument with the variant's numbers: a float64 C-contiguous array."""
    return np.ascontiguousarray(np.asarray(variant, dtype=np.float64))


def _outcome(entry, arrays):
    try:
        return "ok", result_numbers(entry.call(**arrays))
    except flexdyn.Error as e:
        return type(e), str(e)


def _same_numbers(a, b):
    return len(a) == len(b) and all(x.shape == y.shape and np.allclose(x, y, rtol=1e-12, atol=1e-12, equal_nan=True)
                                    for x, y in zip(a, b))


def cases():
    for entry in ENTRIES:
        for arg in entry.arrays:
            yield pytest.param(entry, arg, id=f"{entry.id}-{arg}")


@pytest.mark.parametrize("entry,arg", list(cases()))
def test_every_variant_is_converted_exactly_or_refused_by_name(entry, arg):
    kind, reference = _outcome(entry, entry.canonical())
    assert kind == "ok", f"{entry.id}: the canonical call fails: {reference}"
    canonical = entry.arrays[arg]
    failures, checked = [], 0
    for label, (make, refuse) in VARIANTS.items():
        refuse = refuse or arg in entry.refused
        if (label == "one_more_entry" and arg in entry.free) or (label == "none" and arg in entry.optional):
            continue
        variant = make(canonical)
        if variant is None and label != "none":
            continue
        checked += 1
        args = dict(entry.canonical(), **{arg: variant})
        try:
            got = result_numbers(entry.call(**args))
        except flexdyn.ArgumentError as e:
            if not re.search(rf"\b{arg}\b", str(e)):
                # a refusal of the numbers, not of the array: the same numbers as float64 say the same
                same = None if refuse else _outcome(entry, dict(entry.canonical(), **{arg: _values_as_canonical(variant)}))
                if same != (flexdyn.ArgumentError, str(e)):
                    failures.append(f"{label}: ArgumentError without the argument's name: {e}")
            continue
        except Exception as e:  # noqa: BLE001  (any other type is the failure this test looks for)
            if refuse:
                failures.append(f"{label}: {type(e).__name__} instead of ArgumentError: {e}")
                continue
            # a flexdyn error the same numbers give as a float64 array (e.g. a rounded quaternion)
            same_kind, _ = _outcome(entry, dict(entry.canonical(), **{arg: _values_as_canonical(variant)}))
            if same_kind is not type(e):
                failures.append(f"{label}: {type(e).__name__} ({e}); the same numbers as float64 give {same_kind}")
            continue
        if refuse:
            failures.append(f"{label}: accepted, expected ArgumentError")
            continue
        same = np.asarray(variant, dtype=np.float64)
        if same.shape == canonical.shape and np.array_equal(same, canonical):
            expected = reference
        else:
            kind, expected = _outcome(entry, dict(entry.canonical(), **{arg: _values_as_canonical(variant)}))
            if kind != "ok":
                failures.append(f"{label}: accepted, but the same numbers as float64 raise {kind.__name__}")
                continue
        if not _same_numbers(got, expected):
            failures.append(f"{label}: different numbers from the float64 C-contiguous argument")
    assert checked >= 20
    assert not failures, f"{entry.id}, argument {arg}:\n  " + "\n  ".join(failures)


# ---- the table is complete ---------------------------------------------------------------------

def _signatures(obj):
    """The pybind11 signatures of a bound callable: one per overload (a property setter's has no name)."""
    doc = getattr(obj, "__doc__", None) or ""
    sigs = [line for line in doc.splitlines() if re.match(r"^\s*(\d+\. )?\w*\(.*\)", line)]
    return [re.sub(r"^\s*\d+\. ", "", s) for s in sigs]


def _params(sig):
    """(name, annotation) of the parameters of a signature, self excluded."""
    inner = sig[sig.index("(") + 1:sig.rindex(")")]
    parts, depth, cur = [], 0, ""
    for ch in inner:
        depth += ch in "[(" 
        depth -= ch in "])"
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += ch
    parts.append(cur)
    out = []
    for p in parts:
        p = p.strip()
        if ":" in p and p.split(":")[0].strip() not in ("self", "*"):
            name, ann = p.split(":", 1)
            out.append((name.strip(), ann.split("=")[0].strip()))
    return out


def _array_params(sig, setter=None):
    """The array parameters of a signature (for a property setter: the attribute's name)."""
    names = {n for n, ann in _params(sig) if "ArrayLike" in ann or "numpy.ndarray" in ann}
    if setter and names:
        return {setter}
    return names


# Parameters that a signature types as `object` and that are not arrays (anything else typed object
# fails the completeness test: an array argument must be declared ArrayLike, convert.hpp's Array).
OBJECT_PARAMETERS = {
    "frame": "a frame name or index", "link": "a link name or index", "ir": "a link name or index",
    "it": "a link name or index", "joint": "a joint name or index", "task": "a task name or rows (an entry's extra)",
    "density": "None, a callable or ('deviation', g, direction) (an entry's extra)",
    "controller": "None, a Controller, a callable or constant inputs (an entry's extra)",
    "options": "None or a SimulationOptions", "path": "a path", "seed": "None or an int", "repair": "None or a name",
    "memo": "copy.deepcopy's memo", "modes": "contact modes: a list of names or a dict {contact: mode}",
    "contact": "a contact name or index",
}


def _bound_members():
    """(public name, the object, the attribute when a property setter) of every callable, class,
    method and property setter of flexdyn._core."""
    out = []
    # the core's names, and those of its submodules under their Python names (flexdyn.calibration)
    scopes = [(flexdyn._core, "")] + [(getattr(flexdyn._core, sub), prefix) for sub, prefix in SUBMODULES.items()]
    for module, prefix in scopes:
        out += _members_of(module, prefix)
    return out


# the core's submodules and the names they are reached by in the package
SUBMODULES = {}


def _members_of(module, prefix):
    out = []
    for bare in dir(module):
        obj = getattr(module, bare)
        name = prefix + bare
        if bare.startswith("_") or name in EXCEPTIONS or not (callable(obj) or inspect.isclass(obj)):
            continue
        if not inspect.isclass(obj):
            out.append((name, obj, None))
            continue
        out.append((name, obj.__init__, None))
        for attr, member in vars(obj).items():
            if attr.startswith("_"):
                continue
            if isinstance(member, property):
                if member.fset is not None:
                    out.append((f"{name}.{attr}", member.fset, attr))
            elif callable(member) or isinstance(member, staticmethod):
                out.append((f"{name}.{attr}", getattr(obj, attr), None))
    return out


def test_the_table_lists_every_public_name_taking_arrays():
    by_name = {}
    for e in ENTRIES:
        by_name.setdefault(e.name, []).append(e)
    problems = []
    members = _bound_members()
    for name, obj, setter in members:
        sigs = _signatures(obj)
        for sig in sigs:
            untyped = [n for n, ann in _params(sig) if ann == "object" and n not in OBJECT_PARAMETERS]
            if untyped:
                problems.append(f"{name}: {untyped} typed object (an array argument must be ArrayLike): {sig}")
        with_arrays = [(sig, _array_params(sig, setter)) for sig in sigs if _array_params(sig, setter)]
        listed = by_name.get(name, [])
        if not with_arrays:
            if not listed and name not in EXCLUDED and name.split(".")[0] not in EXCLUDED:
                problems.append(f"{name}: neither in ENTRIES nor in EXCLUDED")
            continue
        for sig, params in with_arrays:
            matching = [e for e in listed if len(with_arrays) == 1 or (e.overload and e.overload in sig)]
            if len(matching) != 1:
                problems.append(f"{name}: {len(matching)} entries for the overload {sig}")
                continue
            missing = params - set(matching[0].arrays)
            if missing:
                problems.append(f"{name}: the array arguments {sorted(missing)} of {sig} are not varied")
    names = {n for n, _, _ in members}
    for e in ENTRIES:
        if e.name not in names:
            problems.append(f"{e.id}: in ENTRIES but not a public name")
    # the Python side of the package: its public names and submodules
    for name in dir(flexdyn):
        obj = getattr(flexdyn, name)
        if name.startswith("_") or hasattr(flexdyn._core, name):
            continue
        if (isinstance(obj, types.ModuleType) or callable(obj)) and f"flexdyn.{name}" not in EXCLUDED:
            problems.append(f"flexdyn.{name}: a Python-level name neither in ENTRIES nor in EXCLUDED")
    assert not problems, "\n".join(problems)


def test_the_excluded_bound_names_take_no_arrays():
    for name, obj, setter in _bound_members():
        if name in EXCLUDED:
            assert not any(_array_params(s, setter) for s in _signatures(obj)), f"{name} takes arrays: add it to ENTRIES"
