"""A compliant-jointed leg on a drop-test rig: contact on compliant joints (flexdyn.walkers)."""
from dataclasses import dataclass

import numpy as np

import flexdyn


@dataclass
class CompliantLeg:
    """A planar leg on a drop-test rig: the trunk on a vertical slider (it neither pitches nor moves
    sideways, as on a boom), the hip and the knee (revolute about y) each driven through a gear by a
    rotor, a point foot at the shank's end (contact 'foot' on the ground z = 0).

    `model` is the compliant robot (ContactModel of a CompliantModel: each gear a spring of
    stiffness `gear_stiffness` about the axis, the bearings stiff springs in the other five
    directions), `rigid` the same leg with rigid joints (the rotors' reflected inertia N^2 I_a as
    armature). Both are held by the same joint-side PD law: `controller(w, posture)` for either.
    Coordinates of `rigid`: (z, q_hip, q_knee); of `model`: its augmented tree (slider, hip rotor,
    hip link pose, knee rotor, knee link pose)."""
    model: flexdyn.ContactModel
    rigid: flexdyn.ContactModel
    trunk_mass: float
    thigh_mass: float
    shank_mass: float
    thigh: float
    shank: float
    gear_ratio: float
    rotor_inertia: float
    gear_stiffness: float
    pd_stiffness: float
    pd_damping: float
    gravity: float

    @property
    def total_mass(self):
        return self.trunk_mass + self.thigh_mass + self.shank_mass

    def height(self, posture):
        """The slider height z at which the foot touches the ground in `posture` (q_hip, q_knee)."""
        qh, qk = posture
        return self.thigh * np.cos(qh) + self.shank * np.cos(qh + qk)

    def rigid_state(self, posture, drop):
        """(q, v) of `rigid` with its foot `drop` m above the ground at rest."""
        return np.array([self.height(posture) + drop, *posture]), np.zeros(3)

    def compliant_state(self, posture, drop):
        """(q, v) of `model`, undeformed (rotor angles N q) with its foot `drop` m above the ground at rest."""
        q, v = self.rigid_state(posture, drop)
        cm = self.model.compliance
        return cm.undeformed_configuration(q), cm.undeformed_velocity(q, v)

    def joint_angles(self, w, q):
        """Per output row of q (w's coordinates): the link-side hip and knee angles (for `model`: the
        rotation of each link about y relative to its joint frame)."""
        q = np.atleast_2d(q)
        if w is self.rigid:
            return q[:, 1:3]
        aug = self.model.compliance.augmented
        out = []
        for name in ("hip", "knee"):
            i = aug.idx_q[aug.joint_id(name) - 1]  # the link pose (x y z, quaternion x y z w)
            out.append(2 * np.arctan2(q[:, i + 4], q[:, i + 6]))
        return np.column_stack(out)

    def motor_angles(self, w, q):
        """Per row: the motor-side hip and knee angles (rotor angle / N; `rigid`: the joint angles)."""
        q = np.atleast_2d(q)
        if w is self.rigid:
            return q[:, 1:3]
        aug = self.model.compliance.augmented
        return np.column_stack([q[:, aug.idx_q[aug.joint_id(f"{n}/rotor") - 1]] for n in ("hip", "knee")]) / self.gear_ratio

    def controller(self, w, posture):
        """The PD law that holds `posture`, joint-side torque K (q_d - q_m) - D q_m_dot on the motor
        side: for `model` its PDController (on the rotors: u = (K/N) (q_d - theta/N) - (D/N) theta_dot/N),
        for `rigid` the same law on its joints (a Python callable)."""
        if w is self.model:
            traj = flexdyn.PointToPointTrajectory([0.0, *posture], [0.0, *posture], 1.0)
            return flexdyn.PDController(self.model.compliance, traj)
        K, D, qd = self.pd_stiffness, self.pd_damping, np.asarray(posture, float)

        def law(t, q, v):
            return np.concatenate([[0.0], K * (qd - q[1:3]) - D * v[1:3]])
        return law


def compliant_leg(gear_stiffness=5000.0, trunk_mass=8.0, thigh_mass=1.5, shank_mass=1.0, thigh=0.30, shank=0.30,
                  gear_ratio=50.0, rotor_inertia=1e-5, pd_stiffness=300.0, pd_damping=8.0, gear_damping_ratio=0.05,
                  bearing_stiffness=1e6, tilt_stiffness=1e4, bearing_damping_ratio=0.05, friction=1.0, gravity=9.81):
    """The leg of `CompliantLeg` (SI units; the links are uniform rods of radius 2 cm; rotor_inertia
    about its axis, kg m^2; gear_stiffness joint-side, N m/rad; pd_* the joint-side PD gains;
    gear_damping_ratio: the gear spring's damping c = 2 zeta sqrt(k I), I the shank's inertia about
    the knee; bearing_damping_ratio the same for the bearings' springs, on the shank's mass and
    inertia). Example (docs/contact.md)::

        leg = walkers.compliant_leg(gear_stiffness=5000.0)
        q0, v0 = leg.compliant_state((-0.5, 1.0), drop=0.1)
        res = flexdyn.simulate(leg.model, q0, v0, t, leg.controller(leg.model, (-0.5, 1.0)), method="cvode")
    """
    for name, val in (("gear_damping_ratio", gear_damping_ratio), ("bearing_damping_ratio", bearing_damping_ratio),
                      ("pd_stiffness", pd_stiffness), ("pd_damping", pd_damping)):
        if not (val >= 0 and np.isfinite(val)):
            raise flexdyn.ArgumentError(f"compliant_leg: {name} must be finite and >= 0, got {val}")
    for name, val in (("gear_stiffness", gear_stiffness), ("trunk_mass", trunk_mass), ("thigh_mass", thigh_mass),
                      ("shank_mass", shank_mass), ("thigh", thigh), ("shank", shank), ("gear_ratio", gear_ratio),
                      ("rotor_inertia", rotor_inertia), ("bearing_stiffness", bearing_stiffness),
                      ("tilt_stiffness", tilt_stiffness)):
        if not (val > 0 and np.isfinite(val)):
            raise flexdyn.ArgumentError(f"compliant_leg: {name} must be positive and finite, got {val}")

    def rod(mass, length):
        r = 0.02
        i_t = mass * (3 * r ** 2 + length ** 2) / 12
        return mass, [0, 0, -length / 2], np.diag([i_t, i_t, mass * r ** 2 / 2])

    m = flexdyn.Model()
    m.name = "compliant_leg"
    js = m.add_joint(0, "prismatic", [0, 0, 1], name="slider")
    m.append_body(js, trunk_mass, [0, 0, 0], np.diag([0.1, 0.1, 0.1]))
    m.add_frame("trunk", js)
    jh = m.add_joint(js, "revolute", [0, 1, 0], name="hip")
    m.append_body(jh, *rod(thigh_mass, thigh))
    m.add_frame("thigh", jh)
    knee_at = np.eye(4)
    knee_at[2, 3] = -thigh
    jk = m.add_joint(jh, "revolute", [0, 1, 0], knee_at, name="knee")
    m.append_body(jk, *rod(shank_mass, shank))
    m.add_frame("shank", jk)
    m.gravity = np.array([0, 0, -gravity])
    N, Ia = gear_ratio, rotor_inertia
    y = np.array([0.0, 1.0, 0.0])
    P = np.outer(y, y)  # the axis part of a 3x3 stiffness
    i_shank = shank_mass * shank ** 2 / 3
    spec = {}
    for j in ("hip", "knee"):
        p = flexdyn.CompliantJointParams()
        p.K_t = bearing_stiffness * np.eye(3)
        p.B_t = 2 * bearing_damping_ratio * np.sqrt(bearing_stiffness * shank_mass) * np.eye(3)
        p.K_r = tilt_stiffness * (np.eye(3) - P) + gear_stiffness * P
        c_tilt = 2 * bearing_damping_ratio * np.sqrt(tilt_stiffness * i_shank)
        p.B_r = c_tilt * (np.eye(3) - P) + 2 * gear_damping_ratio * np.sqrt(gear_stiffness * i_shank) * P
        p.rotor_inertia = np.diag([Ia, Ia, Ia])
        p.gear_ratio = N
        p.kp = pd_stiffness / N ** 2  # the rotor's u = k_m (k_p N (q_d - q_m) - k_v N q_m_dot), N u joint-side
        p.kv = pd_damping / N ** 2
        spec[j] = p
    cm = flexdyn.CompliantModel(m, spec)  # (copies m) its rotors are bodies of the augmented tree
    m.armature = np.array([0.0, N ** 2 * Ia, N ** 2 * Ia])  # the rigid leg: reflected rotor inertia
    model, rigid_model = flexdyn.ContactModel(cm), flexdyn.ContactModel(m)
    for w in (model, rigid_model):
        w.add_contact("foot", "shank", point=[0, 0, -shank], normal=[0, 0, 1], friction=friction)
    return CompliantLeg(model, rigid_model, trunk_mass, thigh_mass, shank_mass, thigh, shank, gear_ratio,
                        rotor_inertia, gear_stiffness, pd_stiffness, pd_damping, gravity)
