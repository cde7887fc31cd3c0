"""Seed 003 §3: the dual-mass wall-flip model (flexdyn.walkers)."""
from dataclasses import dataclass

import numpy as np

import flexdyn

from ._planar import planar_base


OFFSETS = (0.2, 0.25, 0.3)     # the bodies' centres (DualMass.offsets), m
INERTIAS = (0.21, 0.19, 1.05)  # their pitch inertias (DualMass.inertias), kg m^2


@dataclass
class DualMass:
    """A planar two-body runner after seed 003's simplified wall-flip model (Fig 3-1): a lower body
    (the legs) and an upper body (trunk, arms, head) joined at the waist, the legs' length variable.

    Coordinates (v): x, z, theta (the planar base at the waist; theta turns the legs about +y, the
    foot at waist + l (-sin theta, -cos theta)), l (the waist-to-foot length, a prismatic joint),
    psi (the waist joint: the trunk points along (sin(theta + psi), cos(theta + psi))). In the seed's
    angles (eqs 3.3-3.4, Tables 2-3 and 2-4: the body angle measured at the foot from the vertical,
    the waist angle between trunk and legs) a runner facing a wall at +x has body angle -theta and
    waist angle psi. One foot point touches the wall x = wall_x (contact 'wall') or the ground z = 0
    ('ground'). The leg and waist joints are locked over impacts. The third input is the sole's
    equivalent moment about the foot point (seed 003 §3.2.3, u = [F, tau, M_f]): the wall's pressure
    on a sole pressed flat against it, its centre of pressure a distance d from the foot point
    along the wall, puts M_f = -d N on the legs (N the normal force), so |M_f| <= sole N keeps the
    centre of pressure on the sole (a generalized force on theta, reacted by the wall; it acts
    only in a phase that prescribes it). Masses and lengths are chosen here
    (the seed's are lost in its OCR): an adult of 60 kg, trunk 35 kg with its centre 0.3 m above the
    waist, thigh 16 kg 0.2 m below it, shank and foot 9 kg 0.25 m above the foot."""
    model: flexdyn.ContactModel
    mass: float
    wall_x: float
    S: np.ndarray  # nv x 3: the inputs (leg force, waist torque, the sole's moment on the legs)
    masses: tuple    # thigh, shank, trunk (kg)
    offsets: tuple   # thigh centre below the waist, shank centre above the foot, trunk centre above the waist (m)
    inertias: tuple  # about each centre, about y (kg m^2)
    head: float = 0.75                        # the top of the head above the waist (m), for clearances
    sole: float = 0.1                         # how far the sole reaches either side of the foot point (m)

    X, Z, THETA, LEG, WAIST = range(5)

    def foot(self, q):
        """World (x, z) of the foot."""
        return np.array([q[self.X] - q[self.LEG] * np.sin(q[self.THETA]), q[self.Z] - q[self.LEG] * np.cos(q[self.THETA])])

    def trunk_angle(self, q):
        """theta + psi: the trunk's angle from the vertical (a backflip turns it by -2 pi)."""
        return q[self.THETA] + q[self.WAIST]

    def head_top(self, q):
        """World (x, z) of the top of the head (on the trunk's axis, `head` above the waist)."""
        a = self.trunk_angle(q)
        return np.array([q[self.X] + self.head * np.sin(a), q[self.Z] + self.head * np.cos(a)])

    def _bodies(self, q, v):
        """Per body (thigh, shank, trunk): centre (x, z), its velocity, the body's pitch rate."""
        x, z, th, l, psi = (q[i] for i in range(5))
        xd, zd, thd, ld, psid = (v[i] for i in range(5))
        d_th, d_sh, d_tr = self.offsets
        s, c = np.sin(th), np.cos(th)
        st, ct = np.sin(th + psi), np.cos(th + psi)
        r_sh = l - d_sh
        centres = [np.array([x - d_th * s, z - d_th * c]),
                   np.array([x - r_sh * s, z - r_sh * c]),
                   np.array([x + d_tr * st, z + d_tr * ct])]
        velocities = [np.array([xd - d_th * c * thd, zd + d_th * s * thd]),
                      np.array([xd - ld * s - r_sh * c * thd, zd - ld * c + r_sh * s * thd]),
                      np.array([xd + d_tr * ct * (thd + psid), zd - d_tr * st * (thd + psid)])]
        return centres, velocities, [thd, thd, thd + psid]

    def centre_of_mass(self, q, v=None):
        """World (x, z) of the centre of mass; with v also its velocity: ((x, z), (xd, zd))."""
        centres, vels, _ = self._bodies(q, np.zeros(5) if v is None else v)
        m = np.asarray(self.masses)
        c = sum(mi * ci for mi, ci in zip(m, centres)) / m.sum()
        if v is None:
            return c
        return c, sum(mi * vi for mi, vi in zip(m, vels)) / m.sum()

    def angular_momentum(self, q, v):
        """The angular momentum about the centre of mass, about +y (kg m^2/s; negative turns backwards,
        away from the wall): sum m (r x r_dot)_y + I w over the three bodies."""
        centres, vels, rates = self._bodies(q, v)
        c, cd = self.centre_of_mass(q, v)
        H = 0.0
        for mi, Ii, ri, vi, wi in zip(self.masses, self.inertias, centres, vels, rates):
            r, rd = ri - c, vi - cd
            H += mi * (r[1] * rd[0] - r[0] * rd[1]) + Ii * wi
        return H


def dual_mass(trunk_mass=35.0, thigh_mass=16.0, shank_mass=9.0, wall_x=1.0, friction=1.0, gravity=9.81):
    thigh, shank, trunk = OFFSETS
    I = INERTIAS
    m, base = planar_base("dual_mass")
    m.append_body(base, thigh_mass, [0, 0, -thigh], np.diag([I[0], I[0], 0.01]))
    m.add_frame("thigh", base)
    jl = m.add_joint(base, "prismatic", [0, 0, -1], name="leg")
    m.append_body(jl, shank_mass, [0, 0, shank], np.diag([I[1], I[1], 0.01]))
    m.add_frame("shank", jl)
    jw = m.add_joint(base, "revolute", [0, 1, 0], name="waist")
    m.append_body(jw, trunk_mass, [0, 0, trunk], np.diag([I[2], I[2], 0.05]))
    m.add_frame("trunk", jw)
    m.gravity = np.array([0, 0, -gravity])
    cm = flexdyn.ContactModel(m)
    cm.add_contact("wall", "shank", normal=[-1, 0, 0], offset=-wall_x, friction=friction)
    cm.add_contact("ground", "shank", normal=[0, 0, 1], friction=friction)
    cm.lock_at_impact("leg")
    cm.lock_at_impact("waist")
    S = np.zeros((5, 3))
    S[DualMass.LEG, 0] = S[DualMass.WAIST, 1] = S[DualMass.THETA, 2] = 1.0
    return DualMass(cm, trunk_mass + thigh_mass + shank_mass, wall_x, S, masses=(thigh_mass, shank_mass, trunk_mass),
                    offsets=(thigh, shank, trunk), inertias=I)


@dataclass
class WallFlipPlan:
    """The motion sequence of a wall flip for the dual-mass model (seed 003 §3.2), tracked by
    output following of the leg length l and the waist angle psi (eqs 3.18-3.19). Angles in rad,
    lengths in m, times in s; the seed's body angle is -theta (walkers.DualMass).

    Touchdown: the foot lands on the wall at foot_height, the runner arriving at approach_speed
    (toward the wall) and rise (upward), body angle body_angle, leg length leg_length, waist angle
    waist_angle. Wall stance (timed from the touchdown): l held until push_fraction wall_time,
    then extended to leg_takeoff by wall_time, psi from waist_angle to waist_takeoff over
    wall_time (both rest-to-rest, second-degree profile); the stance ends when the wall's normal
    force reaches zero. Flight (timed from the lift-off): tuck to (leg_tuck, waist_tuck) in
    tuck_time, hold, open from open_time (at least tuck_time) to (leg_landing, waist_landing) in
    tuck_time (natural cubic splines, knots every 20 ms while held). Landing
    (timed from the ground touchdown): the leg shortens by 0.15 m in 0.2 s, the waist holds.
    The sole's moment on the wall (DualMass, input 2): sole_moment sin^2(pi tau / sole_time) for
    the first sole_time of the stance, then 0 (negative turns the runner backward; 0: a point foot);
    the other phases have none.
    The default is the sequence CHOSEN in flexdyn.experiments.wall_flip."""
    approach_speed: float = 1.3706
    rise: float = 0.4352
    foot_height: float = 1.2
    body_angle: float = 1.3726
    leg_length: float = 0.98
    waist_angle: float = 1.669
    push_fraction: float = 0.931
    leg_takeoff: float = 0.755
    waist_takeoff: float = -0.8443
    wall_time: float = 0.3564
    leg_tuck: float = 0.546
    waist_tuck: float = 3.2127
    tuck_time: float = 0.1187
    open_time: float = 0.4198
    leg_landing: float = 0.6
    waist_landing: float = 0.0392
    sole_moment: float = 0.0
    sole_time: float = 0.1
    gain: float = 400.0  # K_P = gain, K_D = 2 sqrt(gain) (critically damped output error)


def wall_flip_start(w, plan):
    """(q0, v0): the runner at the instant its foot reaches the wall (the simulation starts with
    the impact)."""
    q0 = np.zeros(5)
    th = -plan.body_angle
    q0[DualMass.THETA], q0[DualMass.LEG], q0[DualMass.WAIST] = th, plan.leg_length, plan.waist_angle
    q0[DualMass.X] = w.wall_x + plan.leg_length * np.sin(th)
    q0[DualMass.Z] = plan.foot_height + plan.leg_length * np.cos(th)
    v0 = np.zeros(5)
    v0[DualMass.X], v0[DualMass.Z] = plan.approach_speed, plan.rise
    return q0, v0


def _tuck(start, tucked, landing, p):
    """start -> tucked in tuck_time, held (knots every 20 ms or closer, so that the natural spline
    does not bulge between them), -> landing from open_time on, in tuck_time."""
    hold = max(p.open_time - p.tuck_time, 0.0)
    n = max(1, int(np.ceil(hold / 0.02)))
    times = [0.0, *np.linspace(p.tuck_time, p.tuck_time + hold, n + 1), p.tuck_time + hold + p.tuck_time]
    values = [start] + [tucked] * (n + 1) + [landing]
    return flexdyn.SplineTrajectory(np.asarray(times), np.asarray(values, dtype=float)[:, None])


def _sole_moment(p):
    """The prescribed sole moment on the wall: the sin^2 hump on knots every 5 ms, then zero knots
    every 5 ms for 1 s (a natural spline rings after the hump: 1.2e-3 of the peak in its first
    5 ms, then smaller by a factor of 0.27 per knot)."""
    if p.sole_moment == 0.0:
        return None
    n = max(4, int(np.ceil(p.sole_time / 0.005)))
    tt = np.linspace(0.0, p.sole_time, n + 1)
    tail = p.sole_time + 0.005 * np.arange(1, 201)
    times = np.concatenate([tt, tail])
    values = np.concatenate([p.sole_moment * np.sin(np.pi * tt / p.sole_time) ** 2, np.zeros(tail.size)])
    return flexdyn.SplineTrajectory(times, values[:, None])


def wall_flip_controller(w, plan):
    """(controller, desired): the OutputFollowingController of the plan's three phases ('wall',
    'flight', 'landing': stance on the wall, none, on the ground) and each phase's desired (l, psi)
    trajectory, timed from the phase's start."""
    p = plan
    P = flexdyn.PointToPointTrajectory
    C = np.zeros((2, 5))
    C[0, DualMass.LEG] = C[1, DualMass.WAIST] = 1.0
    T = p.wall_time
    desired = {
        "wall": flexdyn.StackedTrajectory([P([p.leg_length], [p.leg_takeoff], (1 - p.push_fraction) * T, t0=p.push_fraction * T),
                                           P([p.waist_angle], [p.waist_takeoff], T)]),
        "flight": flexdyn.StackedTrajectory([_tuck(p.leg_takeoff, p.leg_tuck, p.leg_landing, p),
                                             _tuck(p.waist_takeoff, p.waist_tuck, p.waist_landing, p)]),
        "landing": flexdyn.StackedTrajectory([P([p.leg_landing], [p.leg_landing - 0.15], 0.2),
                                              P([p.waist_landing], [p.waist_landing], 0.2)]),
    }
    stance = {"wall": ["wall"], "flight": [], "landing": ["ground"]}
    prescribed = {"wall": _sole_moment(p), "flight": None, "landing": None}
    inputs = [0, 1]  # the leg force and the waist torque track; the sole's moment is prescribed (or 0)
    phases = [flexdyn.OutputPhase(name, stance[name], C, desired[name], inputs=inputs, prescribed=prescribed[name])
              for name in desired]
    kp = np.full(3, float(p.gain))  # the third (the sole's moment) is prescribed: its gain is not used
    ctrl = flexdyn.OutputFollowingController(w.model, w.S, phases, kp=kp, kd=2 * np.sqrt(kp))
    return ctrl, desired
