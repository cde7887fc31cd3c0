// Scratch and results of the small-deformation dynamics (small_deformation/dynamics.hpp) for one
// SmallDeformationModel: per-link velocities, spring loads and accelerations; the state's
// acceleration xdd and, for inverse dynamics, the motor inputs u. Sized once; no allocation in a call.
#pragma once
#include <vector>

#include "flexdyn/small_deformation/model.hpp"

namespace flexdyn {

template <typename S>
struct SmallDeformationDataTpl {
  explicit SmallDeformationDataTpl(const SmallDeformationModel& sm)
      : omega(static_cast<std::size_t>(sm.n() + 1), Vector3<S>::Zero()),
        y(omega), f(omega), n(omega), F(omega), M(omega), omega_dot(omega), a(omega),
        cq(static_cast<std::size_t>(sm.n() + 1), S(0)), sq(cq), tau_rotor(cq),
        xdd(VectorX<S>::Zero(sm.nx())), u(VectorX<S>::Zero(sm.n())),
        rhs(omega), beta(omega), alpha(cq), A(static_cast<std::size_t>(sm.n() + 1), Matrix3<S>::Zero()), A_inv(A) {}

  AlignedVector<Vector3<S>> omega;      ///< link angular velocity (link axis frame)
  AlignedVector<Vector3<S>> y;          ///< parent's angular velocity in the joint's axis frame
  AlignedVector<Vector3<S>> f, n;       ///< spring force and moment on the link (frame of D)
  AlignedVector<Vector3<S>> F, M;       ///< net force and moment on the link about its origin
  AlignedVector<Vector3<S>> omega_dot;  ///< link angular acceleration
  AlignedVector<Vector3<S>> a;          ///< link origin acceleration, gravity removed (a - g)
  std::vector<S> cq, sq, tau_rotor;     ///< cos q, sin q; torque on the rotor (forward dynamics)
  VectorX<S> xdd;                       ///< rate of the state rate: [q_dd, d_dd, delta_dd] per joint
  VectorX<S> u;                         ///< motor inputs (inverse dynamics)
  // inverse dynamics with direct-drive joints: u_i = alpha_i + beta_i . w_dot_p couples the links
  AlignedVector<Vector3<S>> rhs, beta;
  std::vector<S> alpha;
  AlignedVector<Matrix3<S>> A, A_inv;   ///< articulated rotational inertia of the link and its inverse
};
using SmallDeformationData = SmallDeformationDataTpl<double>;

}  // namespace flexdyn
