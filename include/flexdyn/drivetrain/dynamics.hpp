// The equations of a lumped drivetrain (drivetrain/model.hpp; SPEC §2, seed 001 eqs 2.1-2.7: the
// wiper's three inertias, its gear couplings, the DC motor and the blade's rubber law), on any
// scalar (the autodiff scalar gives exact Jacobians: linearisation, estimation, the integrators'
// Newton matrices).
//   theta_i' = w_i
//   J_i w_i' = sum of the coupling torques on i + K_t i_k (its motors) + its torque inputs + tau_f,i
//   L i_k'   = V_k - R i_k - K_e w_m           (L = 0: i_k = (V_k - K_e w_m) / R)
//   z_i'     = w_i - sigma0 |w_i| z_i / g(|w_i|)  (LuGre elements)
// and the five energy accounts (model.hpp). The friction torque tau_f,i of a static law (Coulomb,
// Rubber, Stribeck) depends on how its zero-speed switch is treated (FrictionMode):
//   Slide(+1 / -1)  the sliding law with that sign of motion (the event-based simulation's modes)
//   Stick (0)       the element held at rest: w_i' = 0, tau_f,i = -(the other torques on i)
//   Regularised     -g(|w|) tanh(w / epsilon) - c w
//   Sign            the sliding law with sgn(w) (0 at w = 0, viscous part only)
// LuGre elements follow their bristle state whatever the mode.
#pragma once
#include <vector>

#include "flexdyn/compliance/backlash_law.hpp"
#include "flexdyn/config.hpp"
#include "flexdyn/drivetrain/model.hpp"
#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

enum class FrictionMode : int { SlideNegative = -1, Stick = 0, SlidePositive = 1, Regularised = 2, Sign = 3 };

/// The torques and currents behind one evaluation of the rates.
template <typename S>
struct DrivetrainTorques {
  VectorX<S> applied;   ///< per inertia: every torque but its friction (couplings, motors, inputs)
  VectorX<S> friction;  ///< per inertia: tau_f (0 without friction)
  VectorX<S> current;   ///< per motor (A)
};

namespace detail {

/// Coupling c's twist delta = theta_a / N - theta_b (the ground: theta_b = 0) and its rate.
template <typename S>
void coupling_twist(const DrivetrainCoupling& c, const VectorX<S>& x, int n, S& delta, S& rate) {
  delta = x[c.from] / S(c.ratio);
  rate = x[n + c.from] / S(c.ratio);
  if (c.to >= 0) {
    delta -= x[c.to];
    rate -= x[n + c.to];
  }
}

/// The coupling's torque split into its spring and damper parts, and the spring's energy. With a
/// clearance: nothing inside it, and a damper that never pulls the teeth together.
template <typename S>
void coupling_torque(const DrivetrainCoupling& c, const S& delta, const S& rate, S& elastic, S& damping, S& potential) {
  const S excess = dead_zone<S>(delta, c.backlash);
  elastic = S(c.stiffness) * excess;
  potential = S(0.5 * c.stiffness) * excess * excess;
  damping = S(c.damping) * rate;
  if (c.backlash > 0) {
    const double e = value_of(excess);
    if (e == 0.0 || value_of(elastic + damping) * e < 0) damping = -elastic;
  }
}

template <typename S>
S static_friction(const FrictionLaw& f, FrictionMode mode, const S& w, const S& applied, double epsilon) {
  switch (mode) {
    case FrictionMode::Stick:
      return -applied;
    case FrictionMode::SlidePositive:
      return -friction_level(f, magnitude(w)) - S(f.viscous) * w;
    case FrictionMode::SlideNegative:
      return friction_level(f, magnitude(w)) - S(f.viscous) * w;
    case FrictionMode::Regularised:
      return regularised_friction_torque(f, w, epsilon);
    case FrictionMode::Sign:
      return friction_torque(f, w);
  }
  return S(0);
}

}  // namespace detail

/// x' at (x, u): modes has one entry per inertia (ignored for inertias without a static law);
/// epsilon (rad/s) for the Regularised mode. tq receives the torques and currents.
template <typename S>
void drivetrain_rates(const DrivetrainModel& m, const DrivetrainLayout& L, const VectorX<S>& x, const VectorX<S>& u,
                      const std::vector<FrictionMode>& modes, double epsilon, VectorX<S>& xd, DrivetrainTorques<S>& tq) {
  const int n = L.n, nm = static_cast<int>(m.motors.size());
  xd.setZero(L.size);
  tq.applied.setZero(n);
  tq.friction.setZero(n);
  tq.current.setZero(nm);
  S input_power(0), damper_power(0), resistive_power(0), conversion_power(0), friction_power(0);
  for (int k = 0; k < nm; ++k) {
    const DcMotor& mo = m.motors[static_cast<std::size_t>(k)];
    const S w = x[n + mo.inertia];
    const int ik = L.current_of_motor[static_cast<std::size_t>(k)];
    const S i = ik >= 0 ? x[ik] : (u[k] - S(mo.back_emf) * w) / S(mo.resistance);
    if (ik >= 0) xd[ik] = (u[k] - S(mo.resistance) * i - S(mo.back_emf) * w) / S(mo.inductance);
    tq.current[k] = i;
    tq.applied[mo.inertia] += S(mo.torque_constant) * i;
    input_power += u[k] * i;
    resistive_power += S(mo.resistance) * i * i;
    conversion_power += S(mo.back_emf - mo.torque_constant) * i * w;
  }
  for (std::size_t j = 0; j < m.torque_inputs.size(); ++j) {
    const int b = m.torque_inputs[j].inertia;
    const S tau = u[nm + static_cast<int>(j)];
    tq.applied[b] += tau;
    input_power += tau * x[n + b];
  }
  for (const DrivetrainCoupling& c : m.couplings) {
    S delta, rate, elastic, damping, potential;
    detail::coupling_twist(c, x, n, delta, rate);
    detail::coupling_torque(c, delta, rate, elastic, damping, potential);
    const S tau = elastic + damping;
    if (c.to >= 0) tq.applied[c.to] += tau;
    tq.applied[c.from] -= tau / S(c.ratio);
    damper_power += damping * rate;
  }
  for (int i = 0; i < n; ++i) {
    const FrictionLaw& f = m.inertias[static_cast<std::size_t>(i)].friction;
    const S w = x[n + i];
    const int iz = L.bristle_of[static_cast<std::size_t>(i)];
    if (iz >= 0) {  // LuGre: z' and its torque; the bristles' energy is stored, not lost
      xd[iz] = lugre_bristle_rate(f, w, x[iz]);
      tq.friction[i] = lugre_torque(f, w, x[iz]);
      friction_power += -tq.friction[i] * w - S(f.sigma0) * x[iz] * xd[iz];
    } else if (f.kind != FrictionKind::None || f.viscous > 0) {
      tq.friction[i] = detail::static_friction(f, modes[static_cast<std::size_t>(i)], w, tq.applied[i], epsilon);
      friction_power += -tq.friction[i] * w;
    }
    xd[i] = w;
    const bool held = f.kind != FrictionKind::LuGre && modes[static_cast<std::size_t>(i)] == FrictionMode::Stick &&
                      (f.kind != FrictionKind::None || f.viscous > 0);
    xd[n + i] = held ? S(0) : (tq.applied[i] + tq.friction[i]) / S(m.inertias[static_cast<std::size_t>(i)].inertia);
  }
  xd[L.accounts + 0] = input_power;
  xd[L.accounts + 1] = friction_power;
  xd[L.accounts + 2] = damper_power;
  xd[L.accounts + 3] = resistive_power;
  xd[L.accounts + 4] = conversion_power;
}

// double version compiled in src/ (see config.hpp)
FLEXDYN_EXTERN_TEMPLATE void drivetrain_rates<double>(const DrivetrainModel&, const DrivetrainLayout&,
                                                      const VectorX<double>&, const VectorX<double>&,
                                                      const std::vector<FrictionMode>&, double, VectorX<double>&,
                                                      DrivetrainTorques<double>&);

/// The energy stored at x (J): kinetic, the couplings' springs, the inductors' 1/2 L i^2 and the
/// LuGre bristles' 1/2 sigma0 z^2. Its change equals the input work minus the four losses.
double drivetrain_energy(const DrivetrainModel& m, const Eigen::VectorXd& x);

/// x' with every static friction law regularised (FrictionSwitch::Regularised, epsilon > 0) or on
/// its sliding law with sgn(w) (epsilon <= 0); sizes checked (ArgumentError naming the argument).
Eigen::VectorXd drivetrain_rates(const DrivetrainModel& m, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                 double epsilon);

}  // namespace flexdyn
