// The Newton solver of the static balances (numerics/newton.hpp).
#include "newton.hpp"

#include <Eigen/LU>
#include <Eigen/QR>
#include <sstream>

#include "flexdyn/exception.hpp"

namespace flexdyn {
namespace detail {

Eigen::VectorXd newton_step(const Eigen::MatrixXd& J, const Eigen::VectorXd& r) {
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
  Eigen::VectorXd step = -lu.solve(r);
  const double scale = 1.0 + r.cwiseAbs().maxCoeff();
  if (step.allFinite() && (J * step + r).cwiseAbs().maxCoeff() <= 1e-8 * scale) return step;
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(J);
  cod.setThreshold(1e-10);
  return -cod.solve(r);
}

namespace {
double max_abs(const Eigen::VectorXd& r) { return r.size() ? r.cwiseAbs().maxCoeff() : 0.0; }
}  // namespace

NewtonResult solve_newton(const NewtonSystem& sys, const Eigen::VectorXd& x0, const NewtonSettings& set) {
  NewtonResult res;
  res.x = x0;
  Eigen::VectorXd r = sys.residual(res.x);
  for (res.iterations = 0;; ++res.iterations) {
    res.residual = max_abs(r);
    res.residual_history.push_back(res.residual);
    if (res.residual <= set.tolerance * set.scale) break;
    if (res.iterations >= set.max_iterations) {
      Eigen::Index worst = 0;
      r.cwiseAbs().maxCoeff(&worst);
      std::ostringstream os;
      os << set.what << " did not converge in " << set.max_iterations << " iterations (residual " << res.residual
         << " at " << sys.describe(worst) << ", tolerance " << set.tolerance * set.scale << ")";
      if (set.throw_on_failure) throw ConvergenceError(os.str());
      res.converged = false;
      res.worst = worst;
      res.failure = os.str();
      return res;
    }
    const Eigen::VectorXd step = newton_step(sys.jacobian(res.x), r);
    if (!step.allFinite())
      throw ConvergenceError(set.what + ": singular stiffness (the Jacobian could not be inverted)");
    if (step.cwiseAbs().maxCoeff() < 1e-14) break;  // at the round-off floor of stiff springs
    Eigen::VectorXd x_try, r_try;
    bool lowered = false;
    double t = 1.0;
    for (int ls = 0; ls < 20 && !lowered; ++ls, t *= 0.5) {
      x_try = sys.retract(res.x, t * step);
      r_try = sys.residual(x_try);
      lowered = max_abs(r_try) < res.residual;
    }
    if (!lowered) {  // flat residual (a joint crossing its clearance): the full step
      x_try = sys.retract(res.x, step);
      r_try = sys.residual(x_try);
    }
    res.x = x_try;
    r = r_try;
  }
  return res;
}

}  // namespace detail
}  // namespace flexdyn
