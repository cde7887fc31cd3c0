// Python bindings of rigid closed loops (closed_chain/rigid_loop_*, loop_closure, constrained_dynamics):
// the spanning tree and its loop closures, assembly, velocity maps, constrained dynamics, projection.
#include "convert.hpp"
#include "archive_pickle.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

namespace {

LoopOptions loop_options(double tolerance, int max_iterations, double rank_tolerance, const std::string& fn) {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw ArgumentError(fn + ": tolerance must be positive and finite, got " + std::to_string(tolerance));
  if (max_iterations < 0) throw ArgumentError(fn + ": max_iterations must be >= 0, got " + std::to_string(max_iterations));
  if (!(rank_tolerance >= 0) || !std::isfinite(rank_tolerance))
    throw ArgumentError(fn + ": rank_tolerance must be finite and >= 0, got " + std::to_string(rank_tolerance));
  LoopOptions o;
  o.tolerance = tolerance;
  o.max_iterations = max_iterations;
  o.rank_tolerance = rank_tolerance;
  return o;
}

}  // namespace

void expose_rigid_loop(py::module_& m) {
  py::class_<RigidLoopModel>(m, "RigidLoopModel",
      "The rigid-joint version of a ClosedLinkModel: a spanning tree of revolute joints (`tree`, an ordinary "
      "Model) plus a 5-row loop-closure constraint for every joint left out of the tree. Copies the graph.")
      .def(py::init<const ClosedLinkModel&>(), py::arg("model"))
      .def(archive_pickle<RigidLoopModel, &rigid_loop_model_from_archive>())
      .def_property_readonly("graph", [](const RigidLoopModel& r) -> const ClosedLinkModel& { return r.graph; },
                             py::return_value_policy::reference_internal,
                             "the ClosedLinkModel it was made from (a view: it lives as long as this model)")
      .def_property_readonly("tree", [](const RigidLoopModel& r) { return r.tree; }, "a copy of the spanning tree")
      .def_property_readonly("loops", [](const RigidLoopModel& r) {
        std::vector<std::string> out;
        for (const auto& l : r.loops) out.push_back(l.name);
        return out;
      }, "names of the graph joints that close loops")
      .def_property_readonly("loop_joints", [](const RigidLoopModel& r) {
        std::vector<int> out;
        for (const auto& l : r.loops) out.push_back(l.graph_joint);
        return out;
      }, "graph joint index of every loop")
      .def_property_readonly("actuated", [](const RigidLoopModel& r) { return r.actuated; },
                             "tree dofs of the gear and direct-drive joints, in graph order")
      .def_property_readonly("passive", [](const RigidLoopModel& r) { return r.passive; }, "the other tree dofs")
      .def_property_readonly("tree_joint", [](const RigidLoopModel& r) { return r.tree_joint; },
                             "per graph joint: its tree joint, or -1 when it closes a loop")
      .def_property_readonly("link_joint", [](const RigidLoopModel& r) { return r.link_joint; },
                             "per graph link: the tree joint that carries it (0: the base)")
      .def_property_readonly("com_frame", [](const RigidLoopModel& r) { return r.com_frame; },
                             "per graph link: the tree frame at its centre of mass")
      .def_property_readonly("frame", [](const RigidLoopModel& r) { return r.frame; },
                             "per graph frame (graph.frames): its tree frame")
      .def_property_readonly("rotor_damping", [](const RigidLoopModel& r) { return to_array(r.rotor_damping); },
          "per tree dof: N^2 c of a gear joint's rotor (viscous torque -N^2 c q_dot), else 0; the rotors' reflected "
          "inertia N^2 I_a is tree.armature")
      .def_property_readonly("nq", &RigidLoopModel::nq, "size of q (the tree's)")
      .def_property_readonly("nv", &RigidLoopModel::nv, "size of v")
      .def_property_readonly("nu", &RigidLoopModel::nu, "size of u: generalized forces on the tree coordinates (nv)")
      .def_property_readonly("nc", &RigidLoopModel::nc, "constraint rows (5 per loop)")
      .def("dof", [](const RigidLoopModel& r, const py::object& joint) {
            return r.dof(closed_joint_arg(r.graph, joint, "RigidLoopModel.dof"));
          }, py::arg("joint"), "tree dof of a graph joint (index or name); -1 for a loop joint")
      .def("create_data", [](const RigidLoopModel& r) { return RigidLoopData(r); }, "A new RigidLoopData.")
      .def("__repr__", [](const RigidLoopModel& r) {
        return "<flexdyn.RigidLoopModel '" + r.tree.name + "' nv=" + std::to_string(r.nv()) +
               " loops=" + std::to_string(r.loops.size()) + " nc=" + std::to_string(r.nc()) + ">";
      });
  py::class_<RigidLoopData>(m, "RigidLoopData", "Scratch and results of the rigid-loop algorithms for one RigidLoopModel.")
      .def(py::init<const RigidLoopModel&>(), py::arg("model"), py::keep_alive<1, 2>())
      .def_property_readonly("J", [](const RigidLoopData& d) { return to_array(d.J); },
                             "the constraint Jacobian of the last loop_jacobian")
      .def_property_readonly("tree", [](const RigidLoopData& d) { return d.tree; }, "a copy of the tree's Data")
      .def_property_readonly("ddq", [](const RigidLoopData& d) { return to_array(d.ddq); },
                             "tree accelerations of the last constrained_forward_dynamics or loop_inverse_dynamics")
      .def_property_readonly("lambda_", [](const RigidLoopData& d) { return to_array(d.lambda); },
                             "constraint forces of the last call (minimum norm where rows are redundant)")
      .def_readonly("rank", &RigidLoopData::rank, "rank of the constraint Jacobian in the last constrained_forward_dynamics")
      .def_property_readonly("q", [](const RigidLoopData& d) { return to_array(d.q); },
                             "assembled configuration of the last loop_inverse_dynamics")
      .def_property_readonly("v", [](const RigidLoopData& d) { return to_array(d.v); },
                             "assembled velocity of the last loop_inverse_dynamics")
      .def_property_readonly("u", [](const RigidLoopData& d) { return to_array(d.u); },
                             "actuator torques of the last loop_inverse_dynamics");
  py::class_<AssemblyResult>(m, "AssemblyResult", "An assembled configuration: q, iterations and residual (max |phi|).")
      .def_property_readonly("q", [](const AssemblyResult& r) { return to_array(r.q); }, "the assembled configuration")
      .def_readonly("iterations", &AssemblyResult::iterations, "Levenberg-Marquardt iterations")
      .def_readonly("residual", &AssemblyResult::residual, "max |phi| at q")
      .def("__repr__", [](const AssemblyResult& r) {
        return "<flexdyn.AssemblyResult iterations=" + std::to_string(r.iterations) +
               " residual=" + py::repr(py::float_(r.residual)).cast<std::string>() + ">";
      });
#define FLEXDYN_LOOP_OPTION_ARGS \
  py::arg("tolerance") = 1e-12, py::arg("max_iterations") = 100, py::arg("rank_tolerance") = 1e-9
  m.def("loop_residual",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_) {
          const std::string fn = "loop_residual";
          check_loop_data(mo, d, fn);
          return loop_residual(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"),
        "phi(q): 5 rows per loop, [p_b - p_a; (R_a u1).(R_b a); (R_a u2).(R_b a)].");
  m.def("loop_jacobian",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_) -> MatrixXd {
          const std::string fn = "loop_jacobian";
          check_loop_data(mo, d, fn);
          return loop_jacobian(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), "The constraint Jacobian dphi/dq (nc x nv).");
  m.def("loop_bias_acceleration",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const Array& v_) {
          const std::string fn = "loop_bias_acceleration";
          check_loop_data(mo, d, fn);
          return loop_bias_acceleration(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, fn), sized_vector(v_.obj, "v", mo.nv(), fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"),
        "J_dot(q, v) v: on the constraint manifold J a = -J_dot v.");
  m.def("assemble",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, double tol, int it, double rtol) {
          const std::string fn = "assemble";
          check_loop_data(mo, d, fn);
          return assemble(mo, d, sized_vector(q_.obj, "q_guess", mo.tree.nq, fn), loop_options(tol, it, rtol, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q_guess"), FLEXDYN_LOOP_OPTION_ARGS,
        "Solves phi(q) = 0 for the passive coordinates with the actuated ones held at q_guess's values (the guess "
        "selects the branch). Raises LoopClosureError naming the loop when it cannot close.");
  m.def("assemble_velocity",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const Array& va_, double tol, int it,
           double rtol) {
          const std::string fn = "assemble_velocity";
          check_loop_data(mo, d, fn);
          return assemble_velocity(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, fn),
                                   sized_vector(va_.obj, "v_actuated", static_cast<Eigen::Index>(mo.actuated.size()), fn),
                                   loop_options(tol, it, rtol, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v_actuated"), FLEXDYN_LOOP_OPTION_ARGS,
        "v with v[actuated] = v_actuated and J v = 0.");
  m.def("assemble_acceleration",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const Array& v_, const Array& aa_,
           double tol, int it, double rtol) {
          const std::string fn = "assemble_acceleration";
          check_loop_data(mo, d, fn);
          return assemble_acceleration(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, fn), sized_vector(v_.obj, "v", mo.nv(), fn),
                                       sized_vector(aa_.obj, "a_actuated", static_cast<Eigen::Index>(mo.actuated.size()), fn),
                                       loop_options(tol, it, rtol, fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("a_actuated"), FLEXDYN_LOOP_OPTION_ARGS,
        "a with a[actuated] = a_actuated and J a = -J_dot v.");
  m.def("constrained_forward_dynamics",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const Array& v_, const Array& tau_,
           double alpha, double beta, double tol, int it, double rtol) {
          const std::string fn = "constrained_forward_dynamics";
          check_loop_data(mo, d, fn);
          if (!std::isfinite(alpha) || !std::isfinite(beta))
            throw ArgumentError(fn + ": baumgarte_alpha and baumgarte_beta must be finite");
          LoopOptions o = loop_options(tol, it, rtol, fn);
          o.baumgarte_alpha = alpha;
          o.baumgarte_beta = beta;
          return to_array(constrained_forward_dynamics(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, fn),
                                                       sized_vector(v_.obj, "v", mo.nv(), fn),
                                                       sized_vector(tau_.obj, "tau", mo.nv(), fn), o));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("baumgarte_alpha") = 0.0,
        py::arg("baumgarte_beta") = 0.0, FLEXDYN_LOOP_OPTION_ARGS,
        "M a + h = tau + J^T lambda with J a = -J_dot v - 2 alpha J v - beta^2 phi; redundant rows handled by a "
        "rank-revealing solve. Returns the tree accelerations a (data.ddq); data.lambda_ (minimum norm) and data.rank.");
  m.def("loop_inverse_dynamics",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& qg_, const Array& qa_, const Array& va_,
           const Array& aa_, double tol, int it, double rtol) {
          const std::string fn = "loop_inverse_dynamics";
          check_loop_data(mo, d, fn);
          const auto na = static_cast<Eigen::Index>(mo.actuated.size());
          return to_array(loop_inverse_dynamics(mo, d, sized_vector(qg_.obj, "q_guess", mo.tree.nq, fn),
                                                sized_vector(qa_.obj, "q_a", na, fn), sized_vector(va_.obj, "v_a", na, fn),
                                                sized_vector(aa_.obj, "a_a", na, fn), loop_options(tol, it, rtol, fn)));
        },
        py::arg("model"), py::arg("data"), py::arg("q_guess"), py::arg("q_a"), py::arg("v_a"), py::arg("a_a"),
        FLEXDYN_LOOP_OPTION_ARGS,
        "Inverse dynamics of a parallel mechanism: the actuated joints follow (q_a, v_a, a_a), the passive ones are "
        "assembled from q_guess's branch. Returns the actuator torques u (data.u, one per actuated joint); the "
        "assembled motion is in data.q, data.v, data.ddq and the constraint forces in data.lambda_.");
  m.def("project_to_constraints",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const Array& v_, double tol, int it,
           double rtol) {
          const std::string fn = "project_to_constraints";
          check_loop_data(mo, d, fn);
          VectorXd q = sized_vector(q_.obj, "q", mo.tree.nq, fn), v = sized_vector(v_.obj, "v", mo.nv(), fn);
          const int iterations = project_to_constraints(mo, d, q, v, loop_options(tol, it, rtol, fn));
          return py::make_tuple(q, v, iterations);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), FLEXDYN_LOOP_OPTION_ARGS,
        "(q, v, iterations): q projected onto phi = 0 and v onto J v = 0 in the kinetic-energy metric.");
#undef FLEXDYN_LOOP_OPTION_ARGS
  m.def("loop_energy",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const Array& v_) {
          const std::string fn = "loop_energy";
          check_loop_data(mo, d, fn);
          return loop_energy(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, fn), sized_vector(v_.obj, "v", mo.nv(), fn));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"),
        "Kinetic plus gravitational potential energy of the rigid mechanism (J).");
  m.def("undeformed_closed_link_state",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_, const OptionalArray& v_) {
          const std::string fn = "undeformed_closed_link_state";
          check_loop_data(mo, d, fn);
          const VectorXd v = v_.is_none() ? VectorXd::Zero(mo.nv()) : sized_vector(v_.obj, "v", mo.nv(), fn);
          return undeformed_closed_link_state(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, fn), v);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(),
        "State of the compliant model (model.graph) with every joint undeformed at tree configuration q, link "
        "velocities from v (None: at rest), rotor angles N q.");

  m.def("loop_velocity_map",
        [](const RigidLoopModel& mo, RigidLoopData& d, const Array& q_) -> MatrixXd {
          check_loop_data(mo, d, "loop_velocity_map");
          return loop_velocity_map(mo, d, sized_vector(q_.obj, "q", mo.tree.nq, "loop_velocity_map"));
        },
        py::arg("model"), py::arg("data"), py::arg("q"),
        "G = dq/dq_a (nv x na) at an assembled q: tree rates per unit rate of each actuated joint.");
}

}  // namespace flexdyn_py
