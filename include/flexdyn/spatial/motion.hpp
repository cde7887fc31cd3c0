// Spatial cross products (Featherstone, RBDA §2.9), for 6-vectors [linear; angular].
#pragma once
#include "flexdyn/spatial/types.hpp"

namespace flexdyn {

/// Motion cross product  m1 x m2  (rate of change of motion m2 seen from a frame moving with m1).
template <typename S>
inline Vector6<S> motion_cross(const Vector6<S>& m1, const Vector6<S>& m2) {
  const auto v1 = m1.template head<3>();
  const auto w1 = m1.template tail<3>();
  const auto v2 = m2.template head<3>();
  const auto w2 = m2.template tail<3>();
  Vector6<S> r;
  r.template head<3>() = w1.cross(v2) + v1.cross(w2);
  r.template tail<3>() = w1.cross(w2);
  return r;
}

/// Force cross product  m x* f  (rate of change of force f seen from a frame moving with m).
template <typename S>
inline Vector6<S> force_cross(const Vector6<S>& m, const Vector6<S>& f) {
  const auto v = m.template head<3>();
  const auto w = m.template tail<3>();
  const auto fl = f.template head<3>();
  const auto fa = f.template tail<3>();
  Vector6<S> r;
  r.template head<3>() = w.cross(fl);
  r.template tail<3>() = w.cross(fa) + v.cross(fl);
  return r;
}

}  // namespace flexdyn
