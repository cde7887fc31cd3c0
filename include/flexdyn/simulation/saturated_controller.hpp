// Actuator limits on any controller: u_i = clamp(u_i, -limit_i, limit_i) of what the inner
// controller asks (a URDF's effort limits, Model::effort_limit, are the usual choice; +inf: no
// limit). Everything else (the model it was made for, the contact-mode notices, the touchdown
// guard) passes through, so an OutputFollowingController keeps its phases. A saturated input no
// longer does what the inner law assumed: an output-following controller then stops tracking
// exactly, which is the point of simulating with the limits. Differentiable when the inner
// controller is (a saturated entry has zero derivative).
#pragma once
#include <memory>

#include "flexdyn/simulation/controller.hpp"

namespace flexdyn {

class SaturatedController : public Controller {
 public:
  /// limit: one per input (size nu of the model), each >= 0 (inf allowed); ArgumentError naming
  /// the entry otherwise, or for a null inner controller.
  SaturatedController(std::shared_ptr<Controller> inner, Eigen::VectorXd limit);

  void compute(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v, Eigen::VectorXd& u) override;
  bool differentiable() const override { return inner_->differentiable(); }
  void compute(double t, const VectorX<Dual>& q, const VectorX<Dual>& v, VectorX<Dual>& u) override;
  const void* model() const override { return inner_->model(); }
  const char* model_kind() const override { return inner_->model_kind(); }
  void contact_modes_changed(double t, const std::vector<ContactMode>& modes) override {
    inner_->contact_modes_changed(t, modes);
  }
  bool touchdown_allowed(double t, int contact) const override { return inner_->touchdown_allowed(t, contact); }

  const Controller& inner() const { return *inner_; }
  const Eigen::VectorXd& limit() const { return limit_; }
  /// How many compute() calls (double) clipped at least one input, and the calls in all.
  long saturated_calls() const { return saturated_calls_; }
  long calls() const { return calls_; }

 private:
  void check_size(Eigen::Index n) const;
  std::shared_ptr<Controller> inner_;
  Eigen::VectorXd limit_;
  long saturated_calls_ = 0, calls_ = 0;
};

}  // namespace flexdyn
