"""Seed 002 §4: the planar telescopic-legged biped and its output-following controller (flexdyn.walkers)."""
from dataclasses import dataclass

import numpy as np

import flexdyn

from ._planar import planar_base


@dataclass
class TelescopicBiped:
    """The biped of seed 002 §4 (Fig 9, Table 1) as a ContactModel, with its controller's pieces.

    Coordinates (v): x, z, phi (the planar base at the hip; phi = theta_1, leg 1's angle from the
    vertical, > 0 with the hip ahead of its foot), b1 (leg 1's extension), psi (the hip joint:
    theta_2 = phi + psi), b2. Leg i is l_i = a + b_i long; its mass m sits a from its foot (the
    telescopic part b_i is above it, massless); the hip mass m_H is a point at the hip. Feet are
    points on the level ground z = 0 (contacts 'foot1', 'foot2'); the flat foot's ankle torque
    u_a = -k theta_a (eq 42) acts between the ground and the stance leg."""
    model: flexdyn.ContactModel
    hip_mass: float
    leg_mass: float
    a: float
    b: float
    gravity: float
    S: np.ndarray  # nv x 3: the inputs (u1, u2, uH): leg 1 force, leg 2 force, hip torque on psi

    X, Z, PHI, B1, PSI, B2 = range(6)

    @property
    def total_mass(self):
        return self.hip_mass + 2 * self.leg_mass

    def leg_angles(self, q):
        """(theta_1, theta_2)."""
        return q[self.PHI], q[self.PHI] + q[self.PSI]

    def stance_outputs(self, stance):
        """(C, spring) of the phase with leg `stance` (1 or 2) on the ground: y = (b_stance, b_swing,
        theta_H = theta_stance - theta_swing) = C q (eq 36), theta_a = spring . q = theta_stance."""
        C = np.zeros((3, 6))
        spring = np.zeros(6)
        if stance == 1:
            C[0, self.B1] = C[1, self.B2] = 1.0
            C[2, self.PSI] = -1.0          # theta_1 - theta_2 = -psi
            spring[self.PHI] = 1.0
        else:
            C[0, self.B2] = C[1, self.B1] = 1.0
            C[2, self.PSI] = 1.0           # theta_2 - theta_1 = psi
            spring[self.PHI] = spring[self.PSI] = 1.0
        return C, spring


def telescopic_biped(hip_mass=10.0, leg_mass=5.0, a=0.5, b=0.5, friction=2.0, gravity=9.81, pinned_feet=False):
    """The biped of seed 002 Table 1 (defaults: m_H 10.0 kg, m 5.0 kg, a = b = 0.50 m). The
    extension and hip joints are locked over an impact (eq 35), so heel strike is the impact of one
    rigid body about the landing foot. friction: the feet's Coulomb mu (a slip shows as a 'slip'
    event). pinned_feet: the seed's own model, the stance foot held to the ground (bilateral
    contacts: no lift-off, no slip; released when the other foot lands); the forces it takes are
    still reported, so where a real foot would lift off or slip can be read from them."""
    for name, val in (("hip_mass", hip_mass), ("leg_mass", leg_mass), ("a", a), ("b", b)):
        if not (val > 0 and np.isfinite(val)):
            raise flexdyn.ArgumentError(f"telescopic_biped: {name} must be positive and finite, got {val}")
    m, hip = planar_base("telescopic_biped")
    m.append_body(hip, hip_mass, [0, 0, 0], np.zeros((3, 3)))
    m.add_frame("hip", hip)
    j1 = m.add_joint(hip, "prismatic", [0, 0, -1], name="leg1_extension")
    m.append_body(j1, leg_mass, [0, 0, 0], np.zeros((3, 3)))
    m.add_frame("shank1", j1)
    jh = m.add_joint(hip, "revolute", [0, 1, 0], name="hip")
    j2 = m.add_joint(jh, "prismatic", [0, 0, -1], name="leg2_extension")
    m.append_body(j2, leg_mass, [0, 0, 0], np.zeros((3, 3)))
    m.add_frame("shank2", j2)
    m.gravity = np.array([0, 0, -gravity])
    cm = flexdyn.ContactModel(m)
    for i in (1, 2):
        cm.add_contact(f"foot{i}", f"shank{i}", point=[0, 0, -a], normal=[0, 0, 1], friction=friction,
                       bilateral=pinned_feet)
    for j in ("leg1_extension", "hip", "leg2_extension"):
        cm.lock_at_impact(j)
    S = np.zeros((6, 3))
    S[TelescopicBiped.B1, 0] = S[TelescopicBiped.B2, 1] = S[TelescopicBiped.PSI, 2] = 1.0
    return TelescopicBiped(cm, hip_mass, leg_mass, a, b, gravity, S)


def telescopic_impact_posture(w, delta_b, alpha):
    """The heel-strike posture of seed 002 §4.3 seen just after the strike, leg 1 the new stance
    leg at the origin: stance leg a + b - delta_b, trailing leg a + b + delta_b, inter-leg angle
    alpha, both feet on the ground. Returns (q, step length), the step length of eq 44."""
    l1, l2 = w.a + w.b - delta_b, w.a + w.b + delta_b
    dx = np.sqrt(l1 ** 2 + l2 ** 2 - 2 * l1 * l2 * np.cos(alpha))  # eq 44
    # hip above the segment foot2 (-dx, 0) -> foot1 (0, 0): law of sines for the angle at foot1
    gamma1 = np.arcsin(np.clip(l2 * np.sin(alpha) / dx, -1, 1))  # angle between leg 1 and the ground
    if l2 ** 2 > l1 ** 2 + dx ** 2:  # obtuse at foot1
        gamma1 = np.pi - gamma1
    theta1 = -(np.pi / 2 - gamma1)  # the hip behind foot 1
    q = np.zeros(6)
    q[TelescopicBiped.PHI] = theta1
    q[TelescopicBiped.PSI] = alpha  # theta_2 = theta_1 + alpha; theta_H = theta_1 - theta_2 = -alpha
    q[TelescopicBiped.B1] = w.b - delta_b
    q[TelescopicBiped.B2] = w.b + delta_b
    q[TelescopicBiped.X] = l1 * np.sin(theta1)
    q[TelescopicBiped.Z] = l1 * np.cos(theta1)
    return q, float(dx)


def rigid_rotation_velocity(w, q, omega):
    """v of the whole walker (the telescopic biped or rimless wheel) turning rigidly at omega (rad/s,
    > 0 forward) about its stance foot at the origin."""
    v = np.zeros(w.model.nv)
    x, z = q[TelescopicBiped.X], q[TelescopicBiped.Z]
    v[TelescopicBiped.X], v[TelescopicBiped.Z] = omega * z, -omega * x  # omega y x r, r = (x, z)
    v[TelescopicBiped.PHI] = omega
    return v


def telescopic_biped_controller(w, delta_b=0.05, alpha=0.60, T_L1=0.40, T_L2=0.30, T_H=0.40, k_ankle=0.0,
                                kp=400.0, kd=40.0, profile="second_degree", swing_guard=0.0):
    """The output-following controller of seed 002 §4.2-4.3 (eqs 36-42): in each step the stance
    leg extends from b - delta_b to b + delta_b over T_L1, the swing leg shortens from b + delta_b
    to b - delta_b over T_L2 and the hip angle goes from -alpha to alpha over T_H (each a
    point-to-point `profile`, timed from heel strike), so that the next heel strike happens in the
    asymmetric posture (rear leg longer); the ankle torque u_a = -k_ankle theta_a. swing_guard (s):
    the swing foot cannot land this long after heel strike (it passes through the ground: scuffing
    mid-swing neglected, as the seed's model does; e.g. T_H); 0: any touch is a heel strike."""
    b = w.b
    parts = [flexdyn.PointToPointTrajectory([b - delta_b], [b + delta_b], T_L1, profile),
             flexdyn.PointToPointTrajectory([b + delta_b], [b - delta_b], T_L2, profile),
             flexdyn.PointToPointTrajectory([-alpha], [alpha], T_H, profile)]
    desired = flexdyn.StackedTrajectory(parts)
    phases = []
    for stance in (1, 2):
        C, spring = w.stance_outputs(stance)
        phases.append(flexdyn.OutputPhase(f"leg{stance}_stance", [f"foot{stance}"], C, desired, spring=spring,
                                          spring_stiffness=k_ankle, swing_guard=swing_guard))
    return flexdyn.OutputFollowingController(w.model, w.S, phases, kp=np.full(3, float(kp)), kd=np.full(3, float(kd)))
