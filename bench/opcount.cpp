// Operation counts of the real algorithms, measured with the counting scalar
// (flexdyn::Counted), on serial chains n = 1..30, fitted exactly as a*n + b and
// printed beside the seed's Tables 7.1 and 8.1 (SPEC §1.3-1.4).
//   flexdyn_bench_opcount [--json FILE] [--nmax N]
// Chains: revolute joints with axes alternating z and y, links 0.3 m along x,
// every joint compliant (gear drive, or direct drive) for the compliant rows.
#include <flexdyn/flexdyn.hpp>

#include "chains.hpp"

#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

using namespace flexdyn;

namespace {

using flexdyn_bench::compliant_serial_chain;
using flexdyn_bench::serial_chain;

VectorX<Counted> constant(int size, double x) { return VectorX<Counted>::Constant(size, Counted(x)); }

/// The augmented state of a chain with a small deformation everywhere (generic values).
void deformed_state(const CompliantModel& cm, VectorX<Counted>& q, VectorX<Counted>& v) {
  Eigen::VectorXd qd = cm.undeformed_configuration(Eigen::VectorXd::Constant(cm.rigid.nq, 0.3));
  qd = integrate(cm.augmented, qd, Eigen::VectorXd::Constant(cm.augmented.nv, 1e-3));
  q = qd.cast<Counted>();
  v = Eigen::VectorXd::Constant(cm.augmented.nv, 0.2).cast<Counted>();
}

struct Algorithm {
  std::string name;
  std::function<OpCounts(int)> count;
  // the seed's figures (multiplications and additions as a n + b), 0 when none
  double seed_mul_a, seed_mul_b, seed_add_a, seed_add_b;
  std::string seed_label;
};

struct Fit {
  double a = 0, b = 0, max_residual = 0;
};

Fit fit(const std::vector<int>& n, const std::vector<double>& y) {
  double sn = 0, sy = 0, snn = 0, sny = 0;
  const double k = static_cast<double>(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    sn += n[i]; sy += y[i]; snn += double(n[i]) * n[i]; sny += n[i] * y[i];
  }
  Fit f;
  f.a = (k * sny - sn * sy) / (k * snn - sn * sn);
  f.b = (sy - f.a * sn) / k;
  for (std::size_t i = 0; i < n.size(); ++i) f.max_residual = std::max(f.max_residual, std::abs(y[i] - f.a * n[i] - f.b));
  return f;
}

std::string linear(const Fit& f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0fn %c %.0f", f.a, f.b < 0 ? '-' : '+', std::abs(f.b));
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json;
  int nmax = 30;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) json = argv[++i];
    else if (a == "--nmax" && i + 1 < argc) nmax = std::stoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: %s [--json FILE] [--nmax N]\n", argv[0]);
      return 2;
    }
  }
  std::vector<Algorithm> algos;
  auto rigid = [](const std::string& which) {
    return [which](int n) {
      const ModelTpl<Counted> m = serial_chain(n).cast<Counted>();
      DataTpl<Counted> d(m);
      const VectorX<Counted> x = constant(n, 0.3);
      OpCountScope scope;
      if (which == "rnea") rnea(m, d, x, x, x);
      else if (which == "aba") aba(m, d, x, x, x);
      else crba(m, d, x);
      return scope.counts();
    };
  };
  algos.push_back({"rigid RNEA", rigid("rnea"), 137, -22, 101, -11, "Luh-Walker-Paul (Table 7.1)"});
  algos.push_back({"rigid ABA", rigid("aba"), 0, 0, 0, 0, ""});
  algos.push_back({"rigid CRBA", rigid("crba"), 0, 0, 0, 0, ""});
  auto compliant_fd = [](DriveType drive) {
    return [drive](int n) {
      const CompliantModel cm = compliant_serial_chain(n, drive);
      const ModelTpl<Counted> aug = cm.augmented.cast<Counted>();
      DataTpl<Counted> d(aug);
      VectorX<Counted> q, v, tau;
      deformed_state(cm, q, v);
      const VectorX<Counted> u = constant(cm.nu(), 0.1);
      OpCountScope scope;
      compliant_forward_dynamics<Counted>(cm, aug, d, tau, q, v, u);
      return scope.counts();
    };
  };
  auto small = [](DriveType drive, SmallDeformationProblem problem, bool general = false) {
    return [drive, problem, general](int n) {
      const SmallDeformationModel sm(general ? flexdyn_bench::general_compliant_serial_chain(n, drive)
                                             : compliant_serial_chain(n, drive));
      SmallDeformationDataTpl<Counted> d(sm);
      VectorX<Counted> x = constant(sm.nx(), 1e-3), xd = constant(sm.nx(), 0.2);
      for (int i = 0; i < n; ++i) {
        x[7 * i] = xd[7 * i] = Counted(0.3);
        if (drive != DriveType::Gear) x[7 * i + 6] = xd[7 * i + 6] = Counted(0.0);  // no axial deformation
      }
      const VectorX<Counted> input = constant(n, 0.1);
      OpCountScope scope;
      small_deformation_dynamics<Counted>(sm, d, x, xd, input, problem);
      return scope.counts();
    };
  };
  algos.push_back({"compliant forward dynamics, gear drive (small mode)", small(DriveType::Gear, SmallDeformationProblem::Forward),
                   280, -87, 236, -74, "seed, gear drive (Table 8.1)"});
  algos.push_back({"  the same, general geometry (no structural zeros)",
                   small(DriveType::Gear, SmallDeformationProblem::Forward, true), 0, 0, 0, 0, ""});
  algos.push_back({"compliant forward dynamics, direct drive (small mode)",
                   small(DriveType::Direct, SmallDeformationProblem::Forward), 251, -71, 210, -60,
                   "seed, direct drive (Table 8.1)"});
  algos.push_back({"compliant inverse dynamics, gear drive (small mode)",
                   small(DriveType::Gear, SmallDeformationProblem::Inverse), 212, -6, 192, -12,
                   "seed's joint-deformation algorithm (Table 7.1)"});
  algos.push_back({"static-deflection residual, small mode (1+6n per step)",
                   [](int n) {
                     const SmallDeformationModel sm(compliant_serial_chain(n, DriveType::Gear));
                     SmallDeformationDataTpl<Counted> d(sm);
                     VectorX<Counted> x = constant(sm.nx(), 1e-3);
                     for (int i = 0; i < n; ++i) x[7 * i] = Counted(0.3);
                     const VectorX<Counted> rest = constant(sm.nx(), 0.0), hold = constant(n, 0.0);
                     OpCountScope scope;
                     small_deformation_dynamics<Counted>(sm, d, x, rest, hold, SmallDeformationProblem::Inverse);
                     return scope.counts();
                   },
                   0, 0, 0, 0, ""});
  algos.push_back({"compliant forward dynamics, gear drive (exact mode)", compliant_fd(DriveType::Gear), 0, 0, 0, 0,
                   ""});
  algos.push_back({"compliant forward dynamics, direct drive (exact mode)", compliant_fd(DriveType::Direct), 0, 0,
                   0, 0, ""});
  algos.push_back({"compliant inverse dynamics, gear drive (exact mode)",
                   [](int n) {
                     const CompliantModel cm = compliant_serial_chain(n, DriveType::Gear);
                     const ModelTpl<Counted> aug = cm.augmented.cast<Counted>();
                     DataTpl<Counted> d(aug);
                     const CompliantData cdd(cm);
                     VectorX<Counted> q, v, tau;
                     deformed_state(cm, q, v);
                     VectorX<Counted> given = VectorX<Counted>::Zero(aug.nv);
                     for (int i = 1; i <= n; ++i) given[aug.joints[cm.rotor_joint[i]].idx_v] = Counted(60 * 0.5);
                     OpCountScope scope;
                     compliant_generalized_forces<Counted>(cm, aug, q, v, constant(n, 0.0), tau);
                     hybrid_dynamics(aug, d, q, v, tau, given, cdd.prescribed);
                     return scope.counts();
                   },
                   0, 0, 0, 0, ""});

  std::vector<int> ns;
  for (int n = 1; n <= nmax; ++n) ns.push_back(n);
  std::printf("Operation counts measured with flexdyn::Counted on serial chains n = 1..%d (fit a n + b).\n", nmax);
  std::printf("'+' counts additions and subtractions, as the seed's tables do.\n\n");
  std::printf("%-56s | %-14s %-14s | %7s %7s | %5s %5s %5s %5s | %s\n", "algorithm", "x (n-DOF)", "+ (n-DOF)", "x (6)",
              "+ (6)", "/", "sqrt", "sin", "atan", "max residual of fit (x, +)");
  std::ofstream js;
  if (!json.empty()) {
    js.open(json);
    js << "{\n  \"results\": [\n";
  }
  bool first = true;
  for (const Algorithm& al : algos) {
    std::vector<double> mul, add;
    OpCounts six;
    for (int n : ns) {
      const OpCounts c = al.count(n);
      mul.push_back(double(c.mul));
      add.push_back(double(c.additive()));
      if (n == 6) six = c;
    }
    const Fit fm = fit(ns, mul), fa = fit(ns, add);
    const bool is_linear = fm.max_residual == 0 && fa.max_residual == 0;
    std::printf("%-56s | %-14s %-14s | %7llu %7llu | %5llu %5llu %5llu %5llu | %.0f, %.0f%s\n", al.name.c_str(),
                linear(fm).c_str(), linear(fa).c_str(), (unsigned long long)six.mul,
                (unsigned long long)six.additive(), (unsigned long long)six.div, (unsigned long long)six.sqrt,
                (unsigned long long)six.trig, (unsigned long long)six.invtrig, fm.max_residual, fa.max_residual,
                is_linear ? "" : " (not linear in n)");
    if (al.seed_mul_a > 0) {
      char m6[32], a6[32];
      std::snprintf(m6, sizeof m6, "%.0f", al.seed_mul_a * 6 + al.seed_mul_b);
      std::snprintf(a6, sizeof a6, "%.0f", al.seed_add_a * 6 + al.seed_add_b);
      Fit sm{al.seed_mul_a, al.seed_mul_b, 0}, sa{al.seed_add_a, al.seed_add_b, 0};
      std::printf("%-56s | %-14s %-14s | %7s %7s |\n", ("  " + al.seed_label).c_str(), linear(sm).c_str(),
                  linear(sa).c_str(), m6, a6);
    }
    if (js) {
      js << (first ? "" : ",\n") << "    {\"name\": \"" << al.name << "\", \"n\": [1, " << nmax << "], \"mul\": [" << fm.a
         << ", " << fm.b << "], \"add\": [" << fa.a << ", " << fa.b << "], \"six\": {\"mul\": " << six.mul
         << ", \"add\": " << six.additive() << ", \"div\": " << six.div << ", \"sqrt\": " << six.sqrt
         << ", \"trig\": " << six.trig << ", \"invtrig\": " << six.invtrig << "}, \"max_residual\": ["
         << fm.max_residual << ", " << fa.max_residual << "]";
      if (al.seed_mul_a > 0)
        js << ", \"seed\": {\"label\": \"" << al.seed_label << "\", \"mul\": [" << al.seed_mul_a << ", " << al.seed_mul_b
           << "], \"add\": [" << al.seed_add_a << ", " << al.seed_add_b << "]}";
      js << "}";
      first = false;
    }
  }
  // the seed's own 6-DOF arm (Table 8.2, models/seed_elbow_6dof.urdf): DH frames, diagonal inertias
  std::printf("\nThe seed's 6-DOF arm (models/seed_elbow_6dof.urdf, gear drive), beside the seed's 6-DOF columns:\n");
  std::printf("%-56s | %7s %7s | %7s %7s\n", "algorithm", "x", "+", "seed x", "seed +");
  std::vector<std::string> arm_rows;
  try {
    const CompliantModel arm = load_compliant_urdf(FLEXDYN_BENCH_MODELS_DIR "/seed_elbow_6dof.urdf");
    const SmallDeformationModel sm(arm);
    auto small_arm = [&](SmallDeformationProblem problem) {
      SmallDeformationDataTpl<Counted> d(sm);
      VectorX<Counted> x = constant(sm.nx(), 1e-3), xd = constant(sm.nx(), 0.2);
      OpCountScope scope;
      small_deformation_dynamics<Counted>(sm, d, x, xd, constant(6, 0.1), problem);
      return scope.counts();
    };
    const ModelTpl<Counted> aug = arm.augmented.cast<Counted>();
    DataTpl<Counted> da(aug);
    VectorX<Counted> q, v, tau;
    deformed_state(arm, q, v);
    OpCountScope scope;
    compliant_forward_dynamics<Counted>(arm, aug, da, tau, q, v, constant(6, 0.1));
    const OpCounts exact = scope.counts();
    const ModelTpl<Counted> rm = arm.rigid.cast<Counted>();
    DataTpl<Counted> dr(rm);
    OpCountScope rs;
    rnea(rm, dr, constant(6, 0.3), constant(6, 0.3), constant(6, 0.3));
    const OpCounts rig = rs.counts();
    struct ArmRow { const char* name; OpCounts c; int seed_mul, seed_add; };
    for (const ArmRow& r : {ArmRow{"rigid RNEA (Luh-Walker-Paul: 800, 595)", rig, 800, 595},
                            ArmRow{"compliant FD, gear drive, small mode (Table 8.1)", small_arm(SmallDeformationProblem::Forward), 1593, 1342},
                            ArmRow{"compliant ID, gear drive, small mode (Table 7.1)", small_arm(SmallDeformationProblem::Inverse), 1266, 1140},
                            ArmRow{"compliant FD, gear drive, exact mode", exact, 1593, 1342}}) {
      std::printf("%-56s | %7llu %7llu | %7d %7d\n", r.name, (unsigned long long)r.c.mul,
                  (unsigned long long)r.c.additive(), r.seed_mul, r.seed_add);
      char b[256];
      std::snprintf(b, sizeof b, "{\"name\": \"seed arm: %s\", \"mul\": %llu, \"add\": %llu, \"seed\": {\"mul\": %d, \"add\": %d}}",
                    r.name, (unsigned long long)r.c.mul, (unsigned long long)r.c.additive(), r.seed_mul, r.seed_add);
      arm_rows.push_back(b);
    }
  } catch (const std::exception& e) {
    std::printf("(the seed arm could not be loaded: %s)\n", e.what());
  }
  std::printf("compliant closed-link dynamics (Table 9.2) and the 3-DOF closed-link arm: not implemented yet\n");
  if (js) {
    js << "\n  ],\n  \"seed_arm\": [";
    for (std::size_t i = 0; i < arm_rows.size(); ++i) js << (i ? ",\n    " : "\n    ") << arm_rows[i];
    js << "\n  ]\n}\n";
  }
  std::printf("\nRows marked with the seed's label are the published figures. The small mode is the seed's\n"
              "formulation (first-order deformation kinematics, links as free bodies; its tables describe\n"
              "it); the exact mode runs the articulated-body algorithm on the augmented tree (a free flyer\n"
              "per compliant link, finite rotations, exactly conservative).\n");
  return 0;
}
