// The undeformed state of the exact model (compliant/model.hpp).
#include "flexdyn/compliant/model.hpp"

#include <Eigen/Geometry>
#include <sstream>

#include "flexdyn/algorithm/check.hpp"
#include "../io/inertia_checks.hpp"

namespace flexdyn {

void CompliantModel::check_free_bodies() const {
  for (const urdf_inertia::Singular& s : urdf_inertia::singular_everywhere(augmented)) {
    int i = 1;
    while (i < rigid.njoints && !(compliant[i] && link_joint[i] == s.joint)) ++i;
    if (i == rigid.njoints) continue;  // a rigid joint's singularity: aba names it when called
    const Inertia& Y = rigid.inertias[i];
    std::ostringstream os;
    os << "joint '" << rigid.names[i] << "' is compliant, so the body it moves is a free body held by its springs, "
       << "and that body (mass " << Y.mass << " kg, largest rotational inertia " << Y.I_c.cwiseAbs().maxCoeff()
       << " kg m^2, with the rigid joints below it) has "
       << (s.negative ? "an indefinite" : "a singular") << " inertia: its accelerations are undefined; give the link "
       << "mass and rotational inertia, or make the joint rigid";
    throw ModelError(os.str());
  }
}

Eigen::VectorXd CompliantModel::undeformed_configuration(const Eigen::VectorXd& q_rigid) const {
  detail::check_size<double>(q_rigid, rigid.nq, "q_rigid", "undeformed_configuration");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(augmented.nq);
  for (int i = 1; i < rigid.njoints; ++i) {
    const auto& jr = rigid.joints[i];
    const auto& jl = augmented.joints[link_joint[i]];
    if (!compliant[i]) {
      q.segment(jl.idx_q, jr.nq()) = q_rigid.segment(jr.idx_q, jr.nq());
      continue;
    }
    const double angle = jr.type == JointType::RevoluteUnbounded
                             ? std::atan2(q_rigid[jr.idx_q + 1], q_rigid[jr.idx_q])
                             : q_rigid[jr.idx_q];
    if (rotor_joint[i] >= 0) q[augmented.joints[rotor_joint[i]].idx_q] = params[i].gear_ratio * angle;
    if (jr.type == JointType::Prismatic) {  // X = (1, a q)
      q.segment<3>(jl.idx_q) = jr.axis * angle;
      q.segment<4>(jl.idx_q + 3) = Eigen::Quaterniond::Identity().coeffs();
      continue;
    }
    const Eigen::Quaterniond quat(Eigen::AngleAxisd(angle, jr.axis));
    q.segment<3>(jl.idx_q).setZero();
    q.segment<4>(jl.idx_q + 3) = quat.coeffs();  // x, y, z, w
  }
  return q;
}

Eigen::VectorXd CompliantModel::undeformed_velocity(const Eigen::VectorXd& q_rigid,
                                                    const Eigen::VectorXd& v_rigid) const {
  detail::check_size<double>(q_rigid, rigid.nq, "q_rigid", "undeformed_velocity");
  detail::check_size<double>(v_rigid, rigid.nv, "v_rigid", "undeformed_velocity");
  Eigen::VectorXd v = Eigen::VectorXd::Zero(augmented.nv);
  for (int i = 1; i < rigid.njoints; ++i) {
    const auto& jr = rigid.joints[i];
    const auto& jl = augmented.joints[link_joint[i]];
    if (!compliant[i]) {
      v.segment(jl.idx_v, jr.nv()) = v_rigid.segment(jr.idx_v, jr.nv());
      continue;
    }
    const double qd = v_rigid[jr.idx_v];
    if (rotor_joint[i] >= 0) v[augmented.joints[rotor_joint[i]].idx_v] = params[i].gear_ratio * qd;
    if (jr.type == JointType::Prismatic) v.segment<3>(jl.idx_v) = jr.axis * qd;
    else v.segment<3>(jl.idx_v + 3) = jr.axis * qd;  // the axis is invariant under the joint rotation
  }
  return v;
}

}  // namespace flexdyn
