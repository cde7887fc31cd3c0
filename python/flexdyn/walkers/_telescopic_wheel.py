"""Seed 002 §3: the telescopic-legged rimless wheel and its stance-leg extension control (flexdyn.walkers)."""
from dataclasses import dataclass

import numpy as np

import flexdyn

from ._planar import planar_base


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
