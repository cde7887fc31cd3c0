"""Seed 003 §3: the dual-mass wall-flip model (flexdyn.walkers)."""
from dataclasses import dataclass

import numpy as np

import flexdyn

from ._planar import planar_base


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
