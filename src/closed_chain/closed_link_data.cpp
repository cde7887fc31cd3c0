// The closed-link state as vectors (closed_chain/closed_link_data.hpp).
#include "flexdyn/closed_chain/closed_link_data.hpp"

#include <string>

#include "flexdyn/exception.hpp"

namespace flexdyn {

void pack_closed_link_state(const ClosedLinkModel& m, const ClosedLinkState& x, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  const int L = m.nlinks(), nr = m.nrotors;
  if (static_cast<int>(x.r.size()) != L + 1 || x.theta.size() != nr || x.theta_dot.size() != nr)
    throw ArgumentError("pack_closed_link_state: the state does not match the model (" + std::to_string(L) +
                        " links, " + std::to_string(nr) + " rotors)");
  q.resize(m.nq());
  v.resize(m.nv());
  for (int i = 1; i <= L; ++i) {
    const int b = 7 * (i - 1);
    const Eigen::Quaterniond quat(x.R[i]);
    q.segment<3>(b) = x.r[i];
    q.segment<4>(b + 3) << quat.w(), quat.x(), quat.y(), quat.z();
    v.segment<3>(6 * (i - 1)) = x.v[i];
    v.segment<3>(6 * (i - 1) + 3) = x.w[i];
  }
  q.segment(7 * L, nr) = x.theta;
  v.segment(6 * L, nr) = x.theta_dot;
}

ClosedLinkState closed_link_state(const ClosedLinkModel& m, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                  const char* fn) {
  const std::string f(fn);
  if (q.size() != m.nq() || v.size() != m.nv())
    throw ArgumentError(f + ": q and v have sizes " + std::to_string(q.size()) + " and " + std::to_string(v.size()) +
                        ", expected " + std::to_string(m.nq()) + " and " + std::to_string(m.nv()) + " (" +
                        std::to_string(m.nlinks()) + " links, " + std::to_string(m.nrotors) + " rotors)");
  if (!q.allFinite() || !v.allFinite()) throw ArgumentError(f + ": the state has non-finite entries");
  for (int i = 0; i < m.nlinks(); ++i)
    if (!(q.segment<4>(7 * i + 3).norm() > 1e-12))
      throw ArgumentError(f + ": the orientation quaternion of link '" + m.links[i + 1].name + "' is zero");
  return unpack_closed_link_state<double>(m, q, v);
}

}  // namespace flexdyn
