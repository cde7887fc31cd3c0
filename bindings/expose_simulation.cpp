// Python bindings of the simulation layer (simulation/): one options class, one result class, the
// trajectories, the controllers of every model, and simulate() for every model.
#include "convert.hpp"
#include "expose.hpp"
#include "progress_hook.hpp"

namespace flexdyn_py {

using namespace flexdyn;

namespace {

/// SimulationOptions with the keyword overrides applied (through the bound class's properties).
SimulationOptions options_from(const py::object& options, const py::kwargs& overrides, const char* fn) {
  py::object o = options.is_none() ? py::cast(SimulationOptions()) : py::cast(options.cast<SimulationOptions>());
  for (const auto& kv : overrides) {
    const std::string key = kv.first.cast<std::string>();
    if (key == "progress" && std::string(fn) == "simulate") continue;  // not an option: progress_hook.hpp
    if (!py::hasattr(py::type::of(o), key.c_str()) || key.rfind("_", 0) == 0)
      throw ArgumentError(std::string(fn) + ": unknown option '" + key + "' (see flexdyn.SimulationOptions)");
    o.attr(key.c_str()) = kv.second;
  }
  return o.cast<SimulationOptions>();
}

/// The controller of a simulation: None (u = 0), a flexdyn controller, a callable f(t, q, v) -> u
/// (the model's own state), or constant inputs (an array of size nu).
struct ControllerArg {
  std::shared_ptr<Controller> owned;
  Controller* ptr = nullptr;
  bool python = false;  ///< calls back into Python: keep the GIL
  ControllerArg(const py::object& c, int nu, const char* fn) {
    const std::string name(fn);
    if (c.is_none()) return;
    if (py::isinstance<Controller>(c)) {
      owned = c.cast<std::shared_ptr<Controller>>();
    } else if (PyCallable_Check(c.ptr())) {
      python = true;
      owned = std::make_shared<CallbackController>([c, nu, name](double t, const VectorXd& q, const VectorXd& v, VectorXd& u) {
        const py::object r = c(t, to_array(q), to_array(v));
        u = sized_vector(r, "u returned by the controller", nu, name);
      });
    } else {
      const VectorXd u_const = sized_vector(c, "controller (constant inputs)", nu, name);
      owned = std::make_shared<CallbackController>(
          [u_const](double, const VectorXd&, const VectorXd&, VectorXd& u) { u = u_const; });
    }
    ptr = owned.get();
  }
};

template <typename T>
struct Tag {
  using type = T;
};

/// Runs a simulation, without the GIL unless the controller is Python code; Ctrl-C seen by the
/// progress display (progress_hook.hpp) is KeyboardInterrupt.
template <typename Run>
SimulationResult run(const ControllerArg& c, Run&& run) {
  try {
    if (c.python) return run();
    py::gil_scoped_release release;
    return run();
  } catch (const ProgressHook::Interrupted&) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
}

template <typename E>
void enum_property(py::class_<SimulationOptions>& cls, const char* name, E SimulationOptions::*member,
                   E (*from)(const std::string&), const char* (*to)(E), const char* doc) {
  cls.def_property(name, [member, to](const SimulationOptions& o) { return std::string(to(o.*member)); },
                   [member, from](SimulationOptions& o, const std::string& s) { o.*member = from(s); }, doc);
}

}  // namespace

void expose_simulation(py::module_& m) {
  // ---- options: the C++ struct's defaults, the one place they are written -----------------
  py::class_<SimulationOptions> opts(m, "SimulationOptions",
      "Options of simulate() for every model; SimulationOptions(**kw) sets any of them, and simulate(..., **kw) "
      "overrides them for one call. Defaults: flexdyn/simulation/options.hpp.");
  opts.def(py::init([](const py::kwargs& kw) { return options_from(py::none(), kw, "SimulationOptions"); }),
           "SimulationOptions(method='auto', rtol=1e-8, ...): any option by keyword.");
  enum_property(opts, "method", &SimulationOptions::method, &simulation_method_from_string,
                static_cast<const char* (*)(SimulationOptions::Method)>(&to_string),
                "'auto' (chosen from the model's spectrum: stats.method says which), 'cvode' (BDF, adaptive), "
                "'erk' (ARKODE explicit RK, adaptive), 'dirk' (ARKODE diagonally implicit RK, adaptive), 'ida' "
                "(BDF on the residual form), 'rk4', 'newmark' or 'generalized_alpha' (fixed `step`)");
  enum_property(opts, "jacobian", &SimulationOptions::jacobian, &simulation_jacobian_from_string,
                static_cast<const char* (*)(SimulationOptions::Jacobian)>(&to_string),
                "'autodiff' (exact, compressed sweeps) or 'finite_difference' (the solver's)");
  enum_property(opts, "linear_solver", &SimulationOptions::linear_solver, &simulation_linear_solver_from_string,
                static_cast<const char* (*)(SimulationOptions::LinearSolver)>(&to_string),
                "'reduced_band' (block LU of the rates' system), 'band', 'dense' or 'sparse' (KLU)");
  enum_property(opts, "friction_switch", &SimulationOptions::friction_switch, &friction_switch_from_string,
                static_cast<const char* (*)(SimulationOptions::FrictionSwitch)>(&to_string),
                "drivetrains: 'events' (stick/slip modes, the switches located by root finding) or 'regularised' "
                "(sgn w -> tanh(w / friction_epsilon))");
  opts.def_readwrite("rtol", &SimulationOptions::rtol, "relative tolerance (adaptive methods)")
      .def_readwrite("atol", &SimulationOptions::atol, "absolute tolerance of the positions (m, rad)")
      .def_readwrite("rate_atol", &SimulationOptions::rate_atol, "absolute tolerance of the rates (< 0: atol)")
      .def_readwrite("step", &SimulationOptions::step, "fixed step of rk4 and newmark (s)")
      .def_readwrite("max_step", &SimulationOptions::max_step, "largest adaptive step (0: unlimited)")
      .def_readwrite("max_steps", &SimulationOptions::max_steps, "per output interval (adaptive) or in total (fixed)")
      .def_readwrite("max_order", &SimulationOptions::max_order, "cvode: largest BDF order 1..5 (0: 5)")
      .def_readwrite("stability_limit_detection", &SimulationOptions::stability_limit_detection,
                     "cvode: BDF stability-limit detection")
      .def_property("atol_q", [](const SimulationOptions& o) { return to_array(o.atol_q); },
                    [](SimulationOptions& o, const Array& x) {
                      o.atol_q = as_vector(x.obj, "atol_q", "SimulationOptions.atol_q");
                    }, "per-entry absolute tolerances of q (size nq; empty: atol)")
      .def_property("atol_v", [](const SimulationOptions& o) { return to_array(o.atol_v); },
                    [](SimulationOptions& o, const Array& x) {
                      o.atol_v = as_vector(x.obj, "atol_v", "SimulationOptions.atol_v");
                    }, "per-entry absolute tolerances of v (size nv; empty: rate_atol or atol)")
      .def_readwrite("tool_tolerance", &SimulationOptions::tool_tolerance,
                     "accuracy as a tool-position tolerance (m; 0: off): sets every tolerance from the tool's lever arms")
      .def_readwrite("tool_frame", &SimulationOptions::tool_frame, "the tool's body frame ('': 'tool' or the last link)")
      .def_readwrite("tool_rate_scale", &SimulationOptions::tool_rate_scale,
                     "1/s: rate tolerances = position tolerances x this (with tool_tolerance; 0: 1 / the simulated span)")
      .def_readwrite("table", &SimulationOptions::table,
                     "erk/dirk: ARKODE Butcher table by name, e.g. 'VERNER_8_5_6' ('': the default)")
      .def_readwrite("backlash_events", &SimulationOptions::backlash_events,
                     "record backlash contact and separation (compliant models)")
      .def_readwrite("newmark_beta", &SimulationOptions::newmark_beta)
      .def_readwrite("newmark_gamma", &SimulationOptions::newmark_gamma)
      .def_readwrite("rho_infinity", &SimulationOptions::rho_infinity,
                     "generalized_alpha: spectral radius at infinite frequency, in [0, 1] (1: no dissipation)")
      .def_readwrite("project", &SimulationOptions::project,
                     "rigid loops: project q and v onto the constraints after every step")
      .def_property("baumgarte_alpha", [](const SimulationOptions& o) { return o.loop.baumgarte_alpha; },
                    [](SimulationOptions& o, double a) { o.loop.baumgarte_alpha = a; },
                    "rigid loops: J a = -J_dot v - 2 alpha J v - beta^2 phi")
      .def_property("baumgarte_beta", [](const SimulationOptions& o) { return o.loop.baumgarte_beta; },
                    [](SimulationOptions& o, double b) { o.loop.baumgarte_beta = b; })
      .def_property("loop_tolerance", [](const SimulationOptions& o) { return o.loop.tolerance; },
                    [](SimulationOptions& o, double t) { o.loop.tolerance = t; }, "rigid loops: on max |phi| (m, rad)")
      .def_property("contact_model",
                    [](const SimulationOptions& o) {
                      return std::string(o.contact_model == SimulationOptions::ContactFormulation::Rigid ? "rigid" : "compliant");
                    },
                    [](SimulationOptions& o, const std::string& s) {
                      if (s == "rigid") o.contact_model = SimulationOptions::ContactFormulation::Rigid;
                      else if (s == "compliant") o.contact_model = SimulationOptions::ContactFormulation::Compliant;
                      else throw ArgumentError("contact_model must be 'rigid' or 'compliant', got '" + s + "'");
                    },
                    "contacts: 'rigid' (event-driven, impacts) or 'compliant' (Hunt-Crossley springs, regularised friction)")
      .def_readwrite("contact_rest_speed", &SimulationOptions::contact_rest_speed,
                     "contacts: m/s, slower landings are plastic (ends a bouncing contact's Zeno sequence)")
      .def_readwrite("contact_gap_tolerance", &SimulationOptions::contact_gap_tolerance,
                     "contacts: m, a point this close to its plane touches it")
      .def_readwrite("friction_epsilon", &SimulationOptions::friction_epsilon,
                     "drivetrains: rad/s, the velocity scale of the regularised friction switch, tanh(w / epsilon)")
      .def("__repr__", [](const py::object& self) {
        std::string s = "SimulationOptions(";
        bool first = true;
        for (const char* k : {"method", "rtol", "atol", "rate_atol", "step", "max_step", "max_steps", "jacobian",
                              "linear_solver", "max_order", "table", "tool_tolerance", "backlash_events", "project", "baumgarte_alpha",
                              "baumgarte_beta"}) {
          s += (first ? "" : ", ") + std::string(k) + "=" + py::repr(self.attr(k)).cast<std::string>();
          first = false;
        }
        return s + ")";
      });

  // ---- results ------------------------------------------------------------------------------
  py::class_<SimulationStats>(m, "SimulationStats", "The integrator's counters and its own wall time (s).")
      .def_readonly("steps", &SimulationStats::steps)
      .def_readonly("rhs_evals", &SimulationStats::rhs_evals)
      .def_readonly("jacobian_evals", &SimulationStats::jacobian_evals)
      .def_readonly("linear_setups", &SimulationStats::linear_setups)
      .def_readonly("error_test_failures", &SimulationStats::error_test_failures)
      .def_readonly("nonlinear_iterations", &SimulationStats::nonlinear_iterations)
      .def_readonly("nonlinear_convergence_failures", &SimulationStats::nonlinear_convergence_failures)
      .def_readonly("wall_time", &SimulationStats::wall_time)
      .def_readonly("method", &SimulationStats::method, "the integrator that ran ('auto': the one it chose)")
      .def_readonly("method_reason", &SimulationStats::method_reason, "why 'auto' chose it ('' otherwise)")
      .def_readonly("spectral_radius", &SimulationStats::spectral_radius,
                    "'auto': the estimated spectral radius of df/dy at the start (1/s)")
      .def_readonly("damping_ratio", &SimulationStats::damping_ratio,
                    "'auto': the damping ratio of the dominant mode at the start (0 undamped, 1 real)")
      .def("__repr__", [](const SimulationStats& s) {
        return "<flexdyn.SimulationStats method='" + s.method + "' steps=" + std::to_string(s.steps) + " rhs_evals=" + std::to_string(s.rhs_evals) +
               " jacobian_evals=" + std::to_string(s.jacobian_evals) + " wall_time=" + std::to_string(s.wall_time) + ">";
      });
  py::class_<SimulationEvent>(m, "SimulationEvent",
      "An event the integrator located: t and kind; backlash events name the joint (joint, joint_name), contact "
      "events the contact (contact_index, contact_name) and the cause; touchdowns carry q, v_before, v_after and the "
      "normal impulse.")
      .def_readonly("t", &SimulationEvent::t)
      .def_property_readonly("kind", [](const SimulationEvent& e) { return std::string(to_string(e.kind)); },
                             "'backlash_contact' (the teeth meet), 'backlash_separation'; for contacts 'touchdown', "
                             "'lift_off', 'slip', 'stick'")
      .def_readonly("joint", &SimulationEvent::joint, "backlash: the model's joint index")
      .def_readonly("joint_name", &SimulationEvent::joint_name)
      .def_property_readonly("contact", &SimulationEvent::contact, "True when the teeth meet")
      .def_readonly("contact_index", &SimulationEvent::contact_index, "contact events: the contact's index (-1 otherwise)")
      .def_readonly("contact_name", &SimulationEvent::contact_name)
      .def_readonly("cause", &SimulationEvent::cause, "contact events: why the mode changed")
      .def_property_readonly("q", [](const SimulationEvent& e) { return to_array(e.q); },
                             "touchdown: the configuration at the impact (empty otherwise)")
      .def_property_readonly("v_before", [](const SimulationEvent& e) { return to_array(e.v_before); },
                             "touchdown: the velocity just before the impact (empty otherwise)")
      .def_property_readonly("v_after", [](const SimulationEvent& e) { return to_array(e.v_after); },
                             "touchdown: the velocity just after the impact (empty otherwise)")
      .def_readonly("normal_impulse", &SimulationEvent::normal_impulse, "touchdown: the contact's normal impulse (N s)")
      .def("__repr__", [](const SimulationEvent& e) {
        const std::string who = e.contact_index >= 0 ? e.contact_name : e.joint_name;
        return "<flexdyn.SimulationEvent t=" + std::to_string(e.t) + " " + to_string(e.kind) + " '" + who + "'" +
               (e.cause.empty() ? "" : " (" + e.cause + ")") + ">";
      });
  py::class_<SimulationResult>(m, "SimulationResult",
      "What simulate() returns for every model: t (K), q (K x nq), v (K x nv), u (K x nu) at the output times, "
      "events and stats. For a SmallDeformationModel q and v are the state x and rate xd; for a ClosedLinkModel "
      "the vectors of pack_closed_link_state.")
      .def_property_readonly("t", [](const SimulationResult& r) { return to_array(r.t); })
      .def_property_readonly("q", [](const SimulationResult& r) { return to_array(r.q); })
      .def_property_readonly("v", [](const SimulationResult& r) { return to_array(r.v); })
      .def_property_readonly("u", [](const SimulationResult& r) { return to_array(r.u); })
      .def_readonly("events", &SimulationResult::events)
      .def_readonly("stats", &SimulationResult::stats)
      .def_property_readonly("contact_mode", [](const SimulationResult& r) { return r.contact_mode; },
                             "ContactModel: per output (row) and contact, 0 open, 1 stick, 2 slide (empty otherwise)")
      .def_property_readonly("normal_force", [](const SimulationResult& r) { return to_array(r.normal_force); },
                             "ContactModel: per output (row) and contact, the normal force (N)")
      .def_property_readonly("tangential_force", [](const SimulationResult& r) { return to_array(r.tangential_force); },
                             "ContactModel: per output (row), contact k's tangential force in columns 2k, 2k+1 (t1, t2)")
      .def_property_readonly("state", [](const SimulationResult& r) { return to_array(r.state); },
                             "drivetrains: the whole state x per output (restart from a row); empty otherwise")
      .def_property_readonly("signals", [](const SimulationResult& r) { return to_array(r.signals); },
                             "drivetrains: named signals per output (columns: signal_names)")
      .def_readonly("signal_names", &SimulationResult::signal_names)
      .def("signal", [](const SimulationResult& r, const std::string& name) {
             for (std::size_t k = 0; k < r.signal_names.size(); ++k)
               if (r.signal_names[k] == name) return to_array(Eigen::VectorXd(r.signals.col(static_cast<Eigen::Index>(k))));
             std::string known;
             for (const auto& n : r.signal_names) known += (known.empty() ? "" : ", ") + n;
             throw ArgumentError("SimulationResult.signal: no signal '" + name + "' (it has: " +
                                 (known.empty() ? std::string("none") : known) + ")");
           },
           py::arg("name"), "one signal's column by name")
      .def("__repr__", [](const SimulationResult& r) {
        return "<flexdyn.SimulationResult outputs=" + std::to_string(r.t.size()) + " nq=" + std::to_string(r.q.cols()) +
               " events=" + std::to_string(r.events.size()) + " steps=" + std::to_string(r.stats.steps) + ">";
      });

  // ---- trajectories ---------------------------------------------------------------------------
  py::class_<Trajectory, std::shared_ptr<Trajectory>>(m, "Trajectory", "Joint positions, velocities and accelerations over time.")
      .def_property_readonly("size", &Trajectory::size, "number of joints")
      .def("__call__", [](const Trajectory& tr, double t) {
            const TrajectoryPoint p = tr(t);
            return py::make_tuple(to_array(p.q), to_array(p.qd), to_array(p.qdd));
          }, py::arg("t"), "(q, qd, qdd) at time t");
  py::class_<PointToPointTrajectory, Trajectory, std::shared_ptr<PointToPointTrajectory>>(m, "PointToPointTrajectory",
      "From q0 to q1 in `duration` seconds starting at t0, with the acceleration profile 'second_degree' (the "
      "seed's), 'bang_bang' or 'triangular'.")
      .def(py::init([](const Array& q0, const Array& q1, double T, const std::string& profile, double t0) {
             return std::make_shared<PointToPointTrajectory>(as_vector(q0.obj, "q0", "PointToPointTrajectory"),
                                                             as_vector(q1.obj, "q1", "PointToPointTrajectory"), T,
                                                             acceleration_profile_from_string(profile), t0);
           }),
           py::arg("q0"), py::arg("q1"), py::arg("duration"), py::arg("profile") = "second_degree", py::arg("t0") = 0.0,
           "Rests at q0 before t0 and at q1 after t0 + duration.");
  py::class_<SplineTrajectory, Trajectory, std::shared_ptr<SplineTrajectory>>(m, "SplineTrajectory",
      "Natural cubic spline through points (K x n) at strictly increasing times (K).")
      .def(py::init([](const Array& t, const Array& pts) {
             return std::make_shared<SplineTrajectory>(as_vector(t.obj, "times", "SplineTrajectory"),
                                                       as_matrix(pts.obj, "points", "SplineTrajectory"));
           }),
           py::arg("times"), py::arg("points"), "Constant outside [times[0], times[-1]].");
  py::class_<StackedTrajectory, Trajectory, std::shared_ptr<StackedTrajectory>>(m, "StackedTrajectory",
      "Trajectories side by side, each with its own timing: the entries of the first, then the second, ...")
      .def(py::init<std::vector<std::shared_ptr<const Trajectory>>>(), py::arg("parts"));
  py::class_<ReversalTrajectory, Trajectory, std::shared_ptr<ReversalTrajectory>>(m, "ReversalTrajectory",
      "The wiper's reversal-to-reversal family (seed 001 eqs 3.1-3.4): 0 -> theta0 -> 0 with period 2 pi / omega, "
      "time warp alpha (x = t + alpha sin(omega t)) and shape beta in [0, 1]; size 1.")
      .def(py::init<double, double, double, double, double>(), py::arg("theta0"), py::arg("omega"),
           py::arg("alpha") = 0.0, py::arg("beta") = 0.0, py::arg("t0") = 0.0);

  // ---- sampled-data control -------------------------------------------------------------------
  py::class_<SampledController, std::shared_ptr<SampledController>>(m, "SampledController",
      "A digital controller for simulate_sampled: u_k from the measurement y_k, held for one period.")
      .def("sample", [](SampledController& c, double t, const Array& y) {
             return to_array(c.sample(t, as_vector(y.obj, "y", "SampledController.sample")));
           },
           py::arg("t"), py::arg("y"));
  py::class_<PiController, SampledController, std::shared_ptr<PiController>>(m, "PiController",
      "PI with feed-forward on one measured channel (seed 001 eq 5.23), u = scale (m r'' + c r' + kp e + ki T I), "
      "with the seed's integral sign reversal at each reversal of r' when integral_reversal (eqs 5.24-5.26).")
      .def(py::init<std::shared_ptr<const Trajectory>, int, double, double, double, double, double, bool, double, double>(),
           py::arg("reference"), py::arg("channel"), py::arg("period"), py::arg("kp"), py::arg("ki"), py::arg("m") = 0.0,
           py::arg("c") = 0.0, py::arg("integral_reversal") = false, py::arg("output_scale") = 1.0,
           py::arg("limit") = std::numeric_limits<double>::infinity())
      .def_property_readonly("reversals", &PiController::reversals, "integral sign reversals so far")
      .def_property_readonly("integral", &PiController::integral, "the accumulated error sum I_k");
  py::class_<EstimatedStateFeedback, SampledController, std::shared_ptr<EstimatedStateFeedback>>(m,
      "EstimatedStateFeedback",
      "State feedback on extended-Kalman-filter estimates (seed 001 eq 4.1): u = scale (K (x_ref - x^) + K_I x_c), "
      "x_c' = C_c (x_ref - x^), x_ref = p r + w r'.")
      .def(py::init([](const ExtendedKalmanFilter& filter, const Array& K, const Array& K_I, const Array& C_c,
                       std::shared_ptr<const Trajectory> reference, const Array& p, const Array& w, double period,
                       double output_scale, double limit) {
             const char* fn = "EstimatedStateFeedback";
             return std::make_shared<EstimatedStateFeedback>(filter, as_matrix(K.obj, "K", fn), as_matrix(K_I.obj, "K_I", fn),
                                                             as_matrix(C_c.obj, "C_c", fn), std::move(reference),
                                                             as_vector(p.obj, "p", fn), as_vector(w.obj, "w", fn), period,
                                                             output_scale, limit);
           }),
           py::arg("filter"), py::arg("K"), py::arg("K_I"), py::arg("C_c"), py::arg("reference"), py::arg("p"),
           py::arg("w"), py::arg("period"), py::arg("output_scale") = 1.0,
           py::arg("limit") = std::numeric_limits<double>::infinity())
      .def_property_readonly("filter", &EstimatedStateFeedback::filter, py::return_value_policy::reference_internal)
      .def_property_readonly("estimates", [](const EstimatedStateFeedback& c) { return to_array(c.estimates()); },
                             "the estimate after each sample's update (one row per sample)");
  m.def("simulate_sampled",
        [](const DrivetrainModel& d, const Array& x0, double t_end, double period, const py::object& controller,
           const Array& H_arg, const OptionalArray& noise_std, unsigned seed, const py::object& options,
           const py::kwargs& kw) {
          const char* fn = "simulate_sampled";
          const SimulationOptions o = options_from(options, kw, fn);
          const VectorXd x = VectorArg(x0, "x0", fn).sized(d.nx()).map();
          const Eigen::MatrixXd H = as_matrix(H_arg.obj, "H", fn);
          const VectorXd noise = noise_std.is_none() ? VectorXd() : as_vector(noise_std.obj, "noise_std", fn);
          if (py::isinstance<SampledController>(controller)) {
            auto c = controller.cast<std::shared_ptr<SampledController>>();
            if (!py::isinstance<PiController>(controller) && !py::isinstance<EstimatedStateFeedback>(controller))
              return simulate_sampled(d, x, t_end, period, *c, H, noise, seed, o);
            py::gil_scoped_release release;
            return simulate_sampled(d, x, t_end, period, *c, H, noise, seed, o);
          }
          if (!PyCallable_Check(controller.ptr()))
            throw ArgumentError(std::string(fn) + ": controller must be a SampledController or a callable f(t, y) -> u");
          CallbackSampledController cb([controller, fn](double t, const VectorXd& y) {
            return as_vector(controller(t, to_array(y)), "the controller's u", fn);
          });
          return simulate_sampled(d, x, t_end, period, cb, H, noise, seed, o);
        },
        py::arg("model"), py::arg("x0"), py::arg("t_end"), py::arg("period"), py::arg("controller"), py::arg("H"),
        py::arg("noise_std") = py::none(), py::arg("seed") = 0u, py::arg("options") = py::none(),
        "A DrivetrainModel from its whole state x0 under a sampled controller (a SampledController or f(t, y) -> u): "
        "every period it measures y = H x + noise (H on the state without the energy accounts), holds u for one "
        "period; outputs at every sample, the measurements as signals y_0, y_1, ...");

  // ---- controllers ----------------------------------------------------------------------------
  py::class_<Controller, std::shared_ptr<Controller>>(m, "Controller",
      "Motor inputs u(t, q, v) of a model. simulate() also takes a Python callable f(t, q, v) -> u (the model's "
      "own state) or a constant array.");
  py::class_<PDController, Controller, std::shared_ptr<PDController>> pd(m, "PDController",
      "Seed Fig 8.4: u = k_m (k_p s (q_d - q_m) - k_v s q_m_dot) on the motor-side angles q_m, s = N for gear "
      "drive; with velocity feed-forward k_v s (q_d_dot - q_m_dot); optional gravity feed-forward of the rigid "
      "robot at q_d. Gains from the joints (kp, kv, motor_constant), adjustable. One desired angle per motor "
      "(motors: every 1-DOF joint of a tree model; the input joints of a closed-link model; the actuated joints of "
      "a rigid loop). Made for one model.");
  auto pd_init = [&pd](auto model_tag) {
    using M = typename decltype(model_tag)::type;
    pd.def(py::init<const M&, std::shared_ptr<const Trajectory>, bool, bool>(), py::arg("model"), py::arg("desired"),
           py::arg("gravity_compensation") = false, py::arg("velocity_feedforward") = false, py::keep_alive<1, 2>());
  };
  pd_init(Tag<CompliantModel>{});
  pd_init(Tag<SmallDeformationModel>{});
  pd_init(Tag<ClosedLinkModel>{});
  pd_init(Tag<RigidLoopModel>{});
  pd_init(Tag<ContactModel>{});
  auto gains = [&pd](const char* name, Eigen::VectorXd PDController::*member, const char* doc) {
    pd.def_property(name, [member](const PDController& c) { return to_array(c.*member); },
        [member, name](PDController& c, const Array& x) {
          const std::string fn = std::string("PDController.") + name;
          c.*member = sized_vector(x.obj, name, (c.*member).size(), fn);
        }, doc);
  };
  gains("kp", &PDController::kp, "per motor (1/rad)");
  gains("kv", &PDController::kv, "per motor (s/rad)");
  gains("km", &PDController::km, "per motor: k_m");
  gains("scale", &PDController::scale, "per motor: s (N for gear drive, else 1)");
  pd.def_property_readonly("motors", [](const PDController& c) {
        std::vector<std::string> out;
        for (const auto& mc : c.motors().motors) out.push_back(mc.joint);
        return out;
      }, "the motors' joint names, in the desired trajectory's order");
  py::class_<ComputedTorqueController, Controller, std::shared_ptr<ComputedTorqueController>> ct(m, "ComputedTorqueController",
      "u = (M(q_m) (q_d_dd + kv (q_d_dot - q_m_dot) + kp (q_d - q_m)) + h) / s on the rigid robot with the rotors "
      "(N^2 I_a added); fixed-base tree models.");
  ct.def(py::init<const CompliantModel&, std::shared_ptr<const Trajectory>, double, double>(), py::arg("model"),
         py::arg("desired"), py::arg("kp"), py::arg("kv"), py::keep_alive<1, 2>());
  ct.def(py::init<const SmallDeformationModel&, std::shared_ptr<const Trajectory>, double, double>(), py::arg("model"),
         py::arg("desired"), py::arg("kp"), py::arg("kv"), py::keep_alive<1, 2>());

  py::class_<SaturatedController, Controller, std::shared_ptr<SaturatedController>>(m, "SaturatedController",
      "Actuator limits on any controller: u_i = clamp(u_i, -limit_i, limit_i) of what the inner controller asks "
      "(model.effort_limit's joint entries are the usual choice; inf: no limit). The model, the contact-mode notices "
      "and the touchdown guard pass through to the inner controller.")
      .def(py::init([](std::shared_ptr<Controller> inner, const Array& limit) {
             return std::make_shared<SaturatedController>(std::move(inner),
                                                          as_vector(limit.obj, "limit", "SaturatedController"));
           }),
           py::arg("controller"), py::arg("limit"))
      .def_property_readonly("controller", [](const SaturatedController& c) { return &c.inner(); },
                             py::return_value_policy::reference_internal, "the inner controller")
      .def_property_readonly("limit", [](const SaturatedController& c) { return to_array(c.limit()); })
      .def_property_readonly("saturated_calls", &SaturatedController::saturated_calls,
                             "how many evaluations clipped at least one input")
      .def_property_readonly("calls", &SaturatedController::calls, "evaluations in all");

  // ---- simulate(): one per model -------------------------------------------------------------
  const char* sim_doc =
      "simulate(model, q0, v0, t, controller=None, options=None, **options): the model's forward dynamics from "
      "its configuration q0 and velocity v0 at t[0], outputs at every t. controller: None (u = 0), a flexdyn "
      "controller made for this model, a callable f(t, q, v) -> u or a constant array. options: a "
      "SimulationOptions; keyword options override it. progress=True shows the simulated time against the end "
      "time while it runs (a tqdm bar when installed; silent when stderr is not a terminal; \"always\" forces it; "
      "a callable f(t) is called instead). Returns a SimulationResult.";
  // (q0, v0): CompliantModel, SmallDeformationModel (x0, xd0), ClosedLinkModel, RigidLoopModel
  auto def_simulate = [&m, sim_doc](auto tag) {
    using M = typename decltype(tag)::type;
    m.def("simulate",
          [](const M& model, const Array& q0, const Array& v0, const Array& t, const py::object& controller,
             const py::object& options, const py::kwargs& kw) {
            SimulationOptions o = options_from(options, kw, "simulate");
            const ControllerArg c(controller, model.nu(), "simulate");
            const VectorXd q = VectorArg(q0, "q0", "simulate").sized(model.nq()).map();
            const VectorXd v = VectorArg(v0, "v0", "simulate").sized(model.nv()).map();
            const VectorXd tt = VectorArg(t, "t", "simulate").map();
            const ProgressHook progress(kw, tt, o);
            return run(c, [&] { return simulate(model, q, v, tt, c.ptr, o); });
          },
          py::arg("model"), py::arg("q0"), py::arg("v0"), py::arg("t"), py::arg("controller") = py::none(),
          py::arg("options") = py::none(), sim_doc);
  };
  def_simulate(Tag<CompliantModel>{});
  def_simulate(Tag<SmallDeformationModel>{});
  // a ClosedLinkModel from a ClosedLinkState (before the vector form: tried first)
  m.def("simulate",
        [](const ClosedLinkModel& cl, const ClosedLinkState& x0, const Array& t, const py::object& controller,
           const py::object& options, const py::kwargs& kw) {
          check_closed_state(cl, x0, "simulate");
          SimulationOptions o = options_from(options, kw, "simulate");
          const ControllerArg c(controller, cl.nu(), "simulate");
          const VectorXd tt = VectorArg(t, "t", "simulate").map();
          const ProgressHook progress(kw, tt, o);
          return run(c, [&] { return simulate(cl, x0, tt, c.ptr, o); });
        },
        py::arg("model"), py::arg("state"), py::arg("t"), py::arg("controller") = py::none(),
        py::arg("options") = py::none(), "simulate(model, state, t, ...): a ClosedLinkModel from a ClosedLinkState.");
  def_simulate(Tag<ClosedLinkModel>{});
  def_simulate(Tag<RigidLoopModel>{});
  def_simulate(Tag<ContactModel>{});
  def_simulate(Tag<DrivetrainModel>{});
  m.def("simulate",
        [](const DrivetrainModel& d, const Array& x0, const Array& t, const py::object& controller,
           const py::object& options, const py::kwargs& kw) {
          SimulationOptions o = options_from(options, kw, "simulate");
          const ControllerArg c(controller, d.nu(), "simulate");
          const VectorXd x = VectorArg(x0, "x0", "simulate").sized(d.nx()).map();
          const VectorXd tt = VectorArg(t, "t", "simulate").map();
          const ProgressHook progress(kw, tt, o);
          return run(c, [&] { return simulate(d, x, tt, c.ptr, o); });
        },
        py::arg("model"), py::kw_only(), py::arg("x0"), py::arg("t"), py::arg("controller") = py::none(),
        py::arg("options") = py::none(),
        "simulate(drivetrain, x0=..., t=..., ...): a DrivetrainModel from its whole state x0 (size nx, e.g. a row of a "
        "result's `state`); x0 and t by keyword (positional arrays are the (q0, v0, t) form).");
  m.def("simulate_prescribed",
        [](const SmallDeformationModel& sm, const Trajectory& motion, const Array& x0, const Array& xd0, const Array& t,
           const py::object& options, const py::kwargs& kw) {
          const char* fn = "simulate_prescribed";
          const SimulationOptions o = options_from(options, kw, fn);
          const VectorXd x = VectorArg(x0, "q0", fn).sized(sm.nx()).map(), xd = VectorArg(xd0, "v0", fn).sized(sm.nx()).map();
          const VectorXd tt = VectorArg(t, "t", fn).map();
          py::gil_scoped_release release;
          return simulate_prescribed(sm, motion, x, xd, tt, o);
        },
        py::arg("model"), py::arg("motion"), py::arg("q0"), py::arg("v0"), py::arg("t"), py::arg("options") = py::none(),
        "Seed ch. 7 on the small-deformation model: the motors follow `motion` exactly and the deformations are "
        "integrated from (q0, v0) = (x0, xd0); u holds the motor inputs that make them follow (inverse dynamics). "
        "Returns a SimulationResult.");
}

}  // namespace flexdyn_py
