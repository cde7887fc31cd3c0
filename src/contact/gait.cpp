// Gait descriptors (contact/gait.hpp).
#include "flexdyn/contact/gait.hpp"

#include <algorithm>
#include <cmath>

#include "flexdyn/algorithm/crba.hpp"
#include "flexdyn/algorithm/kinematics.hpp"
#include "flexdyn/exception.hpp"

namespace flexdyn {

MechanicalEnergy mechanical_energy(const Model& model, Data& data, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  detail::check_size<double>(v, model.nv, "v", "mechanical_energy");
  const Eigen::MatrixXd& M = crba(model, data, q);
  forward_kinematics(model, data, q);
  MechanicalEnergy e;
  e.kinetic = 0.5 * v.dot(M * v);
  const Eigen::Vector3d g = model.gravity.head<3>();
  for (int i = 1; i < model.njoints; ++i) {
    const auto& I = model.inertias[static_cast<std::size_t>(i)];
    const SE3& X = data.oMi[static_cast<std::size_t>(i)];
    e.potential -= I.mass * g.dot(X.R * I.com + X.p);
  }
  return e;
}

Eigen::Vector3d contact_position(const ContactModel& cm, Data& data, const Eigen::VectorXd& q, int contact) {
  if (contact < 0 || contact >= cm.ncontacts())
    throw ArgumentError("contact_position: contact index " + std::to_string(contact) + " is not in [0, " +
                        std::to_string(cm.ncontacts()) + ")");
  forward_kinematics(cm.robot, data, q);
  const auto k = static_cast<std::size_t>(contact);
  const SE3& X = data.oMi[static_cast<std::size_t>(cm.joint[k])];
  return X.R * cm.joint_placement[k].p + X.p;
}

const GaitStep& Gait::last() const {
  if (steps.empty()) throw SimulationError("gait: fewer than two heel strikes, no complete step");
  return steps.back();
}

bool Gait::converged(double rtol, int n) const {
  if (n < 1 || static_cast<int>(steps.size()) < n) return false;
  auto spread_within = [&](auto value) {
    double lo = INFINITY, hi = -INFINITY, mean = 0;
    for (auto s = steps.end() - n; s != steps.end(); ++s) {
      const double x = value(*s);
      lo = std::min(lo, x);
      hi = std::max(hi, x);
      mean += x / n;
    }
    return hi - lo <= rtol * std::abs(mean);
  };
  return spread_within([](const GaitStep& s) { return s.period(); }) &&
         spread_within([](const GaitStep& s) { return s.speed(); });
}

Gait compute_gait(const ContactModel& cm, const SimulationResult& result, const Eigen::MatrixXd& actuator_power,
                  int horizontal) {
  const Model& robot = cm.robot;
  if (cm.compliance)
    throw ArgumentError("compute_gait: the contact model has compliant joints; the gait descriptors take a rigid robot's "
                        "results");
  if (horizontal < 0 || horizontal > 2)
    throw ArgumentError("compute_gait: horizontal must be a world axis 0, 1 or 2, got " + std::to_string(horizontal));
  const Eigen::Index K = result.t.size();
  if (actuator_power.size() != 0 && actuator_power.rows() != K)
    throw ArgumentError("compute_gait: actuator_power needs one row per output time (" + std::to_string(K) + "), got " +
                        std::to_string(actuator_power.rows()));
  Gait out;
  for (int i = 1; i < robot.njoints; ++i) out.total_mass += robot.inertias[static_cast<std::size_t>(i)].mass;
  out.gravity = robot.gravity.head<3>().norm();
  std::vector<const SimulationEvent*> strikes;
  for (const auto& e : result.events)
    if (e.kind == SimulationEvent::Kind::Touchdown) strikes.push_back(&e);
  // each strike once: its stance foot's position, the energy just before and just after it
  struct Strike {
    double foot_x, before, after;
  };
  Data d(robot);
  std::vector<Strike> at;
  for (const SimulationEvent* e : strikes)
    at.push_back({contact_position(cm, d, e->q, e->contact_index)[horizontal],
                  mechanical_energy(robot, d, e->q, e->v_before).total(),
                  mechanical_energy(robot, d, e->q, e->v_after).total()});
  const Eigen::VectorXd power =
      actuator_power.size() != 0 ? Eigen::VectorXd(actuator_power.cwiseAbs().rowwise().sum()) : Eigen::VectorXd();
  for (std::size_t s = 0; s + 1 < strikes.size(); ++s) {
    const SimulationEvent& a = *strikes[s];
    const SimulationEvent& b = *strikes[s + 1];
    GaitStep st;
    st.t_start = a.t;
    st.t_end = b.t;
    st.stance = a.contact_name;
    st.foot_x = at[s].foot_x;
    st.next_foot_x = at[s + 1].foot_x;
    st.energy_after_strike = at[s].after;
    st.energy_before_strike = at[s + 1].before;
    st.strike_loss = at[s + 1].before - at[s + 1].after;
    if (power.size() != 0) {  // eq 46 by the trapezoidal rule on the output times within the step
      double W = 0;
      int n = 0;
      for (Eigen::Index k = 0; k < K; ++k) {
        if (result.t[k] < a.t || result.t[k] > b.t) continue;
        if (n++ > 0) W += 0.5 * (power[k] + power[k - 1]) * (result.t[k] - result.t[k - 1]);
      }
      if (n > 1) st.input_work = W;
    }
    out.steps.push_back(std::move(st));
  }
  return out;
}

}  // namespace flexdyn
