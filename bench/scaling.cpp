// Scaling on serial chains n = 10 ... 1000 of
//  - compliant forward dynamics (gear drive; exact and small-deformation modes): median time per
//    call versus n and the fitted exponent of t ~ n^p (p = 1 for an O(n) algorithm);
//  - time integration with CVODE (small-deformation mode): wall time per simulated second and per
//    step, for a struck chain (the target: t(1000) / t(100) <= 12) and a chain held under gravity;
//  - the closed-link (free-body) model of the same chains under KLU and the dense solver.
// Benchmarks measure; they never fail.
//   flexdyn_bench_scaling [--json FILE] [--quick]
#include <flexdyn/flexdyn.hpp>

#include <memory>

#include "chains.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

using namespace flexdyn;


int main(int argc, char** argv) {
  std::string json;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) json = argv[++i];
    else if (a == "--quick") quick = true;
    else {
      std::fprintf(stderr, "usage: %s [--json FILE] [--quick]\n", argv[0]);
      return 2;
    }
  }
  const std::vector<int> ns = {10, 20, 50, 100, 200, 500, 1000};
  std::vector<double> t_fd, t_aba, t_small;
  std::printf("compliant forward dynamics (gear drive) on serial chains, median ns per call\n");
  std::printf("%6s %8s %14s %14s %14s %14s %16s\n", "n", "nv_aug", "exact FD", "per joint", "small FD", "per joint",
              "rigid ABA (same n)");
  for (int n : ns) {
    const CompliantModel cm = flexdyn_bench::compliant_serial_chain(n);
    CompliantData cd(cm);
    Data rd(cm.rigid);
    Eigen::VectorXd q = cm.undeformed_configuration(Eigen::VectorXd::Constant(n, 0.3));
    q = integrate(cm.augmented, q, Eigen::VectorXd::Constant(cm.nv(), 1e-3));
    const Eigen::VectorXd v = Eigen::VectorXd::Constant(cm.nv(), 0.1), u = Eigen::VectorXd::Constant(n, 0.2);
    const Eigen::VectorXd qr = Eigen::VectorXd::Constant(n, 0.3), vr = Eigen::VectorXd::Constant(n, 0.1);
    const SmallDeformationModel sm(cm);
    SmallDeformationData sd(sm);
    Eigen::VectorXd x, xd;
    exact_to_small_state(sm, q, v, x, xd);
    auto median_ns = [&](auto&& call) {
      const int calls = std::max(1, (quick ? 20000 : 200000) / n);
      std::vector<double> samples;
      for (int rep = 0; rep < (quick ? 5 : 21); ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int c = 0; c < calls; ++c) call();
        const auto t1 = std::chrono::steady_clock::now();
        samples.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
      }
      std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
      return samples[samples.size() / 2];
    };
    const double fd = median_ns([&] { compliant_forward_dynamics(cm, cd, q, v, u); });
    const double sf = median_ns([&] { small_deformation_forward_dynamics<double>(sm, sd, x, xd, u); });
    const double ab = median_ns([&] { aba(cm.rigid, rd, qr, vr, u); });
    t_fd.push_back(fd);
    t_small.push_back(sf);
    t_aba.push_back(ab);
    std::printf("%6d %8d %14.0f %14.1f %14.0f %14.1f %16.0f\n", n, cm.nv(), fd, fd / n, sf, sf / n, ab);
  }
  // least-squares slope of log t versus log n
  auto exponent = [&](const std::vector<double>& t) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double k = double(ns.size());
    for (std::size_t i = 0; i < ns.size(); ++i) {
      const double x = std::log(double(ns[i])), y = std::log(t[i]);
      sx += x; sy += y; sxx += x * x; sxy += x * y;
    }
    return (k * sxy - sx * sy) / (k * sxx - sx * sx);
  };
  const double p_fd = exponent(t_fd), p_aba = exponent(t_aba), p_small = exponent(t_small);
  std::printf("fitted exponent p of t ~ n^p: exact FD %.3f, small FD %.3f, rigid ABA %.3f; t(1000)/t(100) = %.2f (exact), "
              "%.2f (small)\n", p_fd, p_small, p_aba, t_fd.back() / t_fd[3], t_small.back() / t_small[3]);
  // --- time integration: CVODE (BDF, reduced block-banded Newton solver) on the same chains, held by
  // PD control. Two load cases:
  //   struck:  no gravity; every joint's deformation rates start at the same +-1 mm/s pattern and ring
  //            down. Each joint sees the same local dynamics whatever n, so the step count stays flat
  //            and the time per simulated second measures the integrator's cost growth (the target).
  //   gravity: the undeformed chain released under gravity. The load on the base joints grows with
  //            n (the 1000-joint chain is 300 m long), so the physics, and the step count, change with n.
  const double T = quick ? 0.01 : 0.05;
  struct Scaling {
    std::vector<double> per_sim_s, per_step;
    std::vector<long> steps;
  };
  auto integrate_chains = [&](bool gravity, SimulationOptions::Method method, const char* title) {
    Scaling sc;
    std::string chosen;
    if (method == SimulationOptions::Method::Auto)
      std::printf("\nmethod auto (its choice below; autodiff Jacobian, reduced block-banded Newton solver), rtol 1e-6, "
                  "atol 1e-10, %g s,\n", T);
    else
      std::printf("\nCVODE (BDF, autodiff Jacobian, reduced block-banded Newton solver, rtol 1e-6, atol 1e-10), %g s,\n", T);
    std::printf("%s: wall time per simulated second and per step (fastest of repeated runs)\n", title);
    std::printf("%6s %10s %16s %14s %8s %6s\n", "n", "state", "s per sim. s", "us per step", "steps", "runs");
    for (int n : ns) {
      SmallDeformationModel sm(flexdyn_bench::compliant_serial_chain(n));
      if (!gravity) sm.base_acceleration.setZero();
      const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(n, 0.3);
      auto hold = std::make_shared<PointToPointTrajectory>(q0, q0, 1.0, AccelerationProfile::BangBang);
      PDController pd(sm, hold, gravity);
      pd.kp.setConstant(50.0);
      pd.kv.setConstant(2.0);
      pd.km.setConstant(1.0);
      SimulationOptions opt;
      opt.method = method;
      opt.rtol = 1e-6;
      opt.atol = 1e-10;
      const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(11, 0.0, T);
      Eigen::VectorXd xd0 = Eigen::VectorXd::Zero(sm.nx());
      if (!gravity)
        for (int i = 0; i < n; ++i)
          for (int c = 1; c < 7; ++c) xd0[7 * i + c] = 1e-3 * ((7 * i + c) % 5 - 2);
      // the fastest of repeated identical runs (at least 3, and at least ~1 s of runs in all): the
      // others only add the shared machine's noise
      SimulationResult r;
      double wall = 1e300, total = 0;
      int run = 0;
      for (; run < (quick ? 1 : 15) && (run < (quick ? 1 : 3) || total < 1.0); ++run) {
        r = simulate(sm, sm.undeformed_state(q0), xd0, t, &pd, opt);
        wall = std::min(wall, r.stats.wall_time);
        total += r.stats.wall_time;
      }
      sc.per_sim_s.push_back(wall / T);
      sc.per_step.push_back(1e6 * wall / std::max(1L, r.stats.steps));
      sc.steps.push_back(r.stats.steps);
      std::printf("%6d %10d %16.3f %14.1f %8ld %6d%s%s\n", n, 2 * sm.nx(), sc.per_sim_s.back(), sc.per_step.back(),
                  r.stats.steps, run, method == SimulationOptions::Method::Auto ? "  " : "",
                  method == SimulationOptions::Method::Auto ? r.stats.method.c_str() : "");
      std::fflush(stdout);
    }
    std::printf("fitted exponent: wall time per simulated second %.3f, per step %.3f; t(1000)/t(100) = %.2f per "
                "simulated second%s, %.2f per step; steps %ld -> %ld\n",
                exponent(sc.per_sim_s), exponent(sc.per_step), sc.per_sim_s.back() / sc.per_sim_s[3],
                gravity ? "" : method == SimulationOptions::Method::Auto ? " (target <= 11)" : " (target <= 12)",
                sc.per_step.back() / sc.per_step[3], sc.steps[3], sc.steps.back());
    return sc;
  };
  const Scaling struck = integrate_chains(false, SimulationOptions::Method::CvodeBdf,
                                          "no gravity, the held chain struck (deformation rates +-1 mm/s)");
  const Scaling held = integrate_chains(true, SimulationOptions::Method::CvodeBdf,
                                        "the undeformed chain held under gravity (its load grows with n)");
  const Scaling struck_auto = integrate_chains(false, SimulationOptions::Method::Auto,
                                               "no gravity, the held chain struck (deformation rates +-1 mm/s)");
  // --- the compliant closed-link model (seed ch. 9) of the same chains: KLU with the coloured
  // autodiff Jacobian against the dense solver
  const std::vector<int> ls = quick ? std::vector<int>{5, 10, 20} : std::vector<int>{5, 10, 20, 50, 100, 200};
  const double Tc = quick ? 0.005 : 0.02;
  std::vector<double> t_klu, t_dense;
  std::printf("\nCompliant closed-link model of the chains (links as free bodies, seed ch. 9), CVODE rtol 1e-6, %g s held\n"
              "by PD control: wall time per simulated second with KLU (sparse, coloured autodiff Jacobian) and with\n"
              "the dense solver (up to 50 links)\n", Tc);
  std::printf("%6s %10s %14s %14s %8s %8s\n", "links", "state", "KLU s/sim s", "dense s/sim s", "steps", "jac.evals");
  for (int L : ls) {
    const ClosedLinkModel cl = flexdyn_bench::closed_link_chain(L);
    const RigidLoopModel rl(cl);
    RigidLoopData ld(rl);
    const Eigen::VectorXd q0 = Eigen::VectorXd::Constant(rl.nv(), 0.3);
    const ClosedLinkState x0 = undeformed_closed_link_state(rl, ld, q0, Eigen::VectorXd::Zero(rl.nv()));
    auto hold = std::make_shared<PointToPointTrajectory>(q0, q0, 1.0, AccelerationProfile::BangBang);
    PDController pd(cl, hold);
    SimulationOptions opt;
    opt.method = SimulationOptions::Method::CvodeBdf;
    opt.rtol = 1e-6;
    opt.atol = 1e-10;
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(3, 0.0, Tc);
    const SimulationResult rk = simulate(cl, x0, t, &pd, opt);
    t_klu.push_back(rk.stats.wall_time / Tc);
    double dense = std::nan("");
    if (L <= 50) {
      SimulationOptions od = opt;
      od.linear_solver = SimulationOptions::LinearSolver::Dense;
      dense = simulate(cl, x0, t, &pd, od).stats.wall_time / Tc;
    }
    t_dense.push_back(dense);
    std::printf("%6d %10d %14.3f %14.3f %8ld %8ld\n", L, cl.nq() + cl.nv(), t_klu.back(), dense, rk.stats.steps,
                rk.stats.jacobian_evals);
    std::fflush(stdout);
  }
  std::printf("KLU: t(%d)/t(%d) = %.2f for %gx the links\n", ls.back(), ls[1], t_klu.back() / t_klu[1],
              double(ls.back()) / ls[1]);
  if (!json.empty()) {
    std::ofstream js(json);
    js << "{\"n\": [";
    for (std::size_t i = 0; i < ns.size(); ++i) js << (i ? ", " : "") << ns[i];
    js << "], \"compliant_fd_ns\": [";
    for (std::size_t i = 0; i < ns.size(); ++i) js << (i ? ", " : "") << t_fd[i];
    js << "], \"small_fd_ns\": [";
    for (std::size_t i = 0; i < ns.size(); ++i) js << (i ? ", " : "") << t_small[i];
    js << "], \"rigid_aba_ns\": [";
    for (std::size_t i = 0; i < ns.size(); ++i) js << (i ? ", " : "") << t_aba[i];
    for (const auto& [key, sc] : {std::pair<const char*, const Scaling&>{"simulation", struck},
                                  std::pair<const char*, const Scaling&>{"simulation_gravity", held},
                                  std::pair<const char*, const Scaling&>{"simulation_auto", struck_auto}}) {
      js << "], \"" << key << "_s_per_simulated_s\": [";
      for (std::size_t i = 0; i < ns.size(); ++i) js << (i ? ", " : "") << sc.per_sim_s[i];
      js << "], \"" << key << "_us_per_step\": [";
      for (std::size_t i = 0; i < ns.size(); ++i) js << (i ? ", " : "") << sc.per_step[i];
      js << "], \"" << key << "_steps\": [";
      for (std::size_t i = 0; i < ns.size(); ++i) js << (i ? ", " : "") << sc.steps[i];
    }
    js << "], \"closed_link_links\": [";
    for (std::size_t i = 0; i < ls.size(); ++i) js << (i ? ", " : "") << ls[i];
    js << "], \"closed_link_klu_s_per_simulated_s\": [";
    for (std::size_t i = 0; i < ls.size(); ++i) js << (i ? ", " : "") << t_klu[i];
    js << "], \"closed_link_dense_s_per_simulated_s\": [";
    for (std::size_t i = 0; i < ls.size(); ++i) js << (i ? ", " : "") << (std::isnan(t_dense[i]) ? -1.0 : t_dense[i]);
    js << "], \"exponent_compliant_fd\": " << p_fd << ", \"exponent_small_fd\": " << p_small << ", \"exponent_rigid_aba\": " << p_aba << "}\n";
  }
  return 0;
}
