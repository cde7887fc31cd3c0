// Python bindings of the Jacobian performance measures (analysis/): the manipulability family, the
// dynamic and stochastic measures and their gradients, for serial robots (Model) and closed chains
// (RigidLoopModel overloads of the same functions).
#include <pybind11/complex.h>

#include "convert.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

void expose_analysis(py::module_& m) {
  auto linear_system = [](const LinearSystem& s) {
    return py::make_tuple(to_array(s.A), to_array(s.B), to_array(s.C), to_array(s.D));
  };
  m.def("linearize",
      [linear_system](const Model& mo, const Array& q, const Array& v, const Array& tau) {
        const char* fn = "linearize";
        return linear_system(linearize(mo, sized_vector(q.obj, "q", mo.nq, fn), sized_vector(v.obj, "v", mo.nv, fn),
                                       sized_vector(tau.obj, "tau", mo.nv, fn)));
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"),
      "(A, B, C, D) of y' = (v, aba(q, v, tau)) about (q, v, tau), y = (q, v): exact (autodiff); C = I, D = 0. "
      "Revolute and prismatic joints only.");
  m.def("linearize",
      [linear_system](const SmallDeformationModel& sm, const Array& x, const Array& xd, const Array& u) {
        const char* fn = "linearize";
        return linear_system(linearize(sm, sized_vector(x.obj, "x", sm.nx(), fn), sized_vector(xd.obj, "xd", sm.nx(), fn),
                                       sized_vector(u.obj, "u", sm.nu(), fn)));
      },
      py::arg("model"), py::arg("x"), py::arg("xd"), py::arg("u"),
      "(A, B, C, D) of y' = (xd, small_deformation_forward_dynamics(x, xd, u)) about (x, xd, u), y = (x, xd).");
  m.def("linearize",
      [linear_system](const CompliantModel& cm, const Array& q, const Array& v, const Array& u) {
        const char* fn = "linearize";
        return linear_system(linearize(cm, sized_vector(q.obj, "q", cm.nq(), fn), sized_vector(v.obj, "v", cm.nv(), fn),
                                       sized_vector(u.obj, "u", cm.nu(), fn)));
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("u"),
      "(A, B, C, D) of the exact compliant model about (q, v, u), in the tangent space: y = (xi, v) with "
      "q = integrate(q0, xi), size 2 nv; exact (autodiff), friction included; C = I, D = 0.");
  m.def("linearize",
      [linear_system](const DrivetrainModel& d, const Array& x, const Array& u, double friction_epsilon) {
        return linear_system(linearize(d, as_vector(x.obj, "x", "linearize"), sized_vector(u.obj, "u", d.nu(), "linearize"),
                                       friction_epsilon));
      },
      py::arg("model"), py::arg("x"), py::arg("u"), py::arg("friction_epsilon") = 0.0,
      "(A, B, C, D) of a drivetrain about (x, u), y = the state without its five energy accounts (x: that or the "
      "whole state). Static friction: regularised (friction_epsilon > 0) or the sliding law with the rates' signs.");
  py::class_<SectorSmallGain>(m, "SectorSmallGain",
      "The small-gain test of a loop closed through a sector nonlinearity (sector_small_gain).")
      .def_property_readonly("omegas", [](const SectorSmallGain& r) { return to_array(r.omegas); }, "rad/s")
      .def_property_readonly("sigma", [](const SectorSmallGain& r) { return to_array(r.sigma); },
                             "largest singular value of C (jwI - A - B k_c C)^-1 B W at each omega")
      .def_readonly("peak", &SectorSmallGain::peak)
      .def_readonly("peak_frequency", &SectorSmallGain::peak_frequency, "rad/s")
      .def_readonly("passes", &SectorSmallGain::passes, "peak < 1: stable for every nonlinearity in the sector")
      .def_readonly("k_center", &SectorSmallGain::k_center)
      .def_readonly("weight", &SectorSmallGain::weight)
      .def_readonly("closed_loop_poles", &SectorSmallGain::closed_loop_poles)
      .def("__repr__", [](const SectorSmallGain& r) {
        return "<flexdyn.SectorSmallGain peak=" + std::to_string(r.peak) + " at " + std::to_string(r.peak_frequency) +
               " rad/s " + (r.passes ? "passes" : "fails") + ">";
      });
  m.def("sector_small_gain",
      [](const Array& A, const Array& B, const Array& C, double k_min, double k_max, const OptionalArray& omegas) {
        const char* fn = "sector_small_gain";
        const Eigen::VectorXd w = omegas.is_none() ? Eigen::VectorXd() : as_vector(omegas.obj, "omegas", fn);
        return sector_small_gain(as_matrix(A.obj, "A", fn), as_matrix(B.obj, "B", fn), as_matrix(C.obj, "C", fn), k_min,
                                 k_max, w);
      },
      py::arg("A"), py::arg("B"), py::arg("C"), py::arg("k_min"), py::arg("k_max"), py::arg("omegas") = py::none(),
      "Small-gain test of x' = A x + B w, y = C x, w = phi(y), k_min y <= phi(y) <= k_max y: stable if A + B k_c C is "
      "Hurwitz (ArgumentError otherwise) and sigma_max{C (jwI - A - B k_c C)^-1 B W} < 1 for all w, k_c = (k_min + "
      "k_max) / 2, W = (k_max - k_min) / 2 (seed 001 eqs 4.27, 4.34, 4.35). omegas: rad/s (None: a grid spanning the "
      "poles, peak refined).");
  auto to_task = [](const py::object& task, double L) {
    if (py::isinstance<py::str>(task)) return Task(task_space_from_string(task.cast<std::string>()), L);
    if (task.is_none())
      throw ArgumentError("task must be 'translational', 'rotational', 'full' or a list of rows of [vx vy vz wx wy wz]");
    return Task(index_list(task, "task", "task (rows of [vx vy vz wx wy wz])"), L);
  };
  auto ellipsoid_dict = [](const Ellipsoid& e) {
    return py::dict(py::arg("axes") = e.axes, py::arg("directions") = e.directions, py::arg("center") = e.center,
                    py::arg("rank") = e.rank);
  };
  auto dynamic_dict = [ellipsoid_dict](const DynamicManipulability& r) {  // serial and parallel arms
    py::dict out = ellipsoid_dict(r.ellipsoid);
    out["measure"] = r.measure;
    out["JMinv"] = r.JMinv;
    return out;
  };
  m.def("manipulability",
        [](const Array& J, const std::string& kind, double tol) {
          return manipulability(as_matrix(J.obj, "J", "manipulability"), manipulability_kind_from_string(kind), tol);
        },
        py::arg("J"), py::arg("kind") = "yoshikawa", py::arg("rank_tol") = 1e-10,
        "Kinematic measure of a task Jacobian J (m x n): 'yoshikawa' sqrt(det(J J^T)), 'inverse_condition' "
        "s_min/s_max, 'condition' s_max/s_min (inf at singularities), 'min_singular', 'harmonic_mean' "
        "sqrt(m / sum s_i^-2). Finite (0) at singular configurations.");
  m.def("manipulability_ellipsoid",
        [ellipsoid_dict](const Array& J, double tol) {
          return ellipsoid_dict(manipulability_ellipsoid(as_matrix(J.obj, "J", "manipulability_ellipsoid"), tol));
        },
        py::arg("J"), py::arg("rank_tol") = 1e-10, "Semi-axes (singular values), directions (U), rank.");
  m.def("task_jacobian",
        [to_task](const Model& mo, Data& d, const Array& q, const py::object& frame, const py::object& task,
                  double L) -> MatrixXd {
          check_data(mo, d, "task_jacobian");
          return task_jacobian(mo, d, VectorXd(configuration(mo, q.obj, "task_jacobian").map()), frame_index(mo, frame), to_task(task, L));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("frame"), py::arg("task") = "translational",
        py::arg("length_scale") = 1.0,
        "Frame Jacobian in world-aligned axes, rows of the task: 'translational', 'rotational', 'full' (angular rows "
        "x length_scale) or a list of rows of [vx vy vz wx wy wz].");
  m.def("dynamic_manipulability",
        [to_task, dynamic_dict](const Model& mo, Data& d, const Array& q_, const OptionalArray& v_,
                                  const py::object& frame, const py::object& task, double L) {
          check_data(mo, d, "dynamic_manipulability");
          const VectorXd q = VectorXd(configuration(mo, q_.obj, "dynamic_manipulability").map());
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv) : as_vector(v_.obj, "v", "dynamic_manipulability");
          const DynamicManipulability r = dynamic_manipulability(mo, d, q, v, frame_index(mo, frame), to_task(task, L));
          return dynamic_dict(r);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(), py::arg("frame") = "tool",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "Yoshikawa's dynamic manipulability: measure sqrt(det(J M^-1 M^-T J^T)), the ellipsoid of task accelerations "
        "for |tau| <= 1 (axes, directions) and its centre b = J_dot v - J M^-1 h (velocity and gravity terms).");
  m.def("manipulability_gradient",
        [to_task](const Model& mo, const Array& q, const py::object& frame, const std::string& kind,
                  const py::object& task, double L) -> VectorXd {
          return manipulability_gradient(mo, as_vector(q.obj, "q", "manipulability_gradient"), frame_index(mo, frame),
                                         manipulability_kind_from_string(kind), to_task(task, L));
        },
        py::arg("model"), py::arg("q"), py::arg("frame"), py::arg("kind") = "yoshikawa",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "d measure / dq by autodiff of the Jacobian and first-order singular-value perturbation.");
  m.def("stochastic_singularity_measure",
        [](const Array& J_, const py::object& density, double tol, double rank_tol, double damping) {
          const MatrixXd J = as_matrix(J_.obj, "J", "stochastic_singularity_measure");
          const int mrows = static_cast<int>(J.rows());
          MatrixXd Sigma;
          double err = 0;
          if (density.is_none()) {
            // uniform: Sigma = I / m, closed form
          } else if (py::isinstance<py::tuple>(density) && py::len(density) == 3 &&
                     py::str(density[py::int_(0)]).cast<std::string>() == "deviation") {
            const double g = density[py::int_(1)].cast<double>();
            const VectorXd e = as_vector(density[py::int_(2)], "direction", "stochastic_singularity_measure");
            if (e.size() != mrows)
              throw ArgumentError("stochastic_singularity_measure: the deviation direction has " +
                                  std::to_string(e.size()) + " entries, the task " + std::to_string(mrows));
            Sigma = deviation_second_moment(e, g, tol, &err);
          } else if (PyCallable_Check(density.ptr())) {
            Sigma = direction_second_moment(mrows, [&](const Eigen::VectorXd& x) {
              return density(x).cast<double>();
            }, tol, &err);
          } else {
            throw ArgumentError("stochastic_singularity_measure: density must be None (uniform), a callable p(x) on "
                                "the unit sphere, or ('deviation', g, direction)");
          }
          return stochastic_singularity_measure(J, Sigma, rank_tol, damping);
        },
        py::arg("J"), py::arg("density") = py::none(), py::arg("tol") = 1e-6, py::arg("rank_tol") = 1e-10,
        py::arg("damping") = 0.0,
        "E_s = E[x^T (I - J J^+) x] for unit task directions x with the given density: None = uniform, exactly "
        "(m - r)/m; a callable p(x) (need not be normalised) or ('deviation', g, direction), integrated over the "
        "task sphere (m = 2 or 3) to relative tolerance tol. damping > 0: the damped least-squares inverse.");
  auto density_fn = [](const py::object& density) -> std::function<double(const Eigen::VectorXd&)> {
    if (density.is_none()) return nullptr;
    if (!PyCallable_Check(density.ptr()))
      throw ArgumentError("density must be None (uniform) or a callable p(x) on the unit task sphere");
    return [density](const Eigen::VectorXd& x) { return density(x).cast<double>(); };
  };
  m.def("stochastic_manipulability",
        [density_fn](const Array& J, const py::object& density, double tol, double rank_tol) {
          return stochastic_manipulability(as_matrix(J.obj, "J", "stochastic_manipulability"), density_fn(density), tol,
                                           rank_tol);
        },
        py::arg("J"), py::arg("density") = py::none(), py::arg("tol") = 1e-6, py::arg("rank_tol") = 1e-10,
        "E[r(x)]: the expected radius of the manipulability ellipsoid along a random unit task direction x "
        "(uniform, or the callable density p(x)); m = 2 or 3.");
  m.def("stochastic_dynamic_manipulability",
        [to_task, density_fn](const Model& mo, Data& d, const Array& q_, const OptionalArray& v_,
                              const py::object& frame, const py::object& task, double L, const py::object& density,
                              double tol) {
          check_data(mo, d, "stochastic_dynamic_manipulability");
          const VectorXd q = VectorXd(configuration(mo, q_.obj, "stochastic_dynamic_manipulability").map());
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv) : as_vector(v_.obj, "v", "stochastic_dynamic_manipulability");
          const DynamicManipulability r = dynamic_manipulability(mo, d, q, v, frame_index(mo, frame), to_task(task, L));
          return stochastic_dynamic_manipulability(r, density_fn(density), tol);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(), py::arg("frame") = "tool",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0, py::arg("density") = py::none(),
        py::arg("tol") = 1e-6,
        "E[t(x)]: the expected largest task acceleration along a random unit direction that unit torques reach "
        "from the dynamic ellipsoid shifted by the velocity and gravity terms.");
  m.def("measure_gradient",
        [to_task, density_fn](const Model& mo, const Array& q_, const py::object& frame, const std::string& measure,
                              const py::object& task, double L, const OptionalArray& v_, const py::object& density,
                              double damping, double tol) -> VectorXd {
          const char* fn = "measure_gradient";
          const VectorXd q = as_vector(q_.obj, "q", fn);
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv) : as_vector(v_.obj, "v", fn);
          const int f = frame_index(mo, frame);
          const Task t = to_task(task, L);
          if (measure == "dynamic") return dynamic_manipulability_gradient(mo, q, v, f, t);
          if (measure == "stochastic_singularity") {
            MatrixXd Sigma;
            if (!density.is_none()) {
              Data d(mo);
              const auto rows = task_jacobian(mo, d, q, f, t).rows();
              Sigma = direction_second_moment(static_cast<int>(rows), density_fn(density), tol);
            }
            return stochastic_singularity_measure_gradient(mo, q, f, t, Sigma, damping);
          }
          if (measure == "stochastic") return stochastic_manipulability_gradient(mo, q, f, t, density_fn(density), tol);
          if (measure == "stochastic_dynamic")
            return stochastic_dynamic_manipulability_gradient(mo, q, v, f, t, density_fn(density), tol);
          return manipulability_gradient(mo, q, f, manipulability_kind_from_string(measure), t);
        },
        py::arg("model"), py::arg("q"), py::arg("frame"), py::arg("measure") = "yoshikawa",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0, py::arg("v") = py::none(),
        py::arg("density") = py::none(), py::arg("damping") = 0.0, py::arg("tol") = 1e-6,
        "d measure / dq by forward-mode autodiff: a kinematic kind ('yoshikawa', 'inverse_condition', "
        "'min_singular', 'harmonic_mean', 'condition'), 'dynamic' (Yoshikawa's dynamic measure at v), "
        "'stochastic_singularity' (E_s, with damping > 0; 0 without), 'stochastic' (stochastic manipulability) or "
        "'stochastic_dynamic', with the direction density None (uniform) or a callable p(x).");
  // ---- closed-chain (parallel-driven) mechanisms: the RigidLoopModel overloads ----
  // frame: a name of the graph's frames (flexdyn:frame) or of the tree's frames, or a tree frame index
  auto loop_frame = [](const RigidLoopModel& mo, const py::object& frame) {
    if (py::isinstance<py::str>(frame)) {
      const std::string n = frame.cast<std::string>();
      const int g = mo.graph.frame_index(n);
      if (g >= 0) return mo.frame[static_cast<std::size_t>(g)];
    }
    return frame_index(mo.tree, frame);
  };
  m.def("task_jacobian",
        [to_task, loop_frame](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const py::object& frame,
                              const py::object& task, double L) -> MatrixXd {
          check_loop_data(mo, d, "task_jacobian");
          return task_jacobian(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, "task_jacobian"),
                                        loop_frame(mo, frame), to_task(task, L));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("frame") = "end_effector",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "Task Jacobian in the motors' coordinates, J_a = J G, of a closed mechanism at an assembled q.");
  m.def("dynamic_manipulability",
        [to_task, loop_frame, dynamic_dict](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_,
                                              const OptionalArray& v_, const py::object& frame, const py::object& task,
                                              double L) {
          const std::string fn = "dynamic_manipulability";
          check_loop_data(mo, d, fn);
          const VectorXd q = sized_vector(q_.obj, "q", mo.tree.nq, fn);
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv()) : sized_vector(v_.obj, "v", mo.nv(), fn);
          const DynamicManipulability r = dynamic_manipulability(mo, d, q, v, loop_frame(mo, frame), to_task(task, L));
          return dynamic_dict(r);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(), py::arg("frame") = "end_effector",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "Dynamic manipulability with the actuator dynamics of the closed mechanism (M_a = G^T M G): measure, "
        "ellipsoid of task accelerations for |u| <= 1 and its centre (velocity and gravity terms).");
  m.def("manipulability_gradient",
        [to_task, loop_frame](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const py::object& frame,
                              const std::string& kind, const py::object& task, double L) -> VectorXd {
          check_loop_data(mo, d, "manipulability_gradient");
          return manipulability_gradient(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, "manipulability_gradient"),
                                                  loop_frame(mo, frame), manipulability_kind_from_string(kind),
                                                  to_task(task, L));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("frame") = "end_effector", py::arg("kind") = "yoshikawa",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0,
        "d measure / dq_a of a kinematic measure of J_a, by autodiff along the loop-consistent motion G e_k.");
  m.def("optimize_redundant_configuration",
        [to_task, loop_frame](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const py::object& frame,
                              const py::object& task, double L, const std::string& kind, bool dynamic, int iters,
                              double tol, double step) {
          const std::string fn = "optimize_redundant_configuration";
          check_loop_data(mo, d, fn);
          RedundancyOptions o;
          o.kind = manipulability_kind_from_string(kind);
          o.dynamic = dynamic;
          o.max_iterations = iters;
          o.tolerance = tol;
          o.initial_step = step;
          const RedundancyOptimum r = optimize_redundant_configuration(mo, d, sized_vector(q_.obj, "q0", mo.tree.nq, fn),
                                                                       loop_frame(mo, frame), to_task(task, L), o);
          return py::dict(py::arg("q") = r.q, py::arg("measure") = r.measure,
                          py::arg("initial_measure") = r.initial_measure, py::arg("iterations") = r.iterations,
                          py::arg("projected_gradient") = r.projected_gradient, py::arg("history") = r.history);
        },
        py::arg("model"), py::arg("data"), py::arg("q0"), py::arg("frame") = "end_effector",
        py::arg("task") = "translational", py::arg("length_scale") = 1.0, py::arg("kind") = "yoshikawa",
        py::arg("dynamic") = false, py::arg("max_iterations") = 200, py::arg("tolerance") = 1e-8,
        py::arg("initial_step") = 0.1,
        "Maximizes a measure over the self-motion of a redundant mechanism from the assembled q0, keeping the "
        "frame's task position; returns q, measure, initial_measure, iterations, projected_gradient, history.");
  m.def("direction_expectation",
        [density_fn](int mdim, const py::function& f, const py::object& density, double tol) {
          double err = 0;
          const double e = direction_expectation(mdim, density_fn(density), [&](const Eigen::VectorXd& x) {
            return f(x).cast<double>();
          }, tol, &err);
          return py::make_tuple(e, err);
        },
        py::arg("m"), py::arg("f"), py::arg("density") = py::none(), py::arg("tol") = 1e-6,
        "E_P[f(x)] over unit directions x of R^m (m = 2 or 3), uniform or density p(x); returns (value, error "
        "estimate) of the adaptive quadrature.");
  m.def("direction_second_moment",
        [](int mdim, const py::function& density, double tol) {
          double err = 0;
          const MatrixXd S = direction_second_moment(mdim, [&](const Eigen::VectorXd& x) {
            return density(x).cast<double>();
          }, tol, &err);
          return py::make_tuple(S, err);
        },
        py::arg("m"), py::arg("density"), py::arg("tol") = 1e-6,
        "(Sigma = E[x x^T], error estimate) of a direction density on the unit sphere of R^m (m = 2, 3).");

}

}  // namespace flexdyn_py
