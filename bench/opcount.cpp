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


/// A closed-link graph for the Table 9.1 fit: links along x (0.3 m), joints about z or y.
struct GraphSpec {
  std::string name;
  int links;
  std::vector<std::pair<int, int>> joints;  // (ir, it)
  std::vector<bool> active;
};

ClosedLinkModel make_graph(const GraphSpec& g) {
  ClosedLinkModel m;
  m.name = g.name;
  for (int i = 1; i <= g.links; ++i)
    m.add_link("l" + std::to_string(i), 1.0 + 0.1 * i, Eigen::Vector3d(0.15, 0, 0), Eigen::Vector3d(0.01, 0.02, 0.025).asDiagonal().toDenseMatrix());
  CompliantJointParams p = CompliantJointParams::isotropic(1e7, 1e3, 1e5, 1e2);
  p.rotor_inertia = 0.01 * Eigen::Matrix3d::Identity();
  p.gear_ratio = 50;
  for (std::size_t j = 0; j < g.joints.size(); ++j) {
    CompliantJointParams pj = p;
    pj.drive = g.active[j] ? DriveType::Gear : DriveType::Passive;
    const SE3 at_end(Eigen::Matrix3d::Identity(), Eigen::Vector3d(g.joints[j].first == 0 ? 0.0 : 0.3, 0, 0));
    m.add_joint("j" + std::to_string(j + 1), g.joints[j].first, g.joints[j].second, at_end, SE3(), pj,
                Eigen::Vector3d::Unit(j % 2 ? 1 : 2));
  }
  return m;
}

/// Operations of one closed_link_dynamics call at a generic deformed state.
OpCounts closed_link_count(const ClosedLinkModel& m) {
  ClosedLinkStateTpl<Counted> x(m);
  for (int i = 1; i <= m.nlinks(); ++i) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2 + 0.01 * i, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    x.R[i] = R.cast<Counted>();
    x.r[i] = Eigen::Vector3d(0.3 * i, 0.01, 0.02 * i).cast<Counted>();
    x.v[i] = Eigen::Vector3d(0.1, 0.2, 0.3).cast<Counted>();
    x.w[i] = Eigen::Vector3d(0.3, 0.2, 0.1).cast<Counted>();
  }
  for (int k = 0; k < m.nrotors; ++k) {
    x.theta[k] = Counted(0.3 + k);
    x.theta_dot[k] = Counted(0.2);
  }
  ClosedLinkDataTpl<Counted> d(m);
  const VectorX<Counted> u = constant(m.ninputs, 0.1);
  OpCountScope scope;
  closed_link_dynamics<Counted>(m, d, x, u);
  return scope.counts();
}

struct GraphSize {
  int L = 0, JA = 0, JP = 0, JL = 0;  // links, active and passive joints, sum of joints per link
};

GraphSize graph_size(const ClosedLinkModel& m) {
  GraphSize s;
  s.L = m.nlinks();
  for (const auto& j : m.joints) {
    (j.active() ? s.JA : s.JP) += 1;
    s.JL += (j.ir != 0) + (j.it != 0);
  }
  return s;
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
  // --- compliant closed-link dynamics (seed ch. 9): C = C_L L + C_A J_A + C_P J_P + C_J sum J_L ----------
  std::vector<GraphSpec> specs;
  for (int n = 1; n <= 6; ++n) {
    GraphSpec chain{"chain", n, {}, {}}, passive{"passive chain", n, {}, {}}, star{"star", n, {}, {}};
    for (int i = 1; i <= n; ++i) {
      chain.joints.push_back({i - 1, i});
      chain.active.push_back(true);
      passive.joints.push_back({i - 1, i});
      passive.active.push_back(i == 1);
      star.joints.push_back({0, i});
      star.active.push_back(i % 2 == 1);
    }
    specs.push_back(chain);
    specs.push_back(passive);
    specs.push_back(star);
  }
  specs.push_back({"four-bar", 3, {{0, 1}, {1, 2}, {0, 3}, {3, 2}}, {true, false, false, false}});
  specs.push_back({"five-bar", 4, {{0, 1}, {1, 2}, {0, 3}, {3, 4}, {4, 2}}, {true, false, true, false, false}});
  std::vector<GraphSize> sizes;
  std::vector<OpCounts> counts;
  for (const GraphSpec& g : specs) {
    const ClosedLinkModel m = make_graph(g);
    sizes.push_back(graph_size(m));
    counts.push_back(closed_link_count(m));
  }
  Eigen::MatrixXd A(static_cast<Eigen::Index>(specs.size()), 4);
  for (std::size_t k = 0; k < sizes.size(); ++k)
    A.row(static_cast<Eigen::Index>(k)) << sizes[k].L, sizes[k].JA, sizes[k].JP, sizes[k].JL;
  struct Kind { const char* name; std::function<double(const OpCounts&)> get; double seed[4]; };
  const std::vector<Kind> kinds = {
      {"+", [](const OpCounts& c) { return double(c.additive()); }, {45, 133, 108, 36}},
      {"x", [](const OpCounts& c) { return double(c.mul); }, {78, 188, 151, 33}},
      {"/", [](const OpCounts& c) { return double(c.div); }, {0, 0, 0, 0}},
      {"sin, cos", [](const OpCounts& c) { return double(c.trig); }, {0, 4, 2, 0}},
      {"sqrt", [](const OpCounts& c) { return double(c.sqrt); }, {0, 2, 2, 0}},
      {"inverse trig", [](const OpCounts& c) { return double(c.invtrig); }, {1, 0, 0, 0}}};
  std::printf("\nCompliant closed-link dynamics (seed ch. 9), C = C_L L + C_A J_A + C_P J_P + C_J sum J_L, least-squares\n"
              "fit over %zu graphs (chains, passive chains, stars, a four-bar, a five-bar), beside Table 9.1:\n",
              specs.size());
  std::printf("%-13s | %6s %6s %6s %6s | %9s | %-22s\n", "operation", "C_L", "C_A", "C_P", "C_J", "max resid",
              "seed (C_L C_A C_P C_J)");
  std::vector<std::string> fit_rows;
  for (const Kind& k : kinds) {
    Eigen::VectorXd y(static_cast<Eigen::Index>(specs.size()));
    for (std::size_t i = 0; i < counts.size(); ++i) y[static_cast<Eigen::Index>(i)] = k.get(counts[i]);
    const Eigen::Vector4d c = A.colPivHouseholderQr().solve(y);
    const double resid = (A * c - y).cwiseAbs().maxCoeff();
    std::printf("%-13s | %6.1f %6.1f %6.1f %6.1f | %9.2f | %4.0f %4.0f %4.0f %4.0f\n", k.name, c[0], c[1], c[2], c[3], resid,
                k.seed[0], k.seed[1], k.seed[2], k.seed[3]);
    char b[320];
    std::snprintf(b, sizeof b, "{\"op\": \"%s\", \"C\": [%.2f, %.2f, %.2f, %.2f], \"max_residual\": %.3f, \"seed\": [%g, %g, %g, %g]}",
                  k.name, c[0], c[1], c[2], c[3], resid, k.seed[0], k.seed[1], k.seed[2], k.seed[3]);
    fit_rows.push_back(b);
  }
  // Table 9.2: whole counts of the seed's two arms
  std::printf("\nTable 9.2 beside flexdyn's counts of the same arms as closed-link graphs:\n");
  std::printf("%-40s | %7s %7s %5s %5s %7s | %7s %7s %5s %5s %7s\n", "arm", "+", "x", "sin", "sqrt", "inv.trig",
              "seed +", "seed x", "sin", "sqrt", "inv.trig");
  struct SeedArm { const char* file; const char* label; int add, mul, sin, sqrt, inv; };
  std::vector<std::string> table92;
  for (const SeedArm& a : {SeedArm{"seed_elbow_6dof.urdf", "6-DOF open arm (Table 8.2)", 1464, 1959, 24, 12, 6},
                           SeedArm{"seed_closed_link_3dof.urdf", "3-DOF closed-link arm (Table 9.4)", 1131, 1770, 18, 12, 5}}) {
    try {
      const ClosedLinkModel m = load_closed_link_urdf(std::string(FLEXDYN_BENCH_MODELS_DIR "/") + a.file);
      const OpCounts c = closed_link_count(m);
      const GraphSize g = graph_size(m);
      std::printf("%-40s | %7llu %7llu %5llu %5llu %7llu | %7d %7d %5d %5d %7d\n", a.label, (unsigned long long)c.additive(),
                  (unsigned long long)c.mul, (unsigned long long)c.trig, (unsigned long long)c.sqrt,
                  (unsigned long long)c.invtrig, a.add, a.mul, a.sin, a.sqrt, a.inv);
      std::printf("%-40s   (L = %d, J_A = %d, J_P = %d, sum J_L = %d; also %llu divisions)\n", "", g.L, g.JA, g.JP, g.JL,
                  (unsigned long long)c.div);
      char b[400];
      std::snprintf(b, sizeof b, "{\"name\": \"%s\", \"add\": %llu, \"mul\": %llu, \"div\": %llu, \"trig\": %llu, \"sqrt\": %llu, "
                    "\"invtrig\": %llu, \"L\": %d, \"JA\": %d, \"JP\": %d, \"JL\": %d, \"seed\": {\"add\": %d, \"mul\": %d, "
                    "\"sin\": %d, \"sqrt\": %d, \"invtrig\": %d}}",
                    a.label, (unsigned long long)c.additive(), (unsigned long long)c.mul, (unsigned long long)c.div,
                    (unsigned long long)c.trig, (unsigned long long)c.sqrt, (unsigned long long)c.invtrig, g.L, g.JA, g.JP,
                    g.JL, a.add, a.mul, a.sin, a.sqrt, a.inv);
      table92.push_back(b);
    } catch (const std::exception& e) {
      std::printf("(%s could not be loaded: %s)\n", a.file, e.what());
    }
  }
  if (js) {
    js << "\n  ],\n  \"seed_arm\": [";
    for (std::size_t i = 0; i < arm_rows.size(); ++i) js << (i ? ",\n    " : "\n    ") << arm_rows[i];
    js << "\n  ],\n  \"closed_link_fit\": [";
    for (std::size_t i = 0; i < fit_rows.size(); ++i) js << (i ? ",\n    " : "\n    ") << fit_rows[i];
    js << "\n  ],\n  \"closed_link_arms\": [";
    for (std::size_t i = 0; i < table92.size(); ++i) js << (i ? ",\n    " : "\n    ") << table92[i];
    js << "\n  ]\n}\n";
  }
  std::printf("\nRows marked with the seed's label are the published figures. The small mode is the seed's\n"
              "formulation (first-order deformation kinematics, links as free bodies; its tables describe\n"
              "it); the exact mode runs the articulated-body algorithm on the augmented tree (a free flyer\n"
              "per compliant link, finite rotations, exactly conservative).\n");
  return 0;
}
