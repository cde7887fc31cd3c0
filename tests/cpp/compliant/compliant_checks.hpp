// Shared checks of the exact compliant model's tests: random deformed states and the power
// balance dE/dt = motor power - dissipation, dE/dt from the flow by extrapolated central differences.
#pragma once
#include <catch2/catch.hpp>

#include <random>

#include "test_models.hpp"

namespace flexdyn_test {

using namespace flexdyn;

/// A random state with finite deformations (rotations up to ~0.3 rad, translations ~0.02).
inline void random_state(const CompliantModel& cm, std::mt19937& rng, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  const Eigen::VectorXd qr = random_configuration(cm.rigid, rng);
  const Eigen::VectorXd vr = random_vector(cm.rigid.nv, rng);
  q = cm.undeformed_configuration(qr);
  v = cm.undeformed_velocity(qr, vr);
  Eigen::VectorXd dq = 0.3 * random_vector(cm.augmented.nv, rng);
  for (int i = 1; i < cm.rigid.njoints; ++i)
    dq.segment<3>(cm.augmented.joints[cm.link_joint[i]].idx_v) *= 0.07;
  q = integrate(cm.augmented, q, dq);
  v += random_vector(cm.augmented.nv, rng);
}

/// dE/dt along the exact flow: central differences of E(x(t)) with step h, O(h^2).
inline double energy_rate_once(const CompliantModel& cm, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                        const Eigen::VectorXd& u, double h) {
  CompliantData cd(cm);
  const Eigen::VectorXd a = compliant_forward_dynamics(cm, cd, q, v, u);
  // second-order accurate trajectory points x(+-h)
  const Eigen::VectorXd qp = integrate(cm.augmented, q, h * v + 0.5 * h * h * a);
  const Eigen::VectorXd qm = integrate(cm.augmented, q, -h * v + 0.5 * h * h * a);
  const double Ep = compliant_energy(cm, cd, qp, v + h * a, u).total;
  const double Em = compliant_energy(cm, cd, qm, v - h * a, u).total;
  return (Ep - Em) / (2 * h);
}

/// Richardson extrapolation of the above: O(h^4) (stiff springs make the h^2 term large).
inline double energy_rate(const CompliantModel& cm, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                   const Eigen::VectorXd& u, double h) {
  return (4 * energy_rate_once(cm, q, v, u, h / 2) - energy_rate_once(cm, q, v, u, h)) / 3;
}

/// At random deformed states and motor inputs: dE/dt = motor power - dissipation.
inline void check_power_balance(const CompliantModel& cm, std::mt19937& rng, int states, const char* label) {
  for (int k = 0; k < states; ++k) {
    Eigen::VectorXd q, v;
    random_state(cm, rng, q, v);
    const Eigen::VectorXd u = random_vector(cm.nu(), rng);
    CompliantData cd(cm);
    const CompliantEnergy e = compliant_energy(cm, cd, q, v, u);
    const double rate = energy_rate(cm, q, v, u, 1e-4);
    INFO(label << " state " << k << ": dE/dt = " << rate << ", P_motor - P_diss = " << e.motor_power - e.dissipation);
    CHECK(rate == Approx(e.motor_power - e.dissipation).margin(1e-5).epsilon(1e-5));
  }
}

/// At random deformed, moving states and motor-side accelerations: compliant inverse dynamics'
/// inputs, fed to forward dynamics, give its accelerations back, the motors' exactly (rotor
/// theta_dd = N qdd, rigid joints qdd).
inline void check_inverse_then_forward(const CompliantModel& cm, std::mt19937& rng, int states) {
  CompliantData cd(cm), cd2(cm);
  for (int k = 0; k < states; ++k) {
    Eigen::VectorXd q, v;
    random_state(cm, rng, q, v);
    const Eigen::VectorXd qdd_m = random_vector(cm.nu(), rng, 3.0);
    const Eigen::VectorXd u = compliant_inverse_dynamics(cm, cd, q, v, qdd_m);
    const Eigen::VectorXd ddq_id = cd.data.ddq;
    const Eigen::VectorXd ddq_fd = compliant_forward_dynamics(cm, cd2, q, v, u);
    CHECK((ddq_fd - ddq_id).cwiseAbs().maxCoeff() < 1e-8 * (1 + ddq_id.cwiseAbs().maxCoeff()));
    for (int i = 1; i < cm.rigid.njoints; ++i) {
      const int m = cm.rigid.joints[i].idx_v;
      const double expected = cm.compliant[i] ? cm.params[i].gear_ratio * qdd_m[m] : qdd_m[m];
      const int iv = cm.augmented.joints[cm.compliant[i] ? cm.rotor_joint[i] : cm.link_joint[i]].idx_v;
      CHECK(ddq_fd[iv] == Approx(expected).epsilon(1e-9));
    }
  }
}

}  // namespace flexdyn_test
