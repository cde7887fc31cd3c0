// Gait descriptors of a walker's hybrid simulation (seed 002 §4.3-4.4, eqs 46-48; SPEC §3).
// A step runs from one heel strike (a Touchdown event of simulate() on a ContactModel) to the
// next. Per step, from the simulation's own events and outputs:
//   period           T = t_{k+1} - t_k                                          (s)
//   step length      the distance along the walking axis between the two steps' stance feet (m)
//   walking speed    step length / T                                            (m/s)
//   energy           the mechanical energy K + P just after the strike that opens the step, just
//                    before the one that ends it, and what that strike dissipates (J);
//                    P = -sum m_i g . c_i (zero at the world origin)
//   input work       W = integral over the step of sum_j |p_j| (eq 46), p_j each actuator's
//                    power at the output times, by the trapezoidal rule (J)
//   specific         epsilon = W / (M g step length): energy per weight and distance
//   resistance       (dimensionless, the seed's efficiency measure)
// and the zero-moment point of a flat foot with an ankle torque u_a: X_zmp = -u_a / R_z (eq 48),
// from the ankle along the walking direction (R_z the stance foot's normal force).
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "flexdyn/contact/contact_model.hpp"
#include "flexdyn/model/data.hpp"
#include "flexdyn/simulation/result.hpp"

namespace flexdyn {

/// K = v^T M v / 2 (CRBA, with the armature) and P = -sum_i m_i g . c_i, c_i the world centre of
/// mass of body i, of a rigid robot at (q, v).
struct MechanicalEnergy {
  double kinetic = 0, potential = 0;
  double total() const { return kinetic + potential; }
};
MechanicalEnergy mechanical_energy(const Model& model, Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& v);

/// World position of contact `contact` (its point on its frame) of cm at q (the robot's nq).
Eigen::Vector3d contact_position(const ContactModel& cm, Data& data, const Eigen::VectorXd& q, int contact);

/// X_zmp = -u_a / R_z (eq 48); NaN where the foot carries no load (R_z <= 0).
inline double zero_moment_point(double ankle_torque, double normal_force) {
  return normal_force > 0 ? -ankle_torque / normal_force : std::numeric_limits<double>::quiet_NaN();
}

struct GaitStep {
  double t_start = 0, t_end = 0;
  std::string stance;                 ///< the stance contact (the opening touchdown's)
  double foot_x = 0, next_foot_x = 0; ///< its position along the walking axis, the next stance foot's (m)
  double energy_after_strike = 0;     ///< K + P just after the strike that began the step (J)
  double energy_before_strike = 0;    ///< K + P just before the strike that ends it (J)
  double strike_loss = 0;             ///< what the ending strike dissipates (J)
  double input_work = std::numeric_limits<double>::quiet_NaN();  ///< W (J), when powers are given
  double period() const { return t_end - t_start; }
  double length() const { return next_foot_x - foot_x; }
  double speed() const { return length() / period(); }
};

struct Gait {
  std::vector<GaitStep> steps;
  double total_mass = 0, gravity = 0;
  /// The last complete step; SimulationError when there is none (fewer than two strikes).
  const GaitStep& last() const;
  /// epsilon = W / (M g step length) of step s.
  double specific_resistance(const GaitStep& s) const { return s.input_work / (total_mass * gravity * s.length()); }
  /// Whether the last `steps` periods and speeds agree to rtol (their spread <= rtol |mean|).
  bool converged(double rtol = 1e-6, int steps = 3) const;
};

/// The steps of `result`, a simulation of the rigid ContactModel cm. actuator_power: empty, or
/// one row per output time of each actuator's power (W), integrated in absolute value per step.
/// horizontal: the world axis the robot walks along (0: x). ArgumentError for a compliant-jointed
/// model, a power matrix of the wrong height or an axis outside 0..2.
Gait compute_gait(const ContactModel& cm, const SimulationResult& result, const Eigen::MatrixXd& actuator_power = {},
                  int horizontal = 0);

}  // namespace flexdyn
