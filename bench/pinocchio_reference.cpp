// Pinocchio reference for the timing bench: Pinocchio's algorithms compiled header-only (as a
// Pinocchio user gets them) against the wheel's Eigen, exposed through the plain-C function table
// of pinocchio_reference.h. Compiled with -fvisibility=hidden: only fdpin_get_api is exported.
#include "pinocchio_reference.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>

struct fdpin_model {
  pinocchio::Model model;
  std::unique_ptr<pinocchio::Data> data;
  std::vector<std::string> names;
  PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pinocchio::RigidConstraintModel) contacts;
  PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pinocchio::RigidConstraintData) contact_datas;
  pinocchio::ProximalSettings prox{1e-12, 0.0, 1};
};

namespace {

using ConstMap = Eigen::Map<const Eigen::VectorXd>;

pinocchio::Convention convention_of(int c) {
  return c == FDPIN_WORLD ? pinocchio::Convention::WORLD : pinocchio::Convention::LOCAL;
}

void copy_error(const char* what, char* err, int errlen) {
  if (err && errlen > 0) {
    std::strncpy(err, what, static_cast<std::size_t>(errlen) - 1);
    err[errlen - 1] = '\0';
  }
}

fdpin_model* finish(std::unique_ptr<fdpin_model> h) {
  h->data.reset(new pinocchio::Data(h->model));
  h->names.assign(h->model.names.begin(), h->model.names.end());
  return h.release();
}

fdpin_model* load_urdf_file(const char* path, int floating_base, char* err, int errlen) {
  try {
    std::unique_ptr<fdpin_model> h(new fdpin_model);
    if (floating_base)
      pinocchio::urdf::buildModel(std::string(path), pinocchio::JointModelFreeFlyer(), h->model);
    else
      pinocchio::urdf::buildModel(std::string(path), h->model);
    return finish(std::move(h));
  } catch (const std::exception& e) {
    copy_error(e.what(), err, errlen);
    return nullptr;
  }
}

fdpin_model* load_urdf_xml(const char* xml, int floating_base, char* err, int errlen) {
  try {
    std::unique_ptr<fdpin_model> h(new fdpin_model);
    if (floating_base)
      pinocchio::urdf::buildModelFromXML(std::string(xml), pinocchio::JointModelFreeFlyer(), h->model);
    else
      pinocchio::urdf::buildModelFromXML(std::string(xml), h->model);
    return finish(std::move(h));
  } catch (const std::exception& e) {
    copy_error(e.what(), err, errlen);
    return nullptr;
  }
}

void destroy(fdpin_model* m) { delete m; }
int nq(const fdpin_model* m) { return m->model.nq; }
int nv(const fdpin_model* m) { return m->model.nv; }
int njoints(const fdpin_model* m) { return m->model.njoints; }
const char* joint_name(const fdpin_model* m, int j) {
  return (j >= 0 && j < m->model.njoints) ? m->names[static_cast<std::size_t>(j)].c_str() : "";
}
int joint_idx_q(const fdpin_model* m, int j) {
  return (j > 0 && j < m->model.njoints) ? m->model.joints[static_cast<std::size_t>(j)].idx_q() : -1;
}
int joint_idx_v(const fdpin_model* m, int j) {
  return (j > 0 && j < m->model.njoints) ? m->model.joints[static_cast<std::size_t>(j)].idx_v() : -1;
}

template <typename F>
int guarded(const char* what, F&& f) {
  try {
    f();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pinocchio reference: %s: %s\n", what, e.what());
    return -1;
  }
}

int rnea(fdpin_model* m, const double* q, const double* v, const double* a, double* tau) {
  return guarded("rnea", [&] {
    const int n = m->model.nq, k = m->model.nv;
    Eigen::Map<Eigen::VectorXd>(tau, k) =
        pinocchio::rnea(m->model, *m->data, ConstMap(q, n), ConstMap(v, k), ConstMap(a, k));
  });
}

int aba(fdpin_model* m, int c, const double* q, const double* v, const double* tau, double* ddq) {
  return guarded("aba", [&] {
    const int n = m->model.nq, k = m->model.nv;
    Eigen::Map<Eigen::VectorXd>(ddq, k) = pinocchio::aba(m->model, *m->data, ConstMap(q, n),
                                                         ConstMap(v, k), ConstMap(tau, k),
                                                         convention_of(c));
  });
}

int crba(fdpin_model* m, int c, const double* q, double* M) {
  return guarded("crba", [&] {
    const int n = m->model.nq, k = m->model.nv;
    m->data->M.setZero();  // so that the uncomputed lower triangle reads as zero
    Eigen::Map<Eigen::MatrixXd>(M, k, k) =
        pinocchio::crba(m->model, *m->data, ConstMap(q, n), convention_of(c));
  });
}

int forward_kinematics(fdpin_model* m, const double* q, double* oMi) {
  return guarded("forward_kinematics", [&] {
    pinocchio::forwardKinematics(m->model, *m->data, ConstMap(q, m->model.nq));
    for (int i = 0; i < m->model.njoints; ++i) {
      const pinocchio::SE3& X = m->data->oMi[static_cast<std::size_t>(i)];
      Eigen::Map<Eigen::Matrix3d>(oMi + 12 * i) = X.rotation();
      Eigen::Map<Eigen::Vector3d>(oMi + 12 * i + 9) = X.translation();
    }
  });
}

int joint_jacobians(fdpin_model* m, const double* q, double* J) {
  return guarded("joint_jacobians", [&] {
    Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic>>(J, 6, m->model.nv) =
        pinocchio::computeJointJacobians(m->model, *m->data, ConstMap(q, m->model.nq));
  });
}

// --- timing batches: the loops a Pinocchio user would write --------------------------------------

double batch_rnea(fdpin_model* m, int K, int passes, const double* Q, const double* V,
                  const double* A) {
  const pinocchio::Model& model = m->model;
  pinocchio::Data& data = *m->data;
  const int n = model.nq, k = model.nv;
  double s = 0;
  for (int p = 0; p < passes; ++p)
    for (int i = 0; i < K; ++i)
      s += pinocchio::rnea(model, data, ConstMap(Q + i * n, n), ConstMap(V + i * k, k),
                           ConstMap(A + i * k, k))[0];
  return s;
}

double batch_aba(fdpin_model* m, int c, int K, int passes, const double* Q, const double* V,
                 const double* TAU) {
  const pinocchio::Model& model = m->model;
  pinocchio::Data& data = *m->data;
  const int n = model.nq, k = model.nv;
  const pinocchio::Convention conv = convention_of(c);
  double s = 0;
  for (int p = 0; p < passes; ++p)
    for (int i = 0; i < K; ++i)
      s += pinocchio::aba(model, data, ConstMap(Q + i * n, n), ConstMap(V + i * k, k),
                          ConstMap(TAU + i * k, k), conv)[0];
  return s;
}

double batch_crba(fdpin_model* m, int c, int K, int passes, const double* Q) {
  const pinocchio::Model& model = m->model;
  pinocchio::Data& data = *m->data;
  const int n = model.nq;
  const pinocchio::Convention conv = convention_of(c);
  double s = 0;
  for (int p = 0; p < passes; ++p)
    for (int i = 0; i < K; ++i) s += pinocchio::crba(model, data, ConstMap(Q + i * n, n), conv)(0, 0);
  return s;
}

double batch_forward_kinematics(fdpin_model* m, int K, int passes, const double* Q) {
  const pinocchio::Model& model = m->model;
  pinocchio::Data& data = *m->data;
  const int n = model.nq;
  const std::size_t last = static_cast<std::size_t>(model.njoints - 1);
  double s = 0;
  for (int p = 0; p < passes; ++p)
    for (int i = 0; i < K; ++i) {
      pinocchio::forwardKinematics(model, data, ConstMap(Q + i * n, n));
      s += data.oMi[last].translation()[0];
    }
  return s;
}

double batch_joint_jacobians(fdpin_model* m, int K, int passes, const double* Q) {
  const pinocchio::Model& model = m->model;
  pinocchio::Data& data = *m->data;
  const int n = model.nq;
  double s = 0;
  for (int p = 0; p < passes; ++p)
    for (int i = 0; i < K; ++i)
      s += pinocchio::computeJointJacobians(model, data, ConstMap(Q + i * n, n))(0, model.nv - 1);
  return s;
}

int set_flat_contacts(fdpin_model* m, int n, const char* const* frames, char* err, int errlen) {
  try {
    m->contacts.clear();
    m->contact_datas.clear();
    for (int i = 0; i < n; ++i) {
      if (!m->model.existFrame(frames[i])) throw std::runtime_error(std::string("no frame ") + frames[i]);
      const pinocchio::Frame& f = m->model.frames[m->model.getFrameId(frames[i])];
      m->contacts.emplace_back(pinocchio::CONTACT_6D, m->model, f.parentJoint, f.placement, pinocchio::LOCAL);
    }
    for (const auto& c : m->contacts) m->contact_datas.emplace_back(c);
    pinocchio::initConstraintDynamics(m->model, *m->data, m->contacts, m->contact_datas);
    return 0;
  } catch (const std::exception& e) {
    copy_error(e.what(), err, errlen);
    return -1;
  }
}

int constraint_dynamics(fdpin_model* m, const double* q, const double* v, const double* tau, double* ddq,
                        double* lambda) {
  try {
    const int n = m->model.nq, k = m->model.nv;
    const Eigen::VectorXd& a = pinocchio::constraintDynamics(m->model, *m->data, ConstMap(q, n), ConstMap(v, k),
                                                            ConstMap(tau, k), m->contacts, m->contact_datas, m->prox);
    Eigen::Map<Eigen::VectorXd>(ddq, k) = a;
    Eigen::Map<Eigen::VectorXd>(lambda, m->data->lambda_c.size()) = m->data->lambda_c;
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pinocchio constraintDynamics: %s\n", e.what());
    return -1;
  }
}

double batch_constraint_dynamics(fdpin_model* m, int K, int passes, const double* Q, const double* V,
                                 const double* TAU) {
  const int n = m->model.nq, k = m->model.nv;
  double s = 0;
  for (int p = 0; p < passes; ++p)
    for (int i = 0; i < K; ++i)
      s += pinocchio::constraintDynamics(m->model, *m->data, ConstMap(Q + i * n, n), ConstMap(V + i * k, k),
                                         ConstMap(TAU + i * k, k), m->contacts, m->contact_datas, m->prox)[0];
  return s;
}

const char* build_info() {
  static const std::string info = [] {
    std::ostringstream os;
    os << "Pinocchio " << PINOCCHIO_VERSION << ", Eigen " << EIGEN_WORLD_VERSION << "."
       << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << " (" << Eigen::SimdInstructionSetsInUse()
       << "), g++ " << __VERSION__
#ifdef NDEBUG
       << ", NDEBUG"
#else
       << ", asserts ON"
#endif
#ifdef __OPTIMIZE__
       << ", optimized"
#else
       << ", NOT optimized"
#endif
        ;
    return os.str();
  }();
  return info.c_str();
}

const fdpin_api kApi = {
    FDPIN_API_VERSION,
    build_info,
    load_urdf_file,
    load_urdf_xml,
    destroy,
    nq,
    nv,
    njoints,
    joint_name,
    joint_idx_q,
    joint_idx_v,
    rnea,
    aba,
    crba,
    forward_kinematics,
    joint_jacobians,
    batch_rnea,
    batch_aba,
    batch_crba,
    batch_forward_kinematics,
    batch_joint_jacobians,
    set_flat_contacts,
    constraint_dynamics,
    batch_constraint_dynamics,
};

}  // namespace

extern "C" FDPIN_EXPORT const fdpin_api* fdpin_get_api(void) { return &kApi; }
