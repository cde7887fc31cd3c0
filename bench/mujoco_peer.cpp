// MuJoCo as a peer in the work-precision study (issue 15): times MuJoCo's own integrators on the
// seed arm as MJCF (written by flexdyn.experiments._mujoco_model.compliant_arm_mjcf), under the same
// ch. 8 motion as flexdyn's runs (PD control with gravity compensation and velocity feed-forward,
// every joint +DQ rad in T_MOVE s on the 2nd-degree curve), evaluated at every integrator stage
// (mjcb_control) as flexdyn evaluates it at every right-hand side.
//
//   flexdyn_bench_mujoco --mjcf ARM.xml --urdf ARM.urdf --q0 a,b,c,... [--dq 0.5] [--tmove 1]
//                        [--T 1] [--json FILE] [--quick]
//
// The MJCF must have a keyframe "start" (the initial state), a site "tool", rotor hinges
// "theta_<joint>" and motors "u_<joint>" named after the URDF's joints. Every run starts from the
// keyframe; its error is the largest distance of the tool from that of MuJoCo's own converged
// reference (RK4 at 0.01 ms) at the outputs (every 1 ms, or every step above 1 ms). Wall times
// cover mj_step and the output kinematics only, best of 3 (once above 0.5 s). The trajectory and the
// gravity torques of the desired pose are flexdyn's (the same PDController law, cached per time).
// Benchmarks measure; they never fail.
#include <flexdyn/flexdyn.hpp>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace flexdyn;

namespace {

/// The PD law of flexdyn's PDController (gravity compensation, velocity feed-forward) on MuJoCo's
/// rotor hinges: u = k_m (k_p N (q_d - theta/N) + k_v N (qd_d - theta_dot/N)) + g(q_d)/N.
struct PdLaw {
  const CompliantModel* cm = nullptr;
  std::unique_ptr<PointToPointTrajectory> desired;
  std::unique_ptr<Data> rigid_data;
  std::vector<int> qadr, dadr, actuator;  // per rigid joint (index k = joint k+1)
  double cached_t = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd qd, qd_dot, qd_ddot, gravity;
  long evaluations = 0;

  void update(double t) {
    if (t == cached_t) return;
    desired->evaluate(t, qd, qd_dot, qd_ddot);
    gravity = generalized_gravity(cm->rigid, *rigid_data, qd);
    cached_t = t;
  }
  void apply(const mjModel*, mjData* d) {
    update(d->time);
    ++evaluations;
    for (std::size_t k = 0; k < actuator.size(); ++k) {
      const CompliantJointParams& p = cm->params[k + 1];
      const double N = p.gear_ratio, theta = d->qpos[qadr[k]], theta_dot = d->qvel[dadr[k]];
      d->ctrl[actuator[k]] = p.motor_constant * (p.kp * N * (qd[static_cast<Eigen::Index>(k)] - theta / N) +
                                                 p.kv * N * (qd_dot[static_cast<Eigen::Index>(k)] - theta_dot / N)) +
                             gravity[static_cast<Eigen::Index>(k)] / N;
    }
  }
};

PdLaw* g_law = nullptr;
void control_callback(const mjModel* m, mjData* d) { g_law->apply(m, d); }

struct Run {
  std::string integrator;
  double step = 0, wall = 0, error = 0;
  long steps = 0, control_evals = 0;
  bool finite = true;
  std::vector<double> tool;  // 3 per output
  std::vector<double> times;
};

int integrator_id(const std::string& s) {
  if (s == "euler") return mjINT_EULER;
  if (s == "rk4") return mjINT_RK4;
  if (s == "implicit") return mjINT_IMPLICIT;
  if (s == "implicitfast") return mjINT_IMPLICITFAST;
  throw ArgumentError("flexdyn_bench_mujoco: unknown integrator '" + s + "'");
}

/// One run of T seconds at step h; outputs every max(h, 1 ms) (h must divide 1 ms, or be a multiple
/// of the reference step above it).
Run simulate_mujoco(mjModel* m, mjData* d, int key, const std::string& integrator, double h, double T,
                    bool keep_tool, int repeats) {
  Run r;
  r.integrator = integrator;
  r.step = h;
  m->opt.integrator = integrator_id(integrator);
  m->opt.timestep = h;
  const long per_output = std::max(1L, std::lround(1e-3 / h));
  const long n_out = std::lround(T / (h * static_cast<double>(per_output)));
  const int site = mj_name2id(m, mjOBJ_SITE, "tool");
  double best = 1e300;
  for (int rep = 0; rep < repeats; ++rep) {
    mj_resetDataKeyframe(m, d, key);
    g_law->cached_t = std::numeric_limits<double>::quiet_NaN();
    g_law->evaluations = 0;
    std::vector<double> tool;
    tool.reserve(static_cast<std::size_t>(3 * (n_out + 1)));
    std::vector<double> times;
    mj_kinematics(m, d);
    for (int c = 0; c < 3; ++c) tool.push_back(d->site_xpos[3 * site + c]);
    times.push_back(0.0);
    const auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < n_out; ++k) {
      for (long s = 0; s < per_output; ++s) mj_step(m, d);
      mj_kinematics(m, d);
      for (int c = 0; c < 3; ++c) tool.push_back(d->site_xpos[3 * site + c]);
      times.push_back(d->time);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, wall);
    r.steps = n_out * per_output;
    r.control_evals = g_law->evaluations;
    r.finite = std::all_of(tool.begin(), tool.end(), [](double x) { return std::isfinite(x) && std::abs(x) < 1e3; });
    r.tool = std::move(tool);
    r.times = std::move(times);
    if (wall > 0.5 || !r.finite) break;
  }
  r.wall = best;
  if (!keep_tool) r.tool.shrink_to_fit();
  return r;
}

/// Largest distance of run's tool from the reference's at the run's output times.
double tool_error(const Run& run, const Run& ref) {
  double err = 0;
  for (std::size_t k = 0; k < run.times.size(); ++k) {
    const auto j = static_cast<std::size_t>(std::lround(run.times[k] / ref.step));
    const std::size_t kr = std::min(j / static_cast<std::size_t>(std::lround(1e-3 / ref.step)), ref.times.size() - 1);
    if (std::abs(ref.times[kr] - run.times[k]) > 1e-9) continue;  // not an output time of the reference
    double e2 = 0;
    for (int c = 0; c < 3; ++c) e2 += std::pow(run.tool[3 * k + c] - ref.tool[3 * kr + c], 2);
    err = std::max(err, std::sqrt(e2));
  }
  return err;
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stod(item));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string mjcf, urdf, json;
  std::vector<double> q0;
  double dq = 0.5, tmove = 1.0, T = 1.0;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) { std::fprintf(stderr, "flexdyn_bench_mujoco: %s needs a value\n", a.c_str()); std::exit(2); }
      return argv[++i];
    };
    if (a == "--mjcf") mjcf = next();
    else if (a == "--urdf") urdf = next();
    else if (a == "--json") json = next();
    else if (a == "--q0") q0 = parse_list(next());
    else if (a == "--dq") dq = std::stod(next());
    else if (a == "--tmove") tmove = std::stod(next());
    else if (a == "--T") T = std::stod(next());
    else if (a == "--quick") quick = true;
    else { std::fprintf(stderr, "flexdyn_bench_mujoco: unknown argument '%s'\n", a.c_str()); return 2; }
  }
  if (mjcf.empty() || urdf.empty()) {
    std::fprintf(stderr, "usage: flexdyn_bench_mujoco --mjcf ARM.xml --urdf ARM.urdf --q0 a,b,... [--dq 0.5] "
                         "[--tmove 1] [--T 1] [--json FILE] [--quick]\n");
    return 2;
  }
  char err[1000] = "";
  mjModel* m = mj_loadXML(mjcf.c_str(), nullptr, err, sizeof err);
  if (!m) { std::fprintf(stderr, "flexdyn_bench_mujoco: %s: %s\n", mjcf.c_str(), err); return 1; }
  mjData* d = mj_makeData(m);
  const int key = mj_name2id(m, mjOBJ_KEY, "start");
  if (key < 0 || mj_name2id(m, mjOBJ_SITE, "tool") < 0) {
    std::fprintf(stderr, "flexdyn_bench_mujoco: %s has no keyframe 'start' or no site 'tool'\n", mjcf.c_str());
    return 1;
  }
  try {
    const CompliantModel cm = load_compliant_urdf(urdf);
    const int n = cm.rigid.njoints - 1;
    if (static_cast<int>(q0.size()) != n)
      throw ArgumentError("flexdyn_bench_mujoco: --q0 has " + std::to_string(q0.size()) + " angles, the arm has " +
                          std::to_string(n) + " joints");
    PdLaw law;
    law.cm = &cm;
    const Eigen::VectorXd Q0 = Eigen::Map<const Eigen::VectorXd>(q0.data(), n);
    law.desired = std::make_unique<PointToPointTrajectory>(Q0, (Q0.array() + dq).matrix(), tmove,
                                                           AccelerationProfile::SecondDegree);
    law.rigid_data = std::make_unique<Data>(cm.rigid);
    for (int k = 1; k <= n; ++k) {
      const std::string& name = cm.rigid.names[static_cast<std::size_t>(k)];
      const int jt = mj_name2id(m, mjOBJ_JOINT, ("theta_" + name).c_str());
      const int act = mj_name2id(m, mjOBJ_ACTUATOR, ("u_" + name).c_str());
      if (jt < 0 || act < 0)
        throw ArgumentError("flexdyn_bench_mujoco: " + mjcf + " has no rotor hinge theta_" + name + " or motor u_" + name);
      law.qadr.push_back(m->jnt_qposadr[jt]);
      law.dadr.push_back(m->jnt_dofadr[jt]);
      law.actuator.push_back(act);
    }
    g_law = &law;
    mjcb_control = control_callback;

    const double h_ref = 1e-5;
    std::fprintf(stderr, "[mujoco] reference: RK4 at %g ms ...\n", 1e3 * h_ref);
    const Run ref = simulate_mujoco(m, d, key, "rk4", h_ref, T, true, 1);
    const Run ref2 = simulate_mujoco(m, d, key, "rk4", 2 * h_ref, T, true, 1);
    const double ref_check = tool_error(ref2, ref);

    std::vector<std::pair<std::string, std::vector<double>>> plan = {
        {"rk4", {1.5e-3, 1.45e-3, 1.4e-3, 1.2e-3, 1e-3, 5e-4, 2.5e-4, 1e-4}},
        {"implicitfast", {1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5}},
        {"implicit", {1e-3, 1e-4, 1e-5}},
        {"euler", {1e-3, 1e-4, 1e-5}},
    };
    if (quick) plan = {{"rk4", {1e-3, 5e-4}}, {"implicitfast", {1e-3, 1e-4}}};
    std::vector<Run> runs;
    for (const auto& [integ, steps] : plan)
      for (double h : steps) {
        std::fprintf(stderr, "[mujoco] %s %g ms\n", integ.c_str(), 1e3 * h);
        Run r = simulate_mujoco(m, d, key, integ, h, T, true, 3);
        r.error = r.finite ? tool_error(r, ref) : std::numeric_limits<double>::infinity();
        r.tool.clear();
        r.times.clear();
        runs.push_back(std::move(r));
      }

    std::printf("MuJoCo %s on %s (nq %ld, nv %ld), %g s, tool error against RK4 at %g ms (its own check against RK4 "
                "at %g ms: %.2e m)\n",
                mj_versionString(), mjcf.c_str(), static_cast<long>(m->nq), static_cast<long>(m->nv), T, 1e3 * h_ref, 2e3 * h_ref, ref_check);
    std::printf("%-14s %9s %12s %12s %10s\n", "integrator", "step ms", "wall ms", "error m", "steps");
    for (const Run& r : runs)
      std::printf("%-14s %9.4g %12.3f %12.3g %10ld\n", r.integrator.c_str(), 1e3 * r.step, 1e3 * r.wall, r.error,
                  r.steps);
    if (!json.empty()) {
      std::ofstream f(json);
      f.precision(17);
      f << "{\n  \"mujoco_version\": \"" << mj_versionString() << "\",\n  \"nq\": " << m->nq << ", \"nv\": " << m->nv
        << ",\n  \"T\": " << T << ", \"reference_step_s\": " << h_ref << ", \"reference_check_m\": " << ref_check
        << ",\n  \"runs\": [\n";
      for (std::size_t k = 0; k < runs.size(); ++k) {
        const Run& r = runs[k];
        f << "    {\"integrator\": \"" << r.integrator << "\", \"step_s\": " << r.step << ", \"wall_time_s\": " << r.wall
          << ", \"error_m\": " << (r.finite ? r.error : 1e300) << ", \"steps\": " << r.steps
          << ", \"control_evals\": " << r.control_evals << ", \"finite\": " << (r.finite ? "true" : "false") << "}"
          << (k + 1 < runs.size() ? ",\n" : "\n");
      }
      f << "  ],\n  \"reference_times\": [";
      for (std::size_t k = 0; k < ref.times.size(); ++k) f << (k ? ", " : "") << ref.times[k];
      f << "],\n  \"reference_tool\": [";
      for (std::size_t k = 0; k < ref.times.size(); ++k)
        f << (k ? ", " : "") << "[" << ref.tool[3 * k] << ", " << ref.tool[3 * k + 1] << ", " << ref.tool[3 * k + 2] << "]";
      f << "]\n}\n";
    }
  } catch (const flexdyn::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    mj_deleteData(d);
    mj_deleteModel(m);
    return 1;
  }
  mjcb_control = nullptr;
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
