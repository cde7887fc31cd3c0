// Operations on the configuration space: the neutral configuration,
// integration q (+) v over unit time, random configurations within limits.
#pragma once
#include <random>

#include "flexdyn/algorithm/check.hpp"
#include "flexdyn/spatial/so3.hpp"

namespace flexdyn {

/// q with every joint at zero (identity quaternion, cos = 1 for unbounded joints).
template <typename S>
VectorX<S> neutral(const ModelTpl<S>& model) {
  VectorX<S> q = VectorX<S>::Zero(model.nq);
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    if (jm.type == JointType::RevoluteUnbounded) q[jm.idx_q] = S(1);
    if (jm.type == JointType::FreeFlyer) q[jm.idx_q + 6] = S(1);
    if (jm.type == JointType::Planar) q[jm.idx_q + 2] = S(1);
  }
  return q;
}

/// Configuration reached from q by moving with constant velocity v for unit time.
/// A free flyer follows the screw motion M exp([v]) (v in the local frame).
inline VectorX<double> integrate(const ModelTpl<double>& model,
                                 const Eigen::Ref<const VectorX<double>>& q,
                                 const Eigen::Ref<const VectorX<double>>& v) {
  detail::check_size<double>(q, model.nq, "q", "integrate");
  detail::check_size<double>(v, model.nv, "v", "integrate");
  VectorX<double> out = q;
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    const int iq = jm.idx_q, iv = jm.idx_v;
    switch (jm.type) {
      case JointType::Revolute:
      case JointType::Prismatic: out[iq] = q[iq] + v[iv]; break;
      case JointType::RevoluteUnbounded: {
        const double th = std::atan2(q[iq + 1], q[iq]) + v[iv];
        out[iq] = std::cos(th);
        out[iq + 1] = std::sin(th);
        break;
      }
      case JointType::Planar: {
        // SE(2) exponential: the local displacement V (vx, vy), V = [s -(1-c); 1-c s] / w, turned by theta
        const double c = q[iq + 2], s = q[iq + 3], vx = v[iv], vy = v[iv + 1], w = v[iv + 2];
        double a = 1, b = 0.5 * w;  // sin(w) / w and (1 - cos w) / w
        if (std::abs(w) > 1e-9) {
          a = std::sin(w) / w;
          b = (1 - std::cos(w)) / w;
        }
        const double dx = a * vx - b * vy, dy = b * vx + a * vy;
        out[iq] = q[iq] + c * dx - s * dy;
        out[iq + 1] = q[iq + 1] + s * dx + c * dy;
        const double th = std::atan2(s, c) + w;
        out[iq + 2] = std::cos(th);
        out[iq + 3] = std::sin(th);
        break;
      }
      case JointType::FreeFlyer: {
        const Vector3<double> nu = v.segment<3>(iv), w = v.segment<3>(iv + 3);
        const double th = w.norm();
        // SE(3) exponential: translation V nu with V = I + (1-cos)/th^2 W + (th-sin)/th^3 W^2.
        const Matrix3<double> W = skew<double>(w);
        Matrix3<double> V = Matrix3<double>::Identity();
        if (th > 1e-9)
          V += (1 - std::cos(th)) / (th * th) * W + (th - std::sin(th)) / (th * th * th) * W * W;
        else
          V += 0.5 * W + W * W / 6.0;
        const Eigen::Quaterniond quat(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]);
        const Matrix3<double> R = quat.toRotationMatrix();
        out.segment<3>(iq) = q.segment<3>(iq) + R * (V * nu);
        Eigen::Quaterniond qn(R * so3_exp<double>(w));
        qn.normalize();
        if (qn.w() * quat.w() + qn.vec().dot(quat.vec()) < 0) qn.coeffs() *= -1;  // stay on q's side
        out[iq + 3] = qn.x(); out[iq + 4] = qn.y(); out[iq + 5] = qn.z(); out[iq + 6] = qn.w();
        break;
      }
    }
  }
  return out;
}

/// dq/dt of a motion with velocity v at q (any scalar): v for revolute and prismatic joints,
/// (-sin, cos) v for the (cos, sin) pair of an unbounded joint, and for a free flyer (v in the
/// local frame) p' = R nu and quaternion' = 1/2 quat (0, w), stored [x y z w] like q.
template <typename S>
VectorX<S> configuration_rate(const ModelTpl<S>& model, const VectorX<S>& q, const VectorX<S>& v) {
  detail::check_size<S>(q, model.nq, "q", "configuration_rate");
  detail::check_size<S>(v, model.nv, "v", "configuration_rate");
  VectorX<S> qd(model.nq);
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    const int iq = jm.idx_q, iv = jm.idx_v;
    switch (jm.type) {
      case JointType::Revolute:
      case JointType::Prismatic: qd[iq] = v[iv]; break;
      case JointType::RevoluteUnbounded:
        qd[iq] = -q[iq + 1] * v[iv];
        qd[iq + 1] = q[iq] * v[iv];
        break;
      case JointType::Planar: {  // (x, y)' = R(theta) (vx, vy); (cos, sin)' = (-sin, cos) w
        const S c = q[iq + 2], s = q[iq + 3];
        qd[iq] = c * v[iv] - s * v[iv + 1];
        qd[iq + 1] = s * v[iv] + c * v[iv + 1];
        qd[iq + 2] = -s * v[iv + 2];
        qd[iq + 3] = c * v[iv + 2];
        break;
      }
      case JointType::FreeFlyer: {
        const Eigen::Quaternion<S> quat(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]);
        const Vector3<S> nu = v.template segment<3>(iv), w = v.template segment<3>(iv + 3);
        const Vector3<S> e = quat.vec();
        qd.template segment<3>(iq) = quat.toRotationMatrix() * nu;
        qd.template segment<3>(iq + 3) = S(0.5) * (quat.w() * w + e.cross(w));
        qd[iq + 6] = S(-0.5) * e.dot(w);
        break;
      }
    }
  }
  return qd;
}

/// A random configuration: uniform within finite position limits, in [-pi, pi] for
/// unbounded revolute joints, in [-1, 1]^3 and a uniform random rotation for a free flyer.
inline VectorX<double> random_configuration(const ModelTpl<double>& model, std::mt19937& rng) {
  if (model.lower_position_limit.size() != model.nq || model.upper_position_limit.size() != model.nq)
    throw ArgumentError("random_configuration: position limits must have size nq = " + std::to_string(model.nq));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  VectorX<double> q = neutral(model);
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    const int iq = jm.idx_q;
    auto in_limits = [&](int k, double lo_default, double hi_default) {
      double lo = model.lower_position_limit[k], hi = model.upper_position_limit[k];
      if (!std::isfinite(lo) || !std::isfinite(hi) || hi < lo) { lo = lo_default; hi = hi_default; }
      return lo + (hi - lo) * U(rng);
    };
    switch (jm.type) {
      case JointType::Revolute: q[iq] = in_limits(iq, -M_PI, M_PI); break;
      case JointType::Prismatic: q[iq] = in_limits(iq, -1.0, 1.0); break;
      case JointType::RevoluteUnbounded: {
        const double th = -M_PI + 2 * M_PI * U(rng);
        q[iq] = std::cos(th);
        q[iq + 1] = std::sin(th);
        break;
      }
      case JointType::Planar: {
        for (int k = 0; k < 2; ++k) q[iq + k] = in_limits(iq + k, -1.0, 1.0);
        const double th = -M_PI + 2 * M_PI * U(rng);
        q[iq + 2] = std::cos(th);
        q[iq + 3] = std::sin(th);
        break;
      }
      case JointType::FreeFlyer: {
        for (int k = 0; k < 3; ++k) q[iq + k] = -1.0 + 2.0 * U(rng);
        std::normal_distribution<double> N(0.0, 1.0);
        Eigen::Vector4d c(N(rng), N(rng), N(rng), N(rng));
        c.normalize();
        q.segment<4>(iq + 3) = c;
        break;
      }
    }
  }
  return q;
}

/// Rescales quaternions and (cos, sin) pairs (unbounded and planar joints) of q to unit norm.
inline void normalize(const ModelTpl<double>& model, Eigen::Ref<VectorX<double>> q) {
  detail::check_size<double>(q, model.nq, "q", "normalize");
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    if (jm.type == JointType::RevoluteUnbounded) q.segment<2>(jm.idx_q).normalize();
    if (jm.type == JointType::FreeFlyer) q.segment<4>(jm.idx_q + 3).normalize();
    if (jm.type == JointType::Planar) q.segment<2>(jm.idx_q + 2).normalize();
  }
}

/// Throws ArgumentError when q has non-finite entries or non-unit quaternions / (cos, sin) pairs.
inline void check_configuration(const ModelTpl<double>& model,
                                const Eigen::Ref<const VectorX<double>>& q, const char* fn,
                                double tol = 1e-6) {
  detail::check_size<double>(q, model.nq, "q", fn);
  for (Eigen::Index k = 0; k < q.size(); ++k)
    if (!std::isfinite(q[k]))
      throw ArgumentError(std::string(fn) + ": q[" + std::to_string(k) + "] is not finite");
  for (int i = 1; i < model.njoints; ++i) {
    const auto& jm = model.joints[i];
    double n = 1.0;
    if (jm.type == JointType::RevoluteUnbounded) n = q.segment<2>(jm.idx_q).norm();
    if (jm.type == JointType::FreeFlyer) n = q.segment<4>(jm.idx_q + 3).norm();
    if (jm.type == JointType::Planar) n = q.segment<2>(jm.idx_q + 2).norm();
    if (std::abs(n - 1.0) > tol)
      throw ArgumentError(std::string(fn) + ": the " +
                          (jm.type == JointType::FreeFlyer ? "quaternion" : "(cos, sin) pair") +
                          " of joint '" + model.names[i] + "' has norm " + std::to_string(n) +
                          ", expected 1 (see normalize())");
  }
}

}  // namespace flexdyn
