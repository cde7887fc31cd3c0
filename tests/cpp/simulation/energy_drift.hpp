// Energy along a simulated trajectory of a compliant model: how far the total
// strays from its initial value, and the largest kinetic energy reached (the
// scale the drift is judged against).
#pragma once
#include <flexdyn/flexdyn.hpp>

#include <algorithm>
#include <cmath>

namespace flexdyn_test {

struct EnergyDrift {
  double drift = 0;    ///< max_k |E(t_k) - E(t_0)|
  double kinetic = 0;  ///< max_k T(t_k)
};

inline EnergyDrift energy_drift(const flexdyn::CompliantModel& cm, const flexdyn::SimulationResult& r) {
  flexdyn::CompliantData cd(cm);
  const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(cm.nu());
  const double E0 = flexdyn::compliant_energy(cm, cd, r.q.row(0).transpose(), r.v.row(0).transpose(), u0).total;
  EnergyDrift out;
  for (Eigen::Index k = 0; k < r.q.rows(); ++k) {
    const flexdyn::CompliantEnergy e = flexdyn::compliant_energy(cm, cd, r.q.row(k).transpose(), r.v.row(k).transpose(), u0);
    out.drift = std::max(out.drift, std::abs(e.total - E0));
    out.kinetic = std::max(out.kinetic, e.kinetic);
  }
  return out;
}

}  // namespace flexdyn_test
