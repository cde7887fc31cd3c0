// The undeformed state of the exact model (compliant/model.hpp).
#include "flexdyn/compliant/model.hpp"

#include <Eigen/Geometry>
#include <sstream>

#include "flexdyn/algorithm/aba.hpp"
#include "flexdyn/algorithm/check.hpp"
#include "../io/inertia_checks.hpp"

namespace flexdyn {

/// " (a pivot of x against a size of y)" for a singularity found by aba's own test, else "".
static std::string pivot_text(const urdf_inertia::Singular& s) {
  if (!s.round_off) return "";
  std::ostringstream os;
  os.precision(3);
  os << " (a pivot of " << s.pivot << " against a size of " << s.size << "; aba needs at least "
     << kAbaSingularRatio << " of the size, and " << kMinPositiveInertia << ")";
  return os.str();
}

void CompliantModel::check_free_bodies() const {
  const std::vector<urdf_inertia::Singular> augmented_singular = urdf_inertia::singular_everywhere(augmented);
  if (augmented_singular.empty()) return;
  std::vector<int> rigid_of(static_cast<std::size_t>(augmented.njoints), 0);  // augmented joint -> rigid joint
  for (int i = 1; i < rigid.njoints; ++i) rigid_of[link_joint[i]] = i;
  std::vector<bool> rigid_singular(static_cast<std::size_t>(rigid.njoints), false);
  for (const urdf_inertia::Singular& s : urdf_inertia::singular_everywhere(rigid)) rigid_singular[s.joint] = true;
  for (const urdf_inertia::Singular& s : augmented_singular) {
    const int i = rigid_of[s.joint];
    if (i == 0) continue;  // a rotor's joint: its rotor has an inertia of its own
    const Inertia& Y = rigid.inertias[i];
    std::ostringstream os;
    if (compliant[i]) {
      os << "joint '" << rigid.names[i] << "' is compliant, so the body it moves is a free body held by its springs, "
         << "and that body (mass " << Y.mass << " kg, largest rotational inertia " << Y.I_c.cwiseAbs().maxCoeff()
         << " kg m^2, with the rigid joints below it) has "
         << (s.negative ? "an indefinite" : s.round_off ? "a tiny or nearly singular" : "a singular")
         << " inertia" << pivot_text(s) << ": its accelerations are undefined; give the link "
         << "mass and rotational inertia, or make the joint rigid";
      throw ModelError(os.str());
    }
    // A rigid joint singular in the rigid model too: the loader has warned, and aba names it when called.
    if (rigid_singular[i]) continue;
    // Singular only here: the compliant joints below it hold free bodies, which pass it no inertia.
    os << (rigid.joints[i].type == JointType::FreeFlyer ? "the floating base (joint '" : "rigid joint '")
       << rigid.names[i] << (rigid.joints[i].type == JointType::FreeFlyer ? "')" : "'")
       << " moves a body (mass " << Y.mass << " kg, largest rotational inertia " << Y.I_c.cwiseAbs().maxCoeff()
       << " kg m^2, with the rigid joints below it) whose inertia is "
       << (s.negative ? "indefinite" : s.round_off ? "tiny or nearly singular" : "singular") << pivot_text(s)
       << " about it once the compliant joints below it make free bodies of their links (a free body held by "
          "springs passes no inertia to its parent): compliant forward dynamics is undefined there; give that link "
          "mass and rotational inertia, or make a joint below it rigid";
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
