// Parameters of a compliant joint (SPEC §1.3-1.4): a 6-DOF spring-dashpot
// between the two links, a backlash clearance about the joint axis, and the
// actuator (rotor inertia and damping, gear ratio, motor constant), and friction on the rotor
// and in the joint's bearing (compliance/friction_law.hpp, regularised at zero speed).
// Stiffness and damping matrices are 3x3, symmetric, in the joint frame.
#pragma once
#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "flexdyn/compliance/friction_law.hpp"
#include "flexdyn/exception.hpp"
#include "flexdyn/model/magnitudes.hpp"
#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

/// How the moment about the joint axis depends on the deformation inside and outside the clearance.
enum class BacklashLaw {
  /// Seed Fig 7.4: spring + damper outside |delta_a| <= b, damper only inside.
  ///   delta_a >  b: n_a = -k (delta_a - b) - c delta_a_dot
  ///   |delta_a| <= b: n_a = -c delta_a_dot
  ///   delta_a < -b: n_a = -k (delta_a + b) - c delta_a_dot
  PiecewiseLinear,
  /// Tooth impact: n_a = -sign(delta_a) (k_h p^e + lambda p^e p_dot), p = |delta_a| - b > 0
  /// (Hertz law, e = 1.5, with Hunt-Crossley damping); no moment inside the clearance.
  Hertz,
  /// As PiecewiseLinear outside the clearance, but the moment never pulls the teeth together:
  /// if spring + damper would change sign (separating teeth), the moment is zero
  /// (Modelica's ElastoBacklash); no moment inside the clearance.
  ContinuousTorque
};

/// How the joint is driven.
enum class DriveType {
  Passive,  ///< no actuator
  Gear,     ///< a rotor (angle is a state) drives the link through the gear spring, ratio N
  Direct    ///< the motor torque acts directly about the axis (no axial spring)
};

struct CompliantJointParams {
  Eigen::Matrix3d K_t = Eigen::Matrix3d::Zero();  ///< translational stiffness (N/m)
  Eigen::Matrix3d B_t = Eigen::Matrix3d::Zero();  ///< translational damping (N s/m)
  Eigen::Matrix3d K_r = Eigen::Matrix3d::Zero();  ///< rotational stiffness (N m/rad)
  Eigen::Matrix3d B_r = Eigen::Matrix3d::Zero();  ///< rotational damping (N m s/rad)

  double backlash = 0.0;  ///< clearance b about the joint axis (rad), >= 0
  BacklashLaw backlash_law = BacklashLaw::PiecewiseLinear;
  double hertz_stiffness = 0.0;   ///< k_h for BacklashLaw::Hertz
  double hertz_exponent = 1.5;    ///< e for BacklashLaw::Hertz
  double hunt_crossley = 0.0;     ///< lambda for BacklashLaw::Hertz

  DriveType drive = DriveType::Gear;
  Eigen::Matrix3d rotor_inertia = Eigen::Matrix3d::Zero();  ///< about the rotor centre, joint frame
  double rotor_damping = 0.0;   ///< viscous damping of the rotor (N m s/rad)
  double gear_ratio = 1.0;      ///< N: rotor angle = N * motor-side joint angle
  double motor_constant = 1.0;  ///< k_m (N m): motor torque per unit command

  /// Friction (issue 17; SPEC §2): any static law of compliance/friction_law.hpp (Coulomb and
  /// viscous, Rubber, Stribeck; LuGre needs a bristle state, which only the lumped drivetrains
  /// carry). Inside a robot model the switch at zero speed is regularised,
  /// sgn(w) -> tanh(w / friction_epsilon): the torque is a smooth function of the state, so the
  /// stiff integrators, the energy balance and linearisation see one continuous model.
  FrictionLaw rotor_friction;    ///< gear drive: on the rotor's speed relative to the link that carries it
  FrictionLaw joint_friction;    ///< in the joint's bearing: on the link's axial rate relative to its parent
  double friction_epsilon = 1e-3;  ///< rad/s: the regularisation's speed scale (> 0)
  bool has_friction() const { return rotor_friction.active() || joint_friction.active(); }

  /// Gains of the seed's per-joint PD controller (Fig 8.4), tau = k_m (kp (q_d - q) - kv q_dot)
  /// on motor-side angles; stored with the joint for the simulation layer (0: none given).
  double kp = 0.0;  ///< 1/rad
  double kv = 0.0;  ///< s/rad

  /// Isotropic parameters: K_t = k_t 1, B_t = c_t 1, K_r = k_r 1, B_r = c_r 1.
  static CompliantJointParams isotropic(double k_t, double c_t, double k_r, double c_r) {
    CompliantJointParams p;
    p.K_t = k_t * Eigen::Matrix3d::Identity();
    p.B_t = c_t * Eigen::Matrix3d::Identity();
    p.K_r = k_r * Eigen::Matrix3d::Identity();
    p.B_r = c_r * Eigen::Matrix3d::Identity();
    return p;
  }

  /// Throws ModelError naming `joint` and the offending parameter.
  void validate(const std::string& joint) const {
    check_spd(K_t, "translational stiffness", joint, true);
    check_spd(K_r, "rotational stiffness", joint, true);
    check_spd(B_t, "translational damping", joint, false);
    check_spd(B_r, "rotational damping", joint, false);
    if (!(backlash >= 0) || !std::isfinite(backlash))
      throw ModelError("joint '" + joint + "': backlash must be finite and >= 0, got " + std::to_string(backlash));
    if (backlash_law == BacklashLaw::Hertz && !(hertz_stiffness > 0))
      throw ModelError("joint '" + joint + "': the Hertz backlash law needs hertz_stiffness > 0");
    if (drive == DriveType::Gear) {
      if (rotor_inertia.isZero(0))
        throw ModelError("joint '" + joint + "': a geared drive (the default) needs the rotor's inertia, and none is "
                         "given: set rotor_inertia (URDF: <actuator drive=\"gear\" rotor_inertia=...>), or make the "
                         "joint drive=\"direct\" or drive=\"passive\" if it has no geared rotor");
      check_spd(rotor_inertia, "rotor inertia", joint, true, kMinPositiveInertia);
      if (!(gear_ratio > 0) || !std::isfinite(gear_ratio))
        throw ModelError("joint '" + joint + "': gear ratio must be > 0, got " + std::to_string(gear_ratio));
      detail::check_at_least(gear_ratio, kMinGearRatio, "joint '" + joint + "'", "gear ratio", "");
    }
    check_friction(joint);
    if (!(rotor_damping >= 0))
      throw ModelError("joint '" + joint + "': rotor damping must be >= 0, got " + std::to_string(rotor_damping));
    // magnitudes double precision carries through the dynamics (model/magnitudes.hpp)
    const std::string where = "joint '" + joint + "'";
    for (int k = 0; k < 3; ++k)
      for (int l = 0; l < 3; ++l) {
        detail::check_at_most(K_t(k, l), kMaxStiffness, where, "translational stiffness entry", "N/m");
        detail::check_at_most(K_r(k, l), kMaxStiffness, where, "rotational stiffness entry", "N m/rad");
        detail::check_at_most(B_t(k, l), kMaxStiffness, where, "translational damping entry", "N s/m");
        detail::check_at_most(B_r(k, l), kMaxStiffness, where, "rotational damping entry", "N m s/rad");
        detail::check_at_most(rotor_inertia(k, l), kMaxInertia, where, "rotor inertia entry", "kg m^2");
      }
    detail::check_at_most(rotor_damping, kMaxStiffness, where, "rotor damping", "N m s/rad");
    detail::check_at_most(gear_ratio, kMaxGearRatio, where, "gear ratio", "");
    detail::check_at_most(hertz_stiffness, kMaxStiffness, where, "Hertz stiffness", "(SI)");
    detail::check_at_most(motor_constant, kMaxMotorConstant, where, "motor constant", "N m");
    detail::check_at_most(kp, kMaxStiffness, where, "PD gain kp", "1/rad");
    detail::check_at_most(kv, kMaxStiffness, where, "PD gain kv", "s/rad");
  }

  /// Direct-drive and passive joints turn freely about `axis`: the rotational stiffness and damping
  /// must be the same about every axis perpendicular to it (the bearing's tilt), so the free axial
  /// angle is exact (compliance/joint_spring.hpp, direct_joint_spring). Throws ModelError naming `joint`.
  void check_isotropic_tilt(const Eigen::Vector3d& axis, const std::string& joint) const {
    const Eigen::Vector3d a = axis.normalized();
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a * a.transpose();
    for (const auto& [K, what] : {std::pair<const Eigen::Matrix3d*, const char*>{&K_r, "rotational stiffness"},
                                  std::pair<const Eigen::Matrix3d*, const char*>{&B_r, "rotational damping"}}) {
      const Eigen::Matrix3d Kp = P * (*K) * P;
      const double k = 0.5 * Kp.trace();
      if ((Kp - k * P).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + std::abs(k)))
        throw ModelError("joint '" + joint + "': a direct-drive or passive compliant joint needs its " + what +
                         " equal about all axes perpendicular to the joint axis");
    }
  }

 private:
  void check_friction(const std::string& joint) const {
    for (const auto& [f, what] : {std::pair<const FrictionLaw*, const char*>{&rotor_friction, "rotor friction"},
                                  std::pair<const FrictionLaw*, const char*>{&joint_friction, "joint friction"}}) {
      if (!f->active()) continue;
      try {
        f->check("joint '" + joint + "' " + what);
      } catch (const ArgumentError& e) {
        throw ModelError(e.what());
      }
      if (f->has_state())
        throw ModelError("joint '" + joint + "': " + what + " cannot be LuGre: its bristle state is carried by "
                         "lumped drivetrains (DrivetrainModel) only; use the Stribeck law, LuGre's steady state");
    }
    if (rotor_friction.active() && drive != DriveType::Gear)
      throw ModelError("joint '" + joint + "': rotor friction needs a geared drive (a rotor); a direct-drive or "
                       "passive joint's friction is joint_friction");
    if (has_friction() && (!(friction_epsilon > 0) || !std::isfinite(friction_epsilon)))
      throw ModelError("joint '" + joint + "': friction_epsilon must be finite and > 0 (rad/s), got " +
                       std::to_string(friction_epsilon));
  }

  /// `floor` > 0: the smallest eigenvalue must also be at least this (a reciprocal is taken).
  static void check_spd(const Eigen::Matrix3d& M, const char* what, const std::string& joint, bool definite,
                        double floor = 0) {
    if (!M.allFinite()) throw ModelError("joint '" + joint + "': " + what + " has non-finite entries");
    if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1 + M.cwiseAbs().maxCoeff()))
      throw ModelError("joint '" + joint + "': " + what + " is not symmetric");
    const double lo = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues()[0];
    const double roundoff = 1e-12 * (1.0 + M.cwiseAbs().maxCoeff());
    if (definite ? !(lo > 0) : !(lo >= -roundoff))
      throw ModelError("joint '" + joint + "': " + what + " must be " +
                       (definite ? "positive definite" : "positive semi-definite") +
                       " (smallest eigenvalue " + std::to_string(lo) + ")");
    if (floor > 0) detail::check_at_least(lo, floor, "joint '" + joint + "'", (std::string(what) + "'s smallest principal moment").c_str(), "kg m^2");
  }
};

}  // namespace flexdyn
