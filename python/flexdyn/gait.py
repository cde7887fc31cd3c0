"""Gait descriptors of a walker's hybrid simulation (seed 002 §4.3-4.4, Figs 13-14).

A step runs from one heel strike (a "touchdown" event of flexdyn.simulate on a ContactModel) to
the next. For each step, from the simulation's own events and outputs:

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
from dataclasses import dataclass, field

import numpy as np

import flexdyn

_trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy 2 renamed it


def mechanical_energy(model, q, v, data=None):
    """(kinetic, potential) energy of a rigid Model at (q, v): K = v M v / 2 (CRBA, with the
    armature), P = -sum_i m_i g . c_i with c_i the world centre of mass of body i."""
    d = data if data is not None else model.create_data()
    M = flexdyn.crba(model, d, q)
    flexdyn.forward_kinematics(model, d, q)
    g = np.asarray(model.gravity)[:3]
    P = 0.0
    for i in range(1, model.njoints):
        m = model.body_mass(i)
        if m == 0:
            continue
        oMi = d.oMi[i]
        c = oMi[:3, :3] @ np.asarray(model.body_com(i)) + oMi[:3, 3]
        P -= m * float(g @ c)
    return 0.5 * float(v @ M @ v), P


def contact_position(cm, q, contact, data=None):
    """World position of a contact point of the ContactModel cm at q."""
    c = cm.contact(contact)
    robot = cm.robot
    d = data if data is not None else robot.create_data()
    flexdyn.forward_kinematics(robot, d, q)
    X = flexdyn.frame_placement(robot, d, c["frame"])
    return X[:3, :3] @ np.asarray(c["point"]) + X[:3, 3]


def zmp(ankle_torque, normal_force):
    """X_zmp = -u_a / R_z (seed eq 48): where on a flat foot the ground reaction acts, measured from
    the ankle (u_a > 0 turning the stance leg forward, i.e. about +y for walking along +x)."""
    R = np.asarray(normal_force, dtype=float)
    return np.where(R > 0, -np.asarray(ankle_torque, dtype=float) / np.where(R > 0, R, 1.0), np.nan)


@dataclass
class Step:
    t_start: float
    t_end: float
    stance: str                 # the stance contact during the step
    foot_x: float               # its horizontal position (m)
    next_foot_x: float          # the next stance foot's (m)
    energy_after_strike: float  # K + P just after the strike that began the step (J)
    energy_before_strike: float # K + P just before the strike that ends it (J)
    strike_loss: float          # what the ending strike dissipates (J)
    input_work: float = float("nan")  # W (J), when the actuators' powers are given

    @property
    def period(self):
        return self.t_end - self.t_start

    @property
    def length(self):
        return self.next_foot_x - self.foot_x

    @property
    def speed(self):
        return self.length / self.period


@dataclass
class Gait:
    steps: list = field(default_factory=list)
    total_mass: float = 0.0
    gravity: float = 9.81

    def last(self):
        if not self.steps:
            raise flexdyn.SimulationError("gait: fewer than two heel strikes, no complete step")
        return self.steps[-1]

    def specific_resistance(self, step=None):
        s = step or self.last()
        return s.input_work / (self.total_mass * self.gravity * s.length)

    def descriptors(self, step=None):
        """The seed's gait descriptors of one step (default: the last) as a dict."""
        s = step or self.last()
        return {"walking_speed": s.speed, "step_length": s.length, "step_period": s.period,
                "energy_after_strike": s.energy_after_strike, "energy_before_strike": s.energy_before_strike,
                "strike_loss": s.strike_loss, "input_work": s.input_work,
                "mean_input_power": s.input_work / s.period,
                "specific_resistance": self.specific_resistance(s)}

    def converged(self, rtol=1e-6, steps=3):
        """Whether the last `steps` periods and speeds agree to rtol (a steady gait)."""
        if len(self.steps) < steps:
            return False
        p = np.array([s.period for s in self.steps[-steps:]])
        v = np.array([s.speed for s in self.steps[-steps:]])
        return bool(np.ptp(p) <= rtol * p.mean() and np.ptp(v) <= rtol * abs(v.mean()))


def gait(cm, res, actuator_power=None, horizontal=0):
    """The steps of a simulation result `res` of the ContactModel `cm` (see the module's text).

    actuator_power: None, or an array (len(res.t) x n_actuators) of each actuator's power at the
    output times (W), integrated in absolute value per step (eq 46). horizontal: the world axis the
    robot walks along (0: x). The stance foot of a step is the contact of its opening touchdown,
    read while it sticks; the first step starts at the first touchdown."""
    strikes = [e for e in res.events if e.kind == "touchdown"]
    robot = cm.robot
    d = robot.create_data()
    g = float(np.linalg.norm(np.asarray(robot.gravity)[:3]))
    mass = sum(robot.body_mass(i) for i in range(1, robot.njoints))
    out = Gait(total_mass=mass, gravity=g)
    energy = lambda q, v: sum(mechanical_energy(robot, q, v, d))  # noqa: E731
    t = np.asarray(res.t)
    p = None if actuator_power is None else np.abs(np.asarray(actuator_power)).sum(axis=1)
    for a, b in zip(strikes[:-1], strikes[1:]):
        x0 = contact_position(cm, a.q, a.contact_name, d)[horizontal]
        x1 = contact_position(cm, b.q, b.contact_name, d)[horizontal]
        e_after = energy(a.q, a.v_after)
        e_before = energy(b.q, b.v_before)
        loss = e_before - energy(b.q, b.v_after)
        s = Step(a.t, b.t, a.contact_name, x0, x1, e_after, e_before, loss)
        if p is not None:
            sel = (t >= a.t) & (t <= b.t)
            s.input_work = float(_trapezoid(p[sel], t[sel])) if sel.sum() > 1 else float("nan")
        out.steps.append(s)
    return out
