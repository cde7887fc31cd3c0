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

from ._planar import planar_base, slope_normal  # noqa: F401
from ._rimless_wheel import RimlessWheel, rimless_wheel, rimless_wheel_state, rimless_wheel_limit_cycle  # noqa: F401
from ._telescopic_biped import TelescopicBiped, telescopic_biped, telescopic_impact_posture, rigid_rotation_velocity, telescopic_biped_controller  # noqa: F401
from ._telescopic_wheel import TelescopicRimlessWheel, telescopic_rimless_wheel, telescopic_rimless_wheel_posture, telescopic_rimless_wheel_controller  # noqa: F401
from ._dual_mass import DualMass, WallFlipPlan, dual_mass, wall_flip_controller, wall_flip_start  # noqa: F401
from ._compliant_leg import CompliantLeg, compliant_leg  # noqa: F401

__all__ = ['planar_base', 'slope_normal', 'RimlessWheel', 'rimless_wheel', 'rimless_wheel_state', 'rimless_wheel_limit_cycle', 'TelescopicBiped', 'telescopic_biped', 'telescopic_impact_posture', 'rigid_rotation_velocity', 'telescopic_biped_controller', 'TelescopicRimlessWheel', 'telescopic_rimless_wheel', 'telescopic_rimless_wheel_posture', 'telescopic_rimless_wheel_controller', 'DualMass', 'dual_mass', 'WallFlipPlan', 'wall_flip_start', 'wall_flip_controller', 'CompliantLeg', 'compliant_leg']
