// simulate() of a robot in compliant contact with the world (contact/compliant_contact.hpp):
// Hunt-Crossley normal forces and regularised friction make one smooth ODE y = (q, v), integrated
// without events; each output records the forces and a mode read from them (0 no force, 1 within
// ten stiction speeds, 2 sliding).
#include "contact_ode.hpp"
#include "flexdyn/contact/compliant_contact.hpp"
#include "flexdyn/simulation/simulate.hpp"

namespace flexdyn {
namespace detail {
namespace {

/// Compliant contact: a smooth ODE y = (q, v), y' = (configuration_rate, compliant_contact_dynamics).
class CompliantContactOde : public ContactOdeBase {
 public:
  using ContactOdeBase::ContactOdeBase;
  void dynamics(double t, const Eigen::VectorXd& y) override {
    inputs(t, y);
    compliant_contact_dynamics(m_, cd_, q_, v_, cd_.tau);
  }
};

}  // namespace

SimulationResult simulate_compliant(const ContactModel& m, const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                                    const Eigen::VectorXd& t_out, Controller* ctrl, const SimulationOptions& options) {
  for (const Contact& c : m.contacts)
    if (c.type != ContactType::Point)
      throw ArgumentError("simulate: contact '" + c.name + "' is flat; compliant contact takes points (model the "
                          "sole by its corners)");
  CompliantContactOde ode(m, ctrl);
  Eigen::VectorXd y0(ode.size());
  y0 << q0, v0;
  SimulationOptions opt = options;
  apply_tolerances(ode, y0, t_out, opt, "simulate");
  const Eigen::Index K = t_out.size();
  SimulationResult res;
  res.t = t_out;
  res.q.resize(K, m.nq());
  res.v.resize(K, m.nv());
  res.u.resize(K, m.nu());
  res.contact_mode.resize(K, m.ncontacts());
  res.normal_force.resize(K, m.ncontacts());
  res.tangential_force.resize(K, 2 * m.ncontacts());
  Eigen::VectorXd q(m.nq()), v(m.nv()), u(m.nu());
  auto out = [&](int k, double t, const Eigen::VectorXd& y) {
    ode.output(t, y, q, v, u);
    ode.dynamics(t, y);  // the forces at the output state
    res.q.row(k) = q.transpose();
    res.v.row(k) = v.transpose();
    res.u.row(k) = u.transpose();
    const ContactData& cd = ode.data();
    for (int c = 0; c < m.ncontacts(); ++c) {
      const double vt = cd.velocity.row(c).head<2>().norm();
      // "stick": within ten stiction speeds, where the regularised friction is still below 0.995 mu f_n
      res.contact_mode(k, c) = cd.normal_force[c] == 0 ? 0 : (vt <= 10 * m.contacts[static_cast<std::size_t>(c)].stiction_speed ? 1 : 2);
      res.normal_force(k, c) = cd.normal_force[c];
      res.tangential_force(k, 2 * c) = cd.tangential_force(c, 0);
      res.tangential_force(k, 2 * c + 1) = cd.tangential_force(c, 1);
    }
  };
  std::vector<std::pair<double, int>> events;
  integrate(ode, y0, t_out, opt, out, events, res.stats);
  return res;
}


}  // namespace detail
}  // namespace flexdyn
