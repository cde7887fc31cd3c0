"""The walkers' planar floating base and sloped ground (flexdyn.walkers)."""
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
