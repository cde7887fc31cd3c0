// What simulate()'s method "auto" runs (integrators/ode.hpp: choose_method).
#include "ode.hpp"

namespace flexdyn {
namespace detail {

MethodChoice choose_method(Ode&, const Eigen::VectorXd&, const Eigen::VectorXd&, const SimulationOptions& opt) {
  MethodChoice c{opt, "placeholder"};
  c.options.method = SimulationOptions::Method::CvodeBdf;
  return c;
}

}  // namespace detail
}  // namespace flexdyn
