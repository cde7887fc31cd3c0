// Timing benchmark: flexdyn against Pinocchio's C++ implementation, same states, same run.
//
//   flexdyn_bench_timing [--quick] [--json FILE] [--robots DIR] [--only NAME[,NAME...]]
//                        [--algos NAME[,NAME...]] [--all-conventions]
//
// For each model, K random states (q from flexdyn::random_configuration with a fixed seed, v, a
// and tau uniform in [-1, 1]) are prepared once and handed to both libraries. Before timing, both
// libraries must agree on RNEA, ABA, CRBA, FK and the joint Jacobians. Each algorithm is then timed
// in batches (`passes` passes over the K states, ~1 ms per batch), flexdyn and Pinocchio batches
// interleaved (alternating which goes first), and the median over the batches of the per-call
// average is reported in ns.
//
// The Pinocchio side lives in libflexdyn_pinocchio_reference.so (pinocchio_reference.cpp), built
// against the Pinocchio wheel's own Eigen and loaded here with dlopen(RTLD_LOCAL | RTLD_DEEPBIND);
// see CMakeLists.txt for why.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sched.h>

#include "flexdyn/flexdyn.hpp"

#ifdef FLEXDYN_HAVE_PINOCCHIO_REFERENCE
#include <dlfcn.h>

#include "pinocchio_reference.h"
#endif

#ifndef FLEXDYN_BENCH_ROBOTS_DIR
#define FLEXDYN_BENCH_ROBOTS_DIR ""
#endif
#ifndef FLEXDYN_BENCH_BUILD_TYPE
#define FLEXDYN_BENCH_BUILD_TYPE "?"
#endif

namespace {

constexpr double kAgreementTol = 1e-9;
constexpr double kTargetRatio = 1.5;

// ------------------------------------------------------------------------------------------------
// Options

struct Options {
  bool quick = false;
  bool all_conventions = false;
  std::string json;
  std::string robots = FLEXDYN_BENCH_ROBOTS_DIR;
  std::vector<std::string> only;
  std::vector<std::string> algos;  ///< empty: all
};

void usage(const char* argv0) {
  std::printf(
      "usage: %s [--quick] [--json FILE] [--robots DIR] [--only NAME[,NAME...]]\n"
      "          [--algos NAME[,NAME...]] [--all-conventions]\n"
      "  --quick            few repetitions (smoke test, a few seconds)\n"
      "  --json FILE        also write the results as JSON\n"
      "  --robots DIR       example-robot-data robots directory (default: %s)\n"
      "  --only NAMES       time only these models (ur5, panda, talos, chain6, chain24, chain96, chain192)\n"
      "  --algos NAMES      time only these algorithms (rnea, aba, crba, fk, jacobians)\n"
      "  --all-conventions  also time Pinocchio's ABA and CRBA with Convention::WORLD\n"
      "                     (rows aba_pinworld, crba_pinworld; flexdyn timed again)\n",
      argv0, *FLEXDYN_BENCH_ROBOTS_DIR ? FLEXDYN_BENCH_ROBOTS_DIR : "(none)");
}

bool parse_args(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs %s\n", a.c_str(), what);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--quick") o.quick = true;
    else if (a == "--all-conventions") o.all_conventions = true;
    else if (a == "--json") o.json = value("a file name");
    else if (a == "--robots") o.robots = value("a directory");
    else if (a == "--only" || a == "--algos") {
      std::vector<std::string>& list = a == "--only" ? o.only : o.algos;
      std::stringstream ss(value("names"));
      std::string s;
      while (std::getline(ss, s, ',')) if (!s.empty()) list.push_back(s);
    } else if (a == "-h" || a == "--help") {
      usage(argv[0]);
      std::exit(0);
    } else {
      std::fprintf(stderr, "unknown argument '%s'\n", a.c_str());
      usage(argv[0]);
      return false;
    }
  }
  return true;
}

// ------------------------------------------------------------------------------------------------
// Machine description

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      if (c != std::string::npos) return line.substr(line.find_first_not_of(" \t", c + 1));
    }
  return "unknown CPU";
}

std::string read_first_line(const char* path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  return line;
}

std::string flexdyn_build_info() {
  std::ostringstream os;
  os << "flexdyn " << FLEXDYN_VERSION << ", Eigen " << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION
     << "." << EIGEN_MINOR_VERSION << " (" << Eigen::SimdInstructionSetsInUse() << "), g++ "
     << __VERSION__ << ", build type " << FLEXDYN_BENCH_BUILD_TYPE
#ifdef NDEBUG
     << ", NDEBUG"
#else
     << ", asserts ON"
#endif
      ;
  return os.str();
}

// ------------------------------------------------------------------------------------------------
// Models

/// URDF of an n-link serial chain of revolute joints with alternating z / y axes and non-trivial
/// (off-centre, rotated, full) inertias.
std::string chain_urdf(int n) {
  std::ostringstream os;
  os << std::setprecision(17);
  auto link = [&](int i) {
    const double m = 1.0 + 0.25 * ((7 * i) % 5);
    const double cx = 0.01 * ((i % 3) - 1), cy = 0.015 * (((i + 1) % 3) - 1), cz = 0.08 + 0.01 * (i % 4);
    const double ixx = 0.012 + 0.001 * (i % 4), iyy = 0.011 + 0.001 * (i % 3), izz = 0.008 + 0.001 * (i % 2);
    const double ixy = 0.0008, ixz = (i % 2 ? 1 : -1) * 0.0005, iyz = 0.0006;
    os << "  <link name=\"link" << i << "\">\n"
       << "    <inertial>\n"
       << "      <origin xyz=\"" << cx << " " << cy << " " << cz << "\" rpy=\"0.1 -0.2 " << 0.05 * (i % 7) << "\"/>\n"
       << "      <mass value=\"" << m << "\"/>\n"
       << "      <inertia ixx=\"" << ixx << "\" ixy=\"" << ixy << "\" ixz=\"" << ixz << "\" iyy=\"" << iyy
       << "\" iyz=\"" << iyz << "\" izz=\"" << izz << "\"/>\n"
       << "    </inertial>\n"
       << "  </link>\n";
  };
  os << "<?xml version=\"1.0\"?>\n<robot name=\"chain" << n << "\">\n";
  link(0);
  for (int i = 1; i <= n; ++i) {
    link(i);
    os << "  <joint name=\"joint" << i << "\" type=\"revolute\">\n"
       << "    <parent link=\"link" << (i - 1) << "\"/>\n"
       << "    <child link=\"link" << i << "\"/>\n"
       << "    <origin xyz=\"0.01 -0.005 0.2\" rpy=\"0.02 -0.01 0.015\"/>\n"
       << "    <axis xyz=\"" << (i % 2 ? "0 0 1" : "0 1 0") << "\"/>\n"
       << "    <limit lower=\"-3.14\" upper=\"3.14\" effort=\"100\" velocity=\"10\"/>\n"
       << "  </joint>\n";
  }
  os << "</robot>\n";
  return os.str();
}

struct ModelSpec {
  std::string name;
  std::string source;  ///< a file path, or URDF text when is_xml
  bool is_xml = false;
  bool floating = false;
};

std::vector<ModelSpec> model_specs(const Options& o) {
  std::vector<ModelSpec> specs;
  if (!o.robots.empty()) {
    specs.push_back({"ur5", o.robots + "/ur_description/urdf/ur5_robot.urdf", false, false});
    specs.push_back({"panda", o.robots + "/panda_description/urdf/panda.urdf", false, false});
    specs.push_back({"talos", o.robots + "/talos_data/robots/talos_full_v2.urdf", false, true});
  } else {
    std::printf("note: no example-robot-data directory (--robots DIR): UR5, Panda and Talos skipped\n");
  }
  for (int n : {6, 24, 96, 192}) specs.push_back({"chain" + std::to_string(n), chain_urdf(n), true, false});
  if (!o.only.empty()) {
    std::vector<ModelSpec> kept;
    for (auto& s : specs)
      if (std::find(o.only.begin(), o.only.end(), s.name) != o.only.end()) kept.push_back(s);
    specs = kept;
  }
  return specs;
}

// ------------------------------------------------------------------------------------------------
// States

struct States {
  int K = 0, nq = 0, nv = 0;
  std::vector<double> Q, V, A, TAU;  ///< K states back to back
  const double* q(int k) const { return Q.data() + static_cast<std::size_t>(k) * nq; }
  const double* v(int k) const { return V.data() + static_cast<std::size_t>(k) * nv; }
  const double* a(int k) const { return A.data() + static_cast<std::size_t>(k) * nv; }
  const double* tau(int k) const { return TAU.data() + static_cast<std::size_t>(k) * nv; }
};

States make_states(const flexdyn::Model& model, int K, unsigned seed) {
  States s;
  s.K = K;
  s.nq = model.nq;
  s.nv = model.nv;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < K; ++k) {
    const Eigen::VectorXd q = flexdyn::random_configuration(model, rng);
    s.Q.insert(s.Q.end(), q.data(), q.data() + q.size());
    for (int i = 0; i < model.nv; ++i) s.V.push_back(U(rng));
    for (int i = 0; i < model.nv; ++i) s.A.push_back(U(rng));
    for (int i = 0; i < model.nv; ++i) s.TAU.push_back(U(rng));
  }
  return s;
}

using CMap = Eigen::Map<const Eigen::VectorXd>;

// ------------------------------------------------------------------------------------------------
// Algorithms and the flexdyn timing batches (the loops a flexdyn user would write)

enum class Algo { Rnea, Aba, Crba, Fk, Jac, AbaWorld, CrbaWorld };

const char* algo_name(Algo a) {
  switch (a) {
    case Algo::Rnea: return "rnea";
    case Algo::Aba: return "aba";
    case Algo::Crba: return "crba";
    case Algo::Fk: return "fk";
    case Algo::Jac: return "jacobians";
    case Algo::AbaWorld: return "aba_pinworld";
    case Algo::CrbaWorld: return "crba_pinworld";
  }
  return "?";
}

__attribute__((noinline)) double fd_batch(Algo algo, const flexdyn::Model& m, flexdyn::Data& d,
                                          const States& s, int passes) {
  double sum = 0;
  const int K = s.K, nq = s.nq, nv = s.nv;
  switch (algo) {
    case Algo::Rnea:
      for (int p = 0; p < passes; ++p)
        for (int k = 0; k < K; ++k)
          sum += flexdyn::rnea(m, d, CMap(s.q(k), nq), CMap(s.v(k), nv), CMap(s.a(k), nv))[0];
      break;
    case Algo::Aba:
    case Algo::AbaWorld:
      for (int p = 0; p < passes; ++p)
        for (int k = 0; k < K; ++k)
          sum += flexdyn::aba(m, d, CMap(s.q(k), nq), CMap(s.v(k), nv), CMap(s.tau(k), nv))[0];
      break;
    case Algo::Crba:
    case Algo::CrbaWorld:
      for (int p = 0; p < passes; ++p)
        for (int k = 0; k < K; ++k) sum += flexdyn::crba(m, d, CMap(s.q(k), nq))(0, 0);
      break;
    case Algo::Fk: {
      const std::size_t last = static_cast<std::size_t>(m.njoints - 1);
      for (int p = 0; p < passes; ++p)
        for (int k = 0; k < K; ++k) {
          flexdyn::forward_kinematics(m, d, CMap(s.q(k), nq));
          sum += d.oMi[last].p[0];
        }
      break;
    }
    case Algo::Jac:
      for (int p = 0; p < passes; ++p)
        for (int k = 0; k < K; ++k)
          sum += flexdyn::compute_joint_jacobians(m, d, CMap(s.q(k), nq))(0, nv - 1);
      break;
  }
  return sum;
}

// ------------------------------------------------------------------------------------------------
// The Pinocchio reference

#ifdef FLEXDYN_HAVE_PINOCCHIO_REFERENCE
struct PinRef {
  const fdpin_api* api = nullptr;
  std::string error;
};

PinRef load_pinocchio_reference() {
  PinRef r;
  const char* env = std::getenv("FLEXDYN_PINOCCHIO_REFERENCE");
  const char* path = env && *env ? env : FLEXDYN_PINOCCHIO_REFERENCE_PATH;
  // RTLD_DEEPBIND: the library and the wheel libraries it pulls in resolve their symbols among
  // themselves first (the wheel's urdfdom, not the system one flexdyn uses); RTLD_LOCAL: nothing
  // of theirs enters the global scope flexdyn resolves in.
  void* h = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND);
  if (!h) {
    r.error = std::string("dlopen(") + path + "): " + dlerror();
    return r;
  }
  auto get = reinterpret_cast<fdpin_get_api_fn>(dlsym(h, "fdpin_get_api"));
  if (!get) {
    r.error = std::string("dlsym(fdpin_get_api): ") + dlerror();
    return r;
  }
  const fdpin_api* api = get();
  if (!api || api->api_version != FDPIN_API_VERSION) {
    r.error = "the reference library has API version " + std::to_string(api ? api->api_version : -1) +
              ", expected " + std::to_string(FDPIN_API_VERSION) + " (rebuild the bench target)";
    return r;
  }
  r.api = api;
  return r;
}

double pin_batch(const fdpin_api* api, Algo algo, fdpin_model* h, const States& s, int passes) {
  switch (algo) {
    case Algo::Rnea: return api->batch_rnea(h, s.K, passes, s.Q.data(), s.V.data(), s.A.data());
    case Algo::Aba: return api->batch_aba(h, FDPIN_LOCAL, s.K, passes, s.Q.data(), s.V.data(), s.TAU.data());
    case Algo::AbaWorld:
      return api->batch_aba(h, FDPIN_WORLD, s.K, passes, s.Q.data(), s.V.data(), s.TAU.data());
    case Algo::Crba: return api->batch_crba(h, FDPIN_LOCAL, s.K, passes, s.Q.data());
    case Algo::CrbaWorld: return api->batch_crba(h, FDPIN_WORLD, s.K, passes, s.Q.data());
    case Algo::Fk: return api->batch_forward_kinematics(h, s.K, passes, s.Q.data());
    case Algo::Jac: return api->batch_joint_jacobians(h, s.K, passes, s.Q.data());
  }
  return 0;
}
#endif

// ------------------------------------------------------------------------------------------------
// Timing

volatile double g_sink = 0;

template <typename F>
double time_ns(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  const double r = f();
  const auto t1 = std::chrono::steady_clock::now();
  g_sink = g_sink + r;
  return std::chrono::duration<double, std::nano>(t1 - t0).count();
}

double median(std::vector<double> x) {
  if (x.empty()) return NAN;
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

struct Timing {
  double fd_ns = NAN, pin_ns = NAN;
};

/// Median per-call ns of fd (and pin, when given), in interleaved batches of passes * K calls.
template <typename FD, typename PIN>
Timing time_pair(FD&& fd, PIN* pin, int K, int reps, double target_batch_ns) {
  // Warm up, then calibrate the number of passes per batch on the faster of the two.
  double t1 = 1e300;
  for (int w = 0; w < 3; ++w) {
    t1 = std::min(t1, time_ns([&] { return fd(1); }));
    if (pin) t1 = std::min(t1, time_ns([&] { return (*pin)(1); }));
  }
  const int passes = std::max(1, static_cast<int>(std::ceil(target_batch_ns / std::max(t1, 1.0))));
  const double calls = static_cast<double>(passes) * K;
  std::vector<double> f, p;
  f.reserve(reps);
  p.reserve(reps);
  for (int r = 0; r < reps; ++r) {
    if (pin && (r & 1)) p.push_back(time_ns([&] { return (*pin)(passes); }) / calls);
    f.push_back(time_ns([&] { return fd(passes); }) / calls);
    if (pin && !(r & 1)) p.push_back(time_ns([&] { return (*pin)(passes); }) / calls);
  }
  Timing t;
  t.fd_ns = median(f);
  if (pin) t.pin_ns = median(p);
  return t;
}

// ------------------------------------------------------------------------------------------------
// Agreement

/// max |x - y| / max |y| (y the Pinocchio reference).
[[maybe_unused]] double rel_err(const double* x, const double* y, std::size_t n) {
  double d = 0, s = 0;
  for (std::size_t i = 0; i < n; ++i) {
    d = std::max(d, std::abs(x[i] - y[i]));
    s = std::max(s, std::abs(y[i]));
  }
  return s > 0 ? d / s : d;
}

struct Result {
  std::string model;
  int nv = 0;
  Algo algo;
  Timing t;
  double err = NAN;  ///< max relative error flexdyn vs Pinocchio over the checked states
};

std::string fmt_ns(double x) {
  if (std::isnan(x)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, x < 1e4 ? "%.1f" : "%.0f", x);
  return b;
}

std::string json_str(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') { o += '\\'; o += c; }
    else if (static_cast<unsigned char>(c) < 0x20) { char b[8]; std::snprintf(b, sizeof b, "\\u%04x", c); o += b; }
    else o += c;
  }
  return o + "\"";
}

std::string json_num(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream os;
  os << std::setprecision(6) << x;
  return os.str();
}


// ------------------------------------------------------------------------------------------------
// Compliant arms, and the way Pinocchio users model them today: per compliant joint a rotor joint
// (branch on the parent) and six extra joints (3 prismatic + 3 revolute, massless links between
// them) carrying the link, whose springs are then applied as joint torques before ABA.

std::string rpy_of(const Eigen::Matrix3d& R) {
  const double p = std::asin(std::max(-1.0, std::min(1.0, -R(2, 0))));
  const double r = std::atan2(R(2, 1), R(2, 2)), y = std::atan2(R(1, 0), R(0, 0));
  std::ostringstream os;
  os << std::setprecision(17) << r << " " << p << " " << y;
  return os.str();
}

std::string vec_str(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << std::setprecision(17) << v[0] << " " << v[1] << " " << v[2];
  return os.str();
}

std::string six_joint_urdf(const flexdyn::CompliantModel& cm) {
  const flexdyn::Model& m = cm.rigid;
  const bool floating = m.njoints > 1 && m.joints[1].type == flexdyn::JointType::FreeFlyer;
  std::ostringstream u;
  u << std::setprecision(17) << "<robot name=\"six_joint_" << m.name << "\">\n";
  auto link = [&](const std::string& name, const flexdyn::Inertia& I) {
    const Eigen::Matrix3d& J = I.I_c;
    u << "  <link name=\"" << name << "\"><inertial><origin xyz=\"" << vec_str(I.com) << "\"/><mass value=\""
      << I.mass << "\"/><inertia ixx=\"" << J(0, 0) << "\" ixy=\"" << J(0, 1) << "\" ixz=\"" << J(0, 2)
      << "\" iyy=\"" << J(1, 1) << "\" iyz=\"" << J(1, 2) << "\" izz=\"" << J(2, 2) << "\"/></inertial></link>\n";
  };
  auto joint = [&](const std::string& name, const char* type, const std::string& parent, const std::string& child,
                   const flexdyn::SE3& X, const Eigen::Vector3d& axis) {
    u << "  <joint name=\"" << name << "\" type=\"" << type << "\"><parent link=\"" << parent
      << "\"/><child link=\"" << child << "\"/><origin xyz=\"" << vec_str(X.p) << "\" rpy=\"" << rpy_of(X.R)
      << "\"/><axis xyz=\"" << vec_str(axis) << "\"/><limit lower=\"-10\" upper=\"10\" effort=\"1\" velocity=\"1\"/></joint>\n";
  };
  // a floating base keeps its free flyer (the loader adds it): the base link is the URDF root
  if (floating) link("L1", m.inertias[1]);
  else u << "  <link name=\"L0\"/>\n";
  const flexdyn::Inertia tiny(1e-9, Eigen::Vector3d::Zero(), 1e-12 * Eigen::Matrix3d::Identity());
  for (int i = floating ? 2 : 1; i < m.njoints; ++i) {
    const std::string parent = "L" + std::to_string(m.parents[i]), id = std::to_string(i);
    const flexdyn::SE3 C = m.placements[i], I3;
    const Eigen::Vector3d a = m.joints[i].axis;
    if (!cm.compliant[i]) {  // a rigid joint stays one joint
      const auto t = m.joints[i].type;
      joint("j" + id, t == flexdyn::JointType::Prismatic ? "prismatic"
                      : t == flexdyn::JointType::RevoluteUnbounded ? "continuous" : "revolute",
            parent, "L" + id, C, a);
      link("L" + id, m.inertias[i]);
      continue;
    }
    joint("j" + id + "_rotor", "revolute", parent, "rotor" + id, C, a);
    link("rotor" + id, flexdyn::Inertia(1e-9, Eigen::Vector3d::Zero(), cm.params[i].rotor_inertia));
    const char* names[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};
    std::string prev = parent;
    for (int k = 0; k < 6; ++k) {
      const std::string child = k < 5 ? "j" + id + "_" + names[k] + "_link" : "L" + id;
      const Eigen::Vector3d ax = k == 5 ? a : Eigen::Vector3d::Unit(k % 3);
      joint("j" + id + "_" + names[k], k < 3 ? "prismatic" : "revolute", prev, child, k == 0 ? C : I3, ax);
      if (k < 5) link(child, tiny);
      else link(child, m.inertias[i]);
      prev = child;
    }
  }
  u << "</robot>\n";
  return u.str();
}

/// Every revolute joint compliant (gear drive, stiffness of the order of the seed's arm); prismatic
/// joints and a floating base stay rigid.
flexdyn::CompliantModel compliant_version(const flexdyn::Model& m) {
  flexdyn::CompliantJointParams p = flexdyn::CompliantJointParams::isotropic(1e7, 1e3, 1e5, 1e2);
  p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
  p.gear_ratio = 60;
  std::vector<bool> which(static_cast<std::size_t>(m.njoints), false);
  for (int i = 1; i < m.njoints; ++i)
    which[static_cast<std::size_t>(i)] = m.joints[i].type == flexdyn::JointType::Revolute ||
                                         m.joints[i].type == flexdyn::JointType::RevoluteUnbounded;
  return flexdyn::CompliantModel(m, which, std::vector<flexdyn::CompliantJointParams>(m.njoints, p));
}

struct CompliantRow {
  std::string model, what;
  int nv = 0;
  double ns = NAN;
};

/// Median ns per call of f() over `reps` batches of ~target_batch_ns.
template <typename F>
double time_one(F&& f, int reps, double target_batch_ns) {
  double t1 = 1e300;
  for (int w = 0; w < 3; ++w) t1 = std::min(t1, time_ns([&] { return f(); }));
  const int calls = std::max(1, static_cast<int>(std::ceil(target_batch_ns / std::max(t1, 1.0))));
  std::vector<double> t;
  for (int r = 0; r < reps; ++r)
    t.push_back(time_ns([&] {
                  double s = 0;
                  for (int c = 0; c < calls; ++c) s += f();
                  return s;
                }) / calls);
  return median(t);
}
}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!parse_args(argc, argv, opt)) return 2;
  const int K = opt.quick ? 16 : 64;
  const int reps = opt.quick ? 15 : 201;
  const double target_batch_ns = opt.quick ? 2e5 : 1e6;
  const unsigned seed = 20240611u;
  [[maybe_unused]] const int ncheck = 5;

  // --- machine ---
  cpu_set_t cs;
  CPU_ZERO(&cs);
  const int ncpu_allowed = sched_getaffinity(0, sizeof cs, &cs) == 0 ? CPU_COUNT(&cs) : -1;
  const std::string cpu = cpu_model();
  const std::string fd_info = flexdyn_build_info();
  std::string pin_info = "not built";
  std::printf("flexdyn timing benchmark%s\n", opt.quick ? " (--quick)" : "");
  std::printf("CPU       : %s (%d CPU(s) allowed by affinity; loadavg %s)\n", cpu.c_str(), ncpu_allowed,
              read_first_line("/proc/loadavg").c_str());
  const std::string gov = read_first_line("/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor");
  if (!gov.empty()) std::printf("governor  : %s\n", gov.c_str());
  std::printf("flexdyn   : %s\n", fd_info.c_str());

#ifdef FLEXDYN_HAVE_PINOCCHIO_REFERENCE
  PinRef pinref = load_pinocchio_reference();
  const fdpin_api* api = pinref.api;
  if (api) pin_info = api->build_info();
  else pin_info = "FAILED TO LOAD: " + pinref.error;
  std::printf("pinocchio : %s\n", pin_info.c_str());
#else
  std::printf("pinocchio : the Pinocchio reference was not built (pip wheel 'pin' not found at configure\n"
              "            time, or FLEXDYN_BENCH_PINOCCHIO=OFF); timing flexdyn alone\n");
#endif
  std::printf("method    : K=%d states/model (seed %u), median over %d interleaved batches of ~%.1f ms\n\n", K,
              seed, reps, target_batch_ns * 1e-6);
  std::fflush(stdout);

  std::vector<Algo> algos = {Algo::Rnea, Algo::Aba, Algo::Crba, Algo::Fk, Algo::Jac};
#ifdef FLEXDYN_HAVE_PINOCCHIO_REFERENCE
  if (opt.all_conventions && api) {
    algos.push_back(Algo::AbaWorld);
    algos.push_back(Algo::CrbaWorld);
  }
#endif
  if (!opt.algos.empty()) {
    std::vector<Algo> kept;
    for (Algo a : algos) {
      std::string base = algo_name(a);
      base = base.substr(0, base.find('_'));
      if (std::find(opt.algos.begin(), opt.algos.end(), base) != opt.algos.end()) kept.push_back(a);
    }
    algos = kept;
  }

  std::vector<Result> results;
  bool any_disagreement = false;
  for (const ModelSpec& spec : model_specs(opt)) {
    flexdyn::Model model;
    try {
      model = spec.is_xml ? flexdyn::load_urdf_string(spec.source, spec.floating, spec.name)
                          : flexdyn::load_urdf(spec.source, spec.floating);
    } catch (const std::exception& e) {
      std::printf("%-9s: flexdyn could not load it, skipped: %s\n", spec.name.c_str(), e.what());
      continue;
    }
    flexdyn::Data data(model);
    const States st = make_states(model, K, seed);
    const int nv = model.nv;
    [[maybe_unused]] const int nq = model.nq;

    std::vector<double> err(algos.size(), NAN);
#ifdef FLEXDYN_HAVE_PINOCCHIO_REFERENCE
    fdpin_model* ph = nullptr;
    if (api) {
      char msg[1024] = "";
      ph = spec.is_xml ? api->load_urdf_xml(spec.source.c_str(), spec.floating, msg, sizeof msg)
                       : api->load_urdf_file(spec.source.c_str(), spec.floating, msg, sizeof msg);
      if (!ph) std::printf("%-9s: Pinocchio could not load it (%s); flexdyn timed alone\n", spec.name.c_str(), msg);
    }
    if (ph) {  // same configuration layout?
      std::string why;
      if (api->nq(ph) != nq || api->nv(ph) != nv || api->njoints(ph) != model.njoints)
        why = "nq/nv/njoints " + std::to_string(api->nq(ph)) + "/" + std::to_string(api->nv(ph)) + "/" +
              std::to_string(api->njoints(ph)) + " vs flexdyn " + std::to_string(nq) + "/" +
              std::to_string(nv) + "/" + std::to_string(model.njoints);
      for (int j = 1; why.empty() && j < model.njoints; ++j)
        if (model.names[j] != api->joint_name(ph, j) || model.joints[j].idx_q != api->joint_idx_q(ph, j) ||
            model.joints[j].idx_v != api->joint_idx_v(ph, j))
          why = "joint " + std::to_string(j) + " is '" + model.names[j] + "' in flexdyn, '" +
                api->joint_name(ph, j) + "' in Pinocchio (or idx_q/idx_v differ)";
      if (!why.empty()) {
        std::printf("%-9s: WARNING: the models differ (%s); Pinocchio not timed\n", spec.name.c_str(), why.c_str());
        any_disagreement = true;
        api->destroy(ph);
        ph = nullptr;
      }
    }
    if (ph) {  // agreement on a few states
      std::vector<double> out(static_cast<std::size_t>(std::max(nv * nv, std::max(12 * model.njoints, 6 * nv))));
      auto note = [&](Algo a, double e) {
        for (std::size_t i = 0; i < algos.size(); ++i)
          if (algos[i] == a) err[i] = std::isnan(err[i]) ? e : std::max(err[i], e);
      };
      double sym = 0;
      for (int k = 0; k < std::min(ncheck, K); ++k) {
        const CMap q(st.q(k), nq), v(st.v(k), nv), a(st.a(k), nv), tau(st.tau(k), nv);
        api->rnea(ph, st.q(k), st.v(k), st.a(k), out.data());
        note(Algo::Rnea, rel_err(flexdyn::rnea(model, data, q, v, a).data(), out.data(), nv));
        for (Algo al : {Algo::Aba, Algo::AbaWorld}) {
          api->aba(ph, al == Algo::Aba ? FDPIN_LOCAL : FDPIN_WORLD, st.q(k), st.v(k), st.tau(k), out.data());
          note(al, rel_err(flexdyn::aba(model, data, q, v, tau).data(), out.data(), nv));
        }
        for (Algo al : {Algo::Crba, Algo::CrbaWorld}) {
          api->crba(ph, al == Algo::Crba ? FDPIN_LOCAL : FDPIN_WORLD, st.q(k), out.data());
          const Eigen::MatrixXd& M = flexdyn::crba(model, data, q);
          const Eigen::Map<const Eigen::MatrixXd> Mp(out.data(), nv, nv);
          double d = 0, s = 0;
          for (int c = 0; c < nv; ++c)
            for (int r = 0; r <= c; ++r) {
              d = std::max(d, std::abs(M(r, c) - Mp(r, c)));
              s = std::max(s, std::abs(Mp(r, c)));
            }
          note(al, s > 0 ? d / s : d);
          sym = std::max(sym, (M - M.transpose()).cwiseAbs().maxCoeff() / std::max(s, 1e-300));
        }
        api->forward_kinematics(ph, st.q(k), out.data());
        flexdyn::forward_kinematics(model, data, q);
        std::vector<double> mine(static_cast<std::size_t>(12 * model.njoints));
        for (int j = 0; j < model.njoints; ++j) {
          Eigen::Map<Eigen::Matrix3d>(mine.data() + 12 * j) = data.oMi[j].R;
          Eigen::Map<Eigen::Vector3d>(mine.data() + 12 * j + 9) = data.oMi[j].p;
        }
        note(Algo::Fk, rel_err(mine.data(), out.data(), mine.size()));
        api->joint_jacobians(ph, st.q(k), out.data());
        note(Algo::Jac, rel_err(flexdyn::compute_joint_jacobians(model, data, q).data(), out.data(),
                                static_cast<std::size_t>(6 * nv)));
      }
      std::printf("%-9s: agreement (max rel. err., %d states):", spec.name.c_str(), std::min(ncheck, K));
      for (std::size_t i = 0; i < algos.size(); ++i) std::printf(" %s %.1e", algo_name(algos[i]), err[i]);
      std::printf(", flexdyn M asymmetry %.1e\n", sym);
      for (std::size_t i = 0; i < algos.size(); ++i)
        if (!(err[i] <= kAgreementTol)) {
          any_disagreement = true;
          std::printf("\n!!!!! WARNING: %s: flexdyn and Pinocchio DISAGREE on %s: max relative error %.3e > %.0e !!!!!\n\n",
                      spec.name.c_str(), algo_name(algos[i]), err[i], kAgreementTol);
        }
      if (!(sym <= kAgreementTol)) {
        any_disagreement = true;
        std::printf("\n!!!!! WARNING: %s: flexdyn's M is not symmetric (%.3e) !!!!!\n\n", spec.name.c_str(), sym);
      }
    }
#endif
    std::fflush(stdout);

    for (std::size_t ia = 0; ia < algos.size(); ++ia) {
      const Algo al = algos[ia];
      auto fd = [&](int passes) { return fd_batch(al, model, data, st, passes); };
      Timing t;
#ifdef FLEXDYN_HAVE_PINOCCHIO_REFERENCE
      auto pin = [&](int passes) { return pin_batch(api, al, ph, st, passes); };
      if (ph) t = time_pair(fd, &pin, K, reps, target_batch_ns);
      else t = time_pair(fd, static_cast<decltype(pin)*>(nullptr), K, reps, target_batch_ns);
#else
      t = time_pair(fd, static_cast<decltype(fd)*>(nullptr), K, reps, target_batch_ns);
#endif
      results.push_back({spec.name, nv, al, t, err[ia]});
    }
#ifdef FLEXDYN_HAVE_PINOCCHIO_REFERENCE
    if (ph) api->destroy(ph);
#endif
  }

  // --- table ---
  std::vector<std::string> models;
  for (const auto& r : results)
    if (std::find(models.begin(), models.end(), r.model) == models.end()) models.push_back(r.model);
  std::printf("\nmedian ns per call; ratio = flexdyn / pinocchio (target <= %.1f, '!' above)\n", kTargetRatio);
  std::printf("%-9s %4s", "", "");
  for (Algo a : algos) std::printf(" | %-24s", algo_name(a));
  std::printf("\n%-9s %4s", "model", "nv");
  for (std::size_t i = 0; i < algos.size(); ++i) std::printf(" | %8s %8s %6s", "flexdyn", "pinocch", "ratio");
  std::printf("\n");
  int above = 0;
  for (const auto& m : models) {
    int nvm = 0;
    for (const auto& r : results) if (r.model == m) nvm = r.nv;
    std::printf("%-9s %4d", m.c_str(), nvm);
    for (Algo a : algos)
      for (const auto& r : results)
        if (r.model == m && r.algo == a) {
          const double ratio = r.t.fd_ns / r.t.pin_ns;
          char rb[16] = "-";
          if (std::isfinite(ratio)) std::snprintf(rb, sizeof rb, "%.2f%s", ratio, ratio > kTargetRatio ? "!" : " ");
          if (std::isfinite(ratio) && ratio > kTargetRatio) ++above;
          std::printf(" | %8s %8s %6s", fmt_ns(r.t.fd_ns).c_str(), fmt_ns(r.t.pin_ns).c_str(), rb);
        }
    std::printf("\n");
  }
  if (above) std::printf("\n%d ratio(s) above the target %.1f\n", above, kTargetRatio);
  if (any_disagreement) std::printf("\nWARNING: flexdyn and Pinocchio disagree somewhere (see above)\n");


  // --- rigid contact: constrained forward dynamics of Talos standing on both soles (12 rows) ---
  struct ContactTiming {
    std::string model;
    int nv = 0, rows = 0;
    Timing t;
    double err = NAN;
  };
  std::vector<ContactTiming> ctimes;
  if (opt.algos.empty() || std::find(opt.algos.begin(), opt.algos.end(), "contact") != opt.algos.end()) {
    for (const ModelSpec& spec : model_specs(opt)) {
      if (spec.name != "talos") continue;
      flexdyn::Model model;
      try {
        model = flexdyn::load_urdf(spec.source, spec.floating);
      } catch (const std::exception& e) {
        std::printf("contact: %s not loaded: %s\n", spec.name.c_str(), e.what());
        continue;
      }
      flexdyn::ContactModel cm(model);
      const char* soles[] = {"left_sole_link", "right_sole_link"};
      for (const char* f : soles) {
        flexdyn::Contact c;
        c.name = f;
        c.frame = f;
        c.type = flexdyn::ContactType::Flat;
        cm.add_contact(c);
      }
      flexdyn::ContactData cdata(cm);
      const std::vector<flexdyn::ContactMode> modes(2, flexdyn::ContactMode::Stick);
      const States st = make_states(model, K, seed);
      std::vector<Eigen::VectorXd> qs, vs, ts;
      for (int k = 0; k < K; ++k) {
        qs.emplace_back(CMap(st.q(k), model.nq));
        vs.emplace_back(CMap(st.v(k), model.nv));
        ts.emplace_back(CMap(st.tau(k), model.nv));
      }
      auto fd = [&](int passes) {
        double sum = 0;
        for (int p = 0; p < passes; ++p)
          for (int k = 0; k < K; ++k) sum += flexdyn::contact_forward_dynamics(cm, cdata, qs[k], vs[k], ts[k], modes)[0];
        return sum;
      };
      ContactTiming row{spec.name, model.nv, cm.rows(modes), Timing(), NAN};
#ifdef FLEXDYN_HAVE_PINOCCHIO_REFERENCE
      fdpin_model* ph = nullptr;
      if (api) {
        char msg[1024] = "";
        ph = api->load_urdf_file(spec.source.c_str(), spec.floating, msg, sizeof msg);
        if (ph && api->set_flat_contacts(ph, 2, soles, msg, sizeof msg) != 0) {
          std::printf("contact: Pinocchio's contacts failed: %s\n", msg);
          api->destroy(ph);
          ph = nullptr;
        }
      }
      if (ph) {
        std::vector<double> ddq(static_cast<std::size_t>(model.nv)), lam(12);
        double e = 0;
        for (int k = 0; k < std::min(ncheck, K); ++k) {
          api->constraint_dynamics(ph, st.q(k), st.v(k), st.tau(k), ddq.data(), lam.data());
          const Eigen::VectorXd a = flexdyn::contact_forward_dynamics(cm, cdata, qs[k], vs[k], ts[k], modes);
          e = std::max(e, rel_err(a.data(), ddq.data(), ddq.size()));
          e = std::max(e, rel_err(cdata.lambda.data(), lam.data(), lam.size()));
        }
        row.err = e;
        auto pin = [&](int passes) { return api->batch_constraint_dynamics(ph, K, passes, st.Q.data(), st.V.data(), st.TAU.data()); };
        row.t = time_pair(fd, &pin, K, reps, target_batch_ns);
        api->destroy(ph);
      } else {
        row.t = time_pair(fd, static_cast<decltype(fd)*>(nullptr), K, reps, target_batch_ns);
      }
#else
      row.t = time_pair(fd, static_cast<decltype(fd)*>(nullptr), K, reps, target_batch_ns);
#endif
      ctimes.push_back(row);
    }
    std::printf("\nrigid contact: constrained forward dynamics (flexdyn contact_forward_dynamics, Pinocchio\n"
                "constraintDynamics with its exact solve), both soles welded: median ns per call\n");
    std::printf("%-9s %4s %5s %10s %10s %7s %10s\n", "model", "nv", "rows", "flexdyn", "pinocchio", "ratio", "max err");
    for (const auto& r : ctimes)
      std::printf("%-9s %4d %5d %10s %10s %7.2f %10.1e\n", r.model.c_str(), r.nv, r.rows, fmt_ns(r.t.fd_ns).c_str(),
                  fmt_ns(r.t.pin_ns).c_str(), r.t.fd_ns / r.t.pin_ns, r.err);
  }

  // --- compliant arms: the O(n) compliant algorithms versus ABA on the six-extra-joint model ---
  std::vector<CompliantRow> crow;
  if (opt.algos.empty() || std::find(opt.algos.begin(), opt.algos.end(), "compliant") != opt.algos.end()) {
    struct CSpec {
      std::string name;
      flexdyn::CompliantModel cm;
      bool floating = false;
    };
    std::vector<CSpec> cspecs;
    try {
      cspecs.push_back({"seed_arm", flexdyn::load_compliant_urdf(FLEXDYN_BENCH_MODELS_DIR "/seed_elbow_6dof.urdf")});
    } catch (const std::exception& e) {
      std::printf("seed arm not loaded: %s\n", e.what());
    }
    for (const ModelSpec& spec : model_specs(opt)) {
      if (spec.name != "ur5" && spec.name != "panda" && spec.name != "talos") continue;
      try {
        const flexdyn::Model rm = spec.is_xml ? flexdyn::load_urdf_string(spec.source, spec.floating, spec.name)
                                              : flexdyn::load_urdf(spec.source, spec.floating);
        cspecs.push_back({spec.name, compliant_version(rm), spec.floating});
      } catch (const std::exception& e) {
        std::printf("%s: no compliant version: %s\n", spec.name.c_str(), e.what());
      }
    }
    for (int n : {24, 96}) {
      flexdyn::Model chain;
      for (int i = 1; i <= n; ++i) {
        const int id = chain.add_joint(i - 1, flexdyn::JointModelTpl<double>::make(flexdyn::JointType::Revolute,
                                                                                  Eigen::Vector3d::Unit(i % 2 ? 2 : 1)),
                                       flexdyn::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i == 1 ? 0.0 : 0.3, 0, 0)),
                                       "j" + std::to_string(i));
        chain.append_body(id, flexdyn::Inertia(1.0, Eigen::Vector3d(0.15, 0, 0), Eigen::Vector3d(0.01, 0.02, 0.03).asDiagonal()));
      }
      flexdyn::CompliantJointParams p = flexdyn::CompliantJointParams::isotropic(1e7, 1e3, 1e5, 1e2);
      p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
      p.gear_ratio = 60;
      cspecs.push_back({"chain" + std::to_string(n),
                        flexdyn::CompliantModel(chain, std::vector<bool>(n + 1, true),
                                                std::vector<flexdyn::CompliantJointParams>(n + 1, p)),
                        false});
    }
    for (const CSpec& cs : cspecs) {
      const flexdyn::CompliantModel& cm = cs.cm;
      std::unique_ptr<flexdyn::SmallDeformationModel> smp;  // needs every joint compliant
      try {
        smp = std::make_unique<flexdyn::SmallDeformationModel>(cm);
      } catch (const flexdyn::ModelError&) {
      }
      std::mt19937 rng(seed);
      std::uniform_real_distribution<double> U(-1.0, 1.0);
      std::vector<Eigen::VectorXd> qs, vs, us, xs, xds;
      for (int k = 0; k < K; ++k) {
        Eigen::VectorXd qr = flexdyn::random_configuration(cm.rigid, rng);
        Eigen::VectorXd dq = Eigen::VectorXd::NullaryExpr(cm.nv(), [&] { return 1e-4 * U(rng); });
        qs.push_back(flexdyn::integrate(cm.augmented, cm.undeformed_configuration(qr), dq));
        vs.push_back(Eigen::VectorXd::NullaryExpr(cm.nv(), [&] { return U(rng); }));
        us.push_back(Eigen::VectorXd::NullaryExpr(cm.nu(), [&] { return U(rng); }));
        if (smp) {
          Eigen::VectorXd x, xd;
          flexdyn::exact_to_small_state(*smp, qs.back(), vs.back(), x, xd);
          xs.push_back(x);
          xds.push_back(xd);
        }
      }
      flexdyn::CompliantData cd(cm);
      int k = 0;
      auto next = [&] { k = (k + 1) % K; return k; };
      auto row = [&](const std::string& what, int nv, double ns) { crow.push_back({cs.name, what, nv, ns}); };
      if (smp) {
        const flexdyn::SmallDeformationModel& sm = *smp;
        flexdyn::SmallDeformationData sd(sm);
        row("flexdyn compliant FD, small mode", sm.nx(), time_one([&] {
              const int j = next();
              return flexdyn::small_deformation_forward_dynamics<double>(sm, sd, xs[j], xds[j], us[j])[0];
            }, reps, target_batch_ns));
        row("flexdyn compliant ID, small mode", sm.nx(), time_one([&] {
              const int j = next();
              return flexdyn::small_deformation_inverse_dynamics<double>(sm, sd, xs[j], xds[j], us[j])[0];
            }, reps, target_batch_ns));
      }
      row("flexdyn compliant FD, exact mode", cm.nv(), time_one([&] {
            const int j = next();
            return flexdyn::compliant_forward_dynamics(cm, cd, qs[j], vs[j], us[j])[0];
          }, reps, target_batch_ns));
      row("flexdyn compliant ID, exact mode", cm.nv(), time_one([&] {
            const int j = next();
            return flexdyn::compliant_inverse_dynamics(cm, cd, qs[j], vs[j], us[j])[0];
          }, reps, target_batch_ns));
      // the six-extra-joint model: ABA only (spring torques not included, in Pinocchio's favour)
      const std::string xml = six_joint_urdf(cm);
      const flexdyn::Model six = flexdyn::load_urdf_string(xml, cs.floating, "six_joint");
      flexdyn::Data sixd(six);
      const States st = make_states(six, K, seed);
      row("flexdyn ABA, six-extra-joint model", six.nv, time_one([&] {
            const int j = next();
            return flexdyn::aba(six, sixd, CMap(st.q(j), six.nq), CMap(st.v(j), six.nv), CMap(st.tau(j), six.nv))[0];
          }, reps, target_batch_ns));
#ifdef FLEXDYN_HAVE_PINOCCHIO_REFERENCE
      if (api) {
        char msg[1024] = "";
        fdpin_model* ph = api->load_urdf_xml(xml.c_str(), cs.floating ? 1 : 0, msg, sizeof msg);
        if (ph && api->nv(ph) == six.nv) {
          const double ns = time_one([&] { return api->batch_aba(ph, FDPIN_LOCAL, K, 1, st.Q.data(), st.V.data(), st.TAU.data()); },
                                     reps, target_batch_ns) / K;
          row("Pinocchio ABA, six-extra-joint model", six.nv, ns);
        } else {
          std::printf("%s: Pinocchio could not load the six-joint model: %s\n", cs.name.c_str(), msg);
        }
        if (ph) api->destroy(ph);
      }
#endif
    }
    std::printf("\ncompliant arms (gear drive): median ns per call; ratio = time / Pinocchio ABA on the same arm\n"
                "modelled with a rotor joint and six extra joints per compliant joint (its spring torques not\n"
                "counted, in Pinocchio's favour)\n");
    std::printf("%-9s %-40s %5s %10s %7s\n", "model", "algorithm", "nv", "ns", "ratio");
    for (const auto& r : crow) {
      double ref = NAN;
      for (const auto& o : crow)
        if (o.model == r.model && o.what.rfind("Pinocchio", 0) == 0) ref = o.ns;
      std::printf("%-9s %-40s %5d %10s %7s\n", r.model.c_str(), r.what.c_str(), r.nv, fmt_ns(r.ns).c_str(),
                  std::isfinite(ref) ? (std::to_string(r.ns / ref).substr(0, 4)).c_str() : "-");
    }
  }

  // --- JSON ---
  if (!opt.json.empty()) {
    std::ofstream f(opt.json);
    f << "{\n  \"cpu\": " << json_str(cpu) << ",\n  \"flexdyn\": " << json_str(fd_info)
      << ",\n  \"pinocchio\": " << json_str(pin_info) << ",\n  \"quick\": " << (opt.quick ? "true" : "false")
      << ",\n  \"states\": " << K << ",\n  \"batches\": " << reps << ",\n  \"results\": [\n";
    for (std::size_t i = 0; i < results.size(); ++i) {
      const auto& r = results[i];
      f << "    {\"name\": " << json_str(algo_name(r.algo)) << ", \"model\": " << json_str(r.model)
        << ", \"nv\": " << r.nv << ", \"flexdyn_ns\": " << json_num(r.t.fd_ns)
        << ", \"pinocchio_ns\": " << json_num(r.t.pin_ns) << ", \"ratio\": " << json_num(r.t.fd_ns / r.t.pin_ns)
        << ", \"max_rel_err\": " << json_num(r.err) << "}" << (i + 1 < results.size() ? "," : "") << "\n";
    }
    f << "  ],\n  \"contact\": [\n";
    for (std::size_t i = 0; i < ctimes.size(); ++i)
      f << "    {\"model\": " << json_str(ctimes[i].model) << ", \"nv\": " << ctimes[i].nv << ", \"rows\": "
        << ctimes[i].rows << ", \"flexdyn_ns\": " << json_num(ctimes[i].t.fd_ns) << ", \"pinocchio_ns\": "
        << json_num(ctimes[i].t.pin_ns) << ", \"ratio\": " << json_num(ctimes[i].t.fd_ns / ctimes[i].t.pin_ns)
        << ", \"max_rel_err\": " << json_num(ctimes[i].err) << "}" << (i + 1 < ctimes.size() ? "," : "") << "\n";
    f << "  ],\n  \"compliant\": [\n";
    for (std::size_t i = 0; i < crow.size(); ++i)
      f << "    {\"model\": " << json_str(crow[i].model) << ", \"name\": " << json_str(crow[i].what)
        << ", \"nv\": " << crow[i].nv << ", \"ns\": " << json_num(crow[i].ns) << "}"
        << (i + 1 < crow.size() ? "," : "") << "\n";
    f << "  ]\n}\n";
    if (!f) {
      std::fprintf(stderr, "could not write %s\n", opt.json.c_str());
      return 1;
    }
    std::printf("\nwrote %s\n", opt.json.c_str());
  }
  return 0;
}
