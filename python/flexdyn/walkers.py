"""Planar walkers built in Python (seed 002): a model of the robot as a flexdyn Model, its feet as
point contacts against the ground (a ContactModel), and the closed forms that check them.

The walkers move in the x-z plane. Their floating base is the chain of a prismatic x joint, a
prismatic z joint and a revolute joint about y (the hub's pitch): three planar coordinates
q = (x, z, theta) with theta > 0 rolling forward (+x). The ground is the slope through the origin
descending along +x at angle ``slope``: normal n = (sin slope, 0, cos slope).

Example (docs/contact.md)::

    import flexdyn
    from flexdyn import walkers

    wheel = walkers.rimless_wheel(mass=2.0, leg_length=1.0, spokes=10, slope=0.08, hub_inertia=0.2)
    q0, v0 = walkers.rimless_wheel_state(wheel, omega=1.2)      # just after a heel strike
    res = flexdyn.simulate(wheel.model, q0, v0, t, method="erk", rtol=1e-11, atol=1e-12)
    strikes = [e for e in res.events if e.kind == "touchdown"]
"""
from dataclasses import dataclass

import numpy as np

import flexdyn


def planar_base(name):
    """A Model whose first three joints are the planar base x, z (prismatic) and pitch (revolute
    about y); returns (model, index of the pitch joint)."""
    m = flexdyn.Model()
    m.name = name
    jx = m.add_joint(0, "prismatic", [1, 0, 0], name="base_x")
    jz = m.add_joint(jx, "prismatic", [0, 0, 1], name="base_z")
    jp = m.add_joint(jz, "revolute", [0, 1, 0], name="base_pitch")
    return m, jp


def slope_normal(slope):
    """The unit normal of the ground descending along +x at angle `slope` (rad)."""
    return np.array([np.sin(slope), 0.0, np.cos(slope)])


@dataclass
class RimlessWheel:
    model: flexdyn.ContactModel
    mass: float
    leg_length: float
    spokes: int
    slope: float
    hub_inertia: float
    gravity: float

    @property
    def half_angle(self):
        """alpha = pi / spokes, half the angle between neighbouring spokes."""
        return np.pi / self.spokes


def rimless_wheel(mass=2.0, leg_length=1.0, spokes=10, slope=0.08, hub_inertia=0.2, friction=1.0, gravity=9.81):
    """The rimless wheel (McGeer 1990): a hub of `mass` and rotational inertia `hub_inertia` about
    its axle, `spokes` massless legs of `leg_length`, each foot a point contact with the slope
    (friction mu, plastic). Spoke k points at angle 2 pi k / spokes from straight down at theta = 0."""
    if spokes < 3:
        raise flexdyn.ArgumentError(f"rimless_wheel: spokes must be >= 3, got {spokes}")
    if not (mass > 0 and leg_length > 0 and hub_inertia >= 0):
        raise flexdyn.ArgumentError("rimless_wheel: mass and leg_length must be > 0 and hub_inertia >= 0")
    m, hub = planar_base("rimless_wheel")
    # the x and z rows need no inertia, pitch does: a point hub gets 1e-8 m l^2 (the dynamics differ
    # by that relative amount; far smaller floors make the contact's Delassus matrix so ill-conditioned
    # that its rank threshold drops the real constraint direction)
    i = max(hub_inertia, 1e-8 * mass * leg_length ** 2)
    m.append_body(hub, mass, [0, 0, 0], np.diag([i, i, i]))
    m.add_frame("hub", hub)
    m.gravity = np.array([0, 0, -gravity])
    cm = flexdyn.ContactModel(m)
    n = slope_normal(slope)
    for k in range(spokes):
        beta = 2 * np.pi * k / spokes
        cm.add_contact(f"foot{k}", "hub", point=[leg_length * np.sin(beta), 0, -leg_length * np.cos(beta)],
                       normal=n, friction=friction)
    return RimlessWheel(cm, mass, leg_length, spokes, slope, i if hub_inertia > 0 else 0.0, gravity)


def rimless_wheel_state(w, omega):
    """(q0, v0) just after a heel strike of foot 0 (at the origin), the trailing foot n-1 leaving
    the ground, the wheel turning forward at `omega` (rad/s): the stance leg at psi = slope - alpha
    from the vertical (the hub behind the foot)."""
    psi = w.slope - w.half_angle
    l = w.leg_length
    q0 = np.array([l * np.sin(psi), l * np.cos(psi), psi])  # hub = foot + l (sin psi, 0, cos psi); theta = psi
    v0 = np.array([omega * l * np.cos(psi), -omega * l * np.sin(psi), omega])
    return q0, v0


def rimless_wheel_limit_cycle(w):
    """The closed-form steady gait of the rimless wheel (McGeer 1990, "Passive dynamic walking";
    Coleman, Chatterjee and Ruina 1997, "Motions of a rimless spoked wheel"), derived in
    docs/contact.md#the-rimless-wheel: with J = I + m l^2 and alpha = pi / n,
      heel strike (angular momentum about the new foot):  omega+ = c omega-,  c = (I + m l^2 cos 2 alpha) / J
      stance (energy, psi from gamma - alpha to gamma + alpha): omega-^2 = omega+^2 + 4 m g l sin(alpha) sin(gamma) / J
    so omega-^2 = 4 m g l sin(alpha) sin(gamma) / (J (1 - c^2)), and the step period is
      T = integral over psi of dpsi / sqrt(omega+^2 + 2 m g l (cos(gamma - alpha) - cos psi) / J)
    (Gauss-Legendre quadrature, the integrand is smooth and positive). Returns a dict."""
    m, l, g, a, s = w.mass, w.leg_length, w.gravity, w.half_angle, w.slope
    J = w.hub_inertia + m * l * l
    c = (w.hub_inertia + m * l * l * np.cos(2 * a)) / J
    om_minus = np.sqrt(4 * m * g * l * np.sin(a) * np.sin(s) / (J * (1 - c * c)))
    om_plus = c * om_minus
    x, wts = np.polynomial.legendre.leggauss(64)
    lo, hi = s - a, s + a
    psi = 0.5 * (hi - lo) * x + 0.5 * (hi + lo)
    rate = np.sqrt(om_plus ** 2 + 2 * m * g * l * (np.cos(lo) - np.cos(psi)) / J)
    period = 0.5 * (hi - lo) * float(np.sum(wts / rate))
    passes = om_plus ** 2 > 2 * m * g * l * (1 - np.cos(lo)) / J  # over the top of the stance arc
    return {"omega_after_impact": float(om_plus), "omega_before_impact": float(om_minus), "step_period": period,
            "restitution_ratio": float(c), "passes_over_the_top": bool(passes)}


# ---- seed 002 §4: the planar telescopic-legged biped ------------------------------------------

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


# ---- seed 002 §3: the telescopic-legged rimless wheel -----------------------------------------

@dataclass
class TelescopicRimlessWheel:
    """The rimless wheel of seed 002 §3 (Fig 3) as a ContactModel: a hub of `hub_mass` (rotational
    inertia `hub_inertia`) on the planar base, `spokes` telescopic legs, leg j a prismatic joint
    'leg{j}' along the spoke at angle 2 pi j / spokes from straight down (q = b_j, the extension
    beyond leg_length) whose sliding part, of `leg_mass`, is a point at its foot (contact 'foot{j}'
    on the level ground z = 0). Coordinates: x, z, theta (the hub; theta > 0 rolling forward), then
    b_0 ... b_{n-1}; inputs: the legs' forces (S: nv x spokes). The legs are locked over impacts
    (seed 002 eq 35)."""
    model: flexdyn.ContactModel
    hub_mass: float
    hub_inertia: float
    leg_mass: float
    leg_length: float
    spokes: int
    gravity: float
    S: np.ndarray

    X, Z, THETA = range(3)

    @property
    def total_mass(self):
        return self.hub_mass + self.spokes * self.leg_mass

    @property
    def inter_leg_angle(self):
        return 2 * np.pi / self.spokes

    def extension(self, q, j):
        """b_j at q."""
        return q[3 + j]


def telescopic_rimless_wheel(hub_mass=10.0, hub_inertia=0.5, leg_mass=0.2, leg_length=1.0, spokes=8, friction=2.0,
                             gravity=9.81):
    """The telescopic-legged rimless wheel (defaults chosen: the seed's parameters are lost in its
    OCR; docs/contact.md#the-telescopic-legged-rimless-wheel)."""
    if spokes < 3:
        raise flexdyn.ArgumentError(f"telescopic_rimless_wheel: spokes must be >= 3, got {spokes}")
    for name, val in (("hub_mass", hub_mass), ("hub_inertia", hub_inertia), ("leg_mass", leg_mass),
                      ("leg_length", leg_length)):
        if not (val > 0 and np.isfinite(val)):
            raise flexdyn.ArgumentError(f"telescopic_rimless_wheel: {name} must be positive and finite, got {val}")
    m, hub = planar_base("telescopic_rimless_wheel")
    m.append_body(hub, hub_mass, [0, 0, 0], np.diag([hub_inertia] * 3))
    m.add_frame("hub", hub)
    feet = []
    for j in range(spokes):
        beta = 2 * np.pi * j / spokes
        u = np.array([np.sin(beta), 0.0, -np.cos(beta)])
        jl = m.add_joint(hub, "prismatic", u, name=f"leg{j}")
        m.append_body(jl, leg_mass, leg_length * u, np.zeros((3, 3)))
        m.add_frame(f"leg{j}", jl)
        feet.append(leg_length * u)
    m.gravity = np.array([0, 0, -gravity])
    cm = flexdyn.ContactModel(m)
    for j in range(spokes):
        cm.add_contact(f"foot{j}", f"leg{j}", point=feet[j], normal=[0, 0, 1], friction=friction)
        cm.lock_at_impact(f"leg{j}")
    S = np.zeros((3 + spokes, spokes))
    S[3:, :] = np.eye(spokes)
    return TelescopicRimlessWheel(cm, hub_mass, hub_inertia, leg_mass, leg_length, spokes, gravity, S)


def telescopic_rimless_wheel_posture(w, extension_ratio):
    """The heel-strike posture seen just after the strike of foot 0 at the origin: the trailing leg
    n-1 at extension_ratio * leg_length (extended over the last step), the new stance leg 0 at
    leg_length, both feet on the ground (the trailing one a micrometre above it, so that only foot
    0 is closed at the start). Returns (q, step length)."""
    l1, l2, a = w.leg_length, extension_ratio * w.leg_length, w.inter_leg_angle
    theta = np.arctan2(l2 * np.cos(a) - l1, l2 * np.sin(a))  # both feet at z = 0
    q = np.zeros(w.model.nq)
    q[w.THETA] = theta
    q[w.X], q[w.Z] = l1 * np.sin(theta), l1 * np.cos(theta)
    q[3 + w.spokes - 1] = l2 - l1 - 1e-6
    step = float(np.sqrt(l1 ** 2 + l2 ** 2 - 2 * l1 * l2 * np.cos(a)))
    return q, step


def telescopic_rimless_wheel_controller(w, extension_ratio=1.15, T_set=0.5, kp=400.0, kd=40.0,
                                        profile="second_degree"):
    """Stance-leg extension control (seed 002 §3): from each heel strike the new stance leg extends
    from leg_length to extension_ratio * leg_length over T_set, the leg that was stance shortens
    back over T_set, the others hold their length; output following of all the legs' extensions
    through the constrained dynamics of the stance foot (flexdyn.OutputFollowingController), one
    phase per stance foot."""
    n, e = w.spokes, (extension_ratio - 1.0) * w.leg_length
    if not (extension_ratio > 0 and np.isfinite(extension_ratio)) or not (T_set > 0):
        raise flexdyn.ArgumentError("telescopic_rimless_wheel_controller: extension_ratio and T_set must be positive")
    C = np.zeros((n, w.model.nv))
    C[:, 3:] = np.eye(n)
    phases = []
    for k in range(n):
        parts = []
        for j in range(n):
            start, end = (0.0, e) if j == k else (e, 0.0) if j == (k - 1) % n else (0.0, 0.0)
            parts.append(flexdyn.PointToPointTrajectory([start], [end], T_set, profile))
        phases.append(flexdyn.OutputPhase(f"foot{k}_stance", [f"foot{k}"], C, flexdyn.StackedTrajectory(parts)))
    return flexdyn.OutputFollowingController(w.model, w.S, phases, kp=np.full(n, float(kp)), kd=np.full(n, float(kd)))


# ---- seed 003 §3: the dual-mass wall-flip model ---------------------------------------------

@dataclass
class DualMass:
    """A planar two-body runner after seed 003's simplified wall-flip model (Fig 3-1): a lower body
    (the legs) and an upper body (trunk, arms, head) joined at the waist, the legs' length variable.

    Coordinates (v): x, z, theta (the planar base at the waist; theta turns the legs about +y, the
    foot at waist + l (-sin theta, -cos theta)), l (the waist-to-foot length, a prismatic joint),
    psi (the waist joint: the trunk points along (sin(theta + psi), cos(theta + psi))). One foot
    point touches the wall x = wall_x (contact 'wall') or the ground z = 0 ('ground'). The leg
    and waist joints are locked over impacts. Masses and lengths are chosen here (the seed's are lost
    in its OCR): an adult of 60 kg, trunk 35 kg with its centre 0.3 m above the waist, thigh 16 kg
    0.2 m below it, shank and foot 9 kg 0.25 m above the foot."""
    model: flexdyn.ContactModel
    mass: float
    wall_x: float
    S: np.ndarray  # nv x 2: the inputs (leg force, waist torque)

    X, Z, THETA, LEG, WAIST = range(5)

    def foot(self, q):
        """World (x, z) of the foot."""
        return np.array([q[self.X] - q[self.LEG] * np.sin(q[self.THETA]), q[self.Z] - q[self.LEG] * np.cos(q[self.THETA])])

    def trunk_angle(self, q):
        """theta + psi: the trunk's angle from the vertical (a backflip turns it by -2 pi)."""
        return q[self.THETA] + q[self.WAIST]


def dual_mass(trunk_mass=35.0, thigh_mass=16.0, shank_mass=9.0, wall_x=1.0, friction=1.0, gravity=9.81):
    m, base = planar_base("dual_mass")
    m.append_body(base, thigh_mass, [0, 0, -0.2], np.diag([0.21, 0.21, 0.01]))
    m.add_frame("thigh", base)
    jl = m.add_joint(base, "prismatic", [0, 0, -1], name="leg")
    m.append_body(jl, shank_mass, [0, 0, 0.25], np.diag([0.19, 0.19, 0.01]))
    m.add_frame("shank", jl)
    jw = m.add_joint(base, "revolute", [0, 1, 0], name="waist")
    m.append_body(jw, trunk_mass, [0, 0, 0.3], np.diag([1.05, 1.05, 0.05]))
    m.add_frame("trunk", jw)
    m.gravity = np.array([0, 0, -gravity])
    cm = flexdyn.ContactModel(m)
    cm.add_contact("wall", "shank", normal=[-1, 0, 0], offset=-wall_x, friction=friction)
    cm.add_contact("ground", "shank", normal=[0, 0, 1], friction=friction)
    cm.lock_at_impact("leg")
    cm.lock_at_impact("waist")
    S = np.zeros((5, 2))
    S[DualMass.LEG, 0] = S[DualMass.WAIST, 1] = 1.0
    return DualMass(cm, trunk_mass + thigh_mass + shank_mass, wall_x, S)


# ---- a compliant-jointed leg landing -------------------------------------------------------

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
