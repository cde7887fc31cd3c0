// Internal (not installed): the ODE both contact formulations integrate (simulation/contact_simulation.cpp,
// simulation/compliant_contact_simulation.cpp).
#pragma once
#include "flexdyn/contact/contact_data.hpp"
#include "flexdyn/contact/contact_joint_forces.hpp"
#include "flexdyn/model/configuration.hpp"
#include "flexdyn/simulation/controller.hpp"
#include "integrators/ode.hpp"

namespace flexdyn {
namespace detail {

/// What both contact formulations' ODEs share: y = (q, v) of the robot, y' = (configuration_rate,
/// accelerations), inputs u = controller(t, q, v) of size nu and the generalized forces they make
/// (cd.tau: u itself, or with compliant joints their springs and motors), unit quaternions restored
/// after each step, a difference-quotient Jacobian.
class ContactOdeBase : public ModelOde {
 public:
  ContactOdeBase(const ContactModel& m, Controller* c) : m_(m), cd_(m), ctrl_(c), nq_(m.nq()), nv_(m.nv()) {}
  int size() const override { return nq_ + nv_; }
  int nq() const override { return nq_; }
  int nv() const override { return nv_; }
  int nu() const override { return m_.nu(); }
  int lower_bandwidth() const override { return size() - 1; }
  int upper_bandwidth() const override { return size() - 1; }
  bool has_projection() const override { return true; }
  bool projection_optional() const override { return true; }
  void project(double, Eigen::VectorXd& y) override { normalize(m_.robot, y.head(nq_)); }
  void inputs(double t, const Eigen::VectorXd& y) override {
    q_ = y.head(nq_);
    v_ = y.tail(nv_);
    controller_inputs(ctrl_, t, q_, v_, m_.nu(), u_);
    contact_joint_forces(m_, cd_, q_, v_, u_, "simulate");
  }
  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& f) override {
    dynamics(t, y);
    f.resize(size());
    f.head(nq_) = configuration_rate<double>(m_.robot, q_, v_);
    f.tail(nv_) = cd_.ddq;
    if (!f.allFinite()) throw SimulationError("the contact dynamics are not finite at " + state_summary(t, y));
  }
  void band_jacobian(double t, const Eigen::VectorXd& y, const std::function<void(int, int, double)>& put) override {
    central_difference_jacobian(*this, t, y, put);  // the dynamics go through decompositions
  }
  /// The dynamics at (t, y) into data() (accelerations, forces, gaps, velocities).
  virtual void dynamics(double t, const Eigen::VectorXd& y) = 0;
  const ContactData& data() const { return cd_; }
  /// Whether the controller lets the open contact k land at t (Controller::touchdown_allowed).
  bool touchdown_allowed(double t, int k) const { return !ctrl_ || ctrl_->touchdown_allowed(t, k); }

 protected:
  const ContactModel& m_;
  ContactData cd_;
  Controller* ctrl_;
  int nq_, nv_;
};


/// Compliant contact (contact/compliant_contact.hpp): simulate(ContactModel) with
/// SimulationOptions::ContactFormulation::Compliant, one smooth ODE, no events.
SimulationResult simulate_compliant(const ContactModel& m, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                                    const Eigen::VectorXd& t_out, Controller* ctrl, const SimulationOptions& options);

}  // namespace detail
}  // namespace flexdyn
