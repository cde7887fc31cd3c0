"""Seed 002 §2: the rimless wheel and its closed-form gait (flexdyn.walkers)."""
from dataclasses import dataclass

import numpy as np

import flexdyn

from ._planar import planar_base, slope_normal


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
