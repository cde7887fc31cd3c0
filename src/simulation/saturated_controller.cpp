#include "flexdyn/simulation/saturated_controller.hpp"

#include <cmath>
#include <string>

#include "flexdyn/exception.hpp"

namespace flexdyn {

SaturatedController::SaturatedController(std::shared_ptr<Controller> inner, Eigen::VectorXd limit)
    : inner_(std::move(inner)), limit_(std::move(limit)) {
  if (!inner_) throw ArgumentError("SaturatedController: the inner controller is null");
  for (Eigen::Index i = 0; i < limit_.size(); ++i)
    if (!(limit_[i] >= 0))  // NaN fails too
      throw ArgumentError("SaturatedController: limit[" + std::to_string(i) + "] = " + std::to_string(limit_[i]) +
                          " (each limit must be >= 0; inf for none)");
}

void SaturatedController::check_size(Eigen::Index n) const {
  if (n != limit_.size())
    throw ArgumentError("SaturatedController: the inner controller gives " + std::to_string(n) + " inputs, limit has " +
                        std::to_string(limit_.size()));
}

void SaturatedController::compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& u) {
  inner_->compute(t, q, v, u);
  check_size(u.size());
  bool clipped = false;
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    if (std::abs(u[i]) > limit_[i]) {
      u[i] = std::copysign(limit_[i], u[i]);
      clipped = true;
    }
  }
  ++calls_;
  if (clipped) ++saturated_calls_;
}

void SaturatedController::compute(double t, const VectorX<Dual>& q, const VectorX<Dual>& v, VectorX<Dual>& u) {
  inner_->compute(t, q, v, u);
  check_size(u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i)
    if (std::abs(u[i].value()) > limit_[i]) u[i] = Dual(std::copysign(limit_[i], u[i].value()));
}

}  // namespace flexdyn
