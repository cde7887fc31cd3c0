"""Gait descriptors of a walker's hybrid simulation (seed 002 §4.3-4.4, Figs 13-14), computed by
the engine (include/flexdyn/contact/gait.hpp; the same in C++).

A step runs from one heel strike (a "touchdown" event of flexdyn.simulate on a ContactModel) to
the next. For each step (flexdyn.GaitStep), from the simulation's own events and outputs:

    period          T = t_{k+1} - t_k                                          (s)
    step length     the horizontal distance between the stance feet of the two steps (m)
    walking speed   step length / T                                            (m/s)
    energy          the mechanical energy K + P just before and just after each strike, and the
                    energy the strike dissipates (J); P = -sum m_i g . c_i (zero at the world origin)
    input work      W = integral over the step of sum_j |w_j y_j'| (eq 46): each actuator's
                    absolute power, integrated by the trapezoidal rule on the output times (J)
    specific        epsilon = (W / T) / (M g v) = W / (M g step length): energy per weight and
    resistance      distance (dimensionless; the seed's efficiency measure)

and, for a walker with an ankle torque u_a on a flat foot, the zero-moment point

    X_zmp = -u_a / R_z                                                          (seed eq 48)

measured from the ankle along the walking direction (R_z the stance foot's normal force).
Example: flexdyn.experiments.telescopic_biped.
"""
import numpy as np

import flexdyn
from flexdyn import Gait, GaitStep  # noqa: F401  (the engine's result types)

_zmp = np.vectorize(flexdyn.zero_moment_point, otypes=[float])


def mechanical_energy(model, q, v):
    """(kinetic, potential) energy of a rigid Model at (q, v): K = v M v / 2 (CRBA, with the
    armature), P = -sum_i m_i g . c_i with c_i the world centre of mass of body i."""
    return flexdyn.mechanical_energy(model, q, v)


def contact_position(cm, q, contact):
    """World position of a contact point of the ContactModel cm at q."""
    return flexdyn.contact_position(cm, q, contact)


def zmp(ankle_torque, normal_force):
    """X_zmp = -u_a / R_z (seed eq 48) over arrays: where on a flat foot the ground reaction acts,
    measured from the ankle (u_a > 0 turning the stance leg forward, i.e. about +y for walking along
    +x); NaN where the foot carries no load."""
    return _zmp(ankle_torque, normal_force)


def gait(cm, res, actuator_power=None, horizontal=0):
    """The steps of a simulation result `res` of the rigid ContactModel `cm` (flexdyn.Gait: steps,
    last(), descriptors(step=None), converged(rtol, steps), specific_resistance(step=None)).

    actuator_power: None, or an array (len(res.t) x n_actuators) of each actuator's power at the
    output times (W), integrated in absolute value per step (eq 46). horizontal: the world axis the
    robot walks along (0: x). The stance foot of a step is the contact of its opening touchdown;
    the first step starts at the first touchdown."""
    return flexdyn.compute_gait(cm, res, actuator_power, horizontal)
