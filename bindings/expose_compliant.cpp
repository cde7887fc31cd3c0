// Python bindings of the joint laws (compliance/) and of the exact compliant formulation
// (compliant/): CompliantJointParams, CompliantModel and CompliantData, forward and inverse
// dynamics, energy, static deflection and the end-effector error.
#include "batch.hpp"
#include "archive_pickle.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

namespace {

/// (q, v, u) read in place for the compliant model.
struct CompliantArgs {
  VectorArg q, v, u;
  CompliantArgs(const CompliantModel& c, CompliantData& d, const Array& q_, const Array& v_, const Array& u_,
                const char* u_name, const char* fn)
      : q(q_, "q", fn), v(v_, "v", fn), u(u_, u_name, fn) {
    if (!d.data.fits(c.augmented)) throw ArgumentError(std::string(fn) + ": data was not created for this model (model.create_data())");
    check_configuration(c.augmented, q.map(), fn);  // unit link quaternions, as rnea and aba check them
  }
};

}  // namespace

/// A 3x3 field of CompliantJointParams as a property: read as a copy, set from any 3x3 array argument.
auto matrix_field(Eigen::Matrix3d CompliantJointParams::*member) {
  return [member](const CompliantJointParams& p) { return to_array(p.*member); };
}
auto set_matrix_field(Eigen::Matrix3d CompliantJointParams::*member, const char* name) {
  return [member, name](CompliantJointParams& p, const Array& x) {
    p.*member = matrix3(x.obj, name, std::string("CompliantJointParams.") + name);
  };
}

void expose_compliant(py::module_& m) {
  {
    auto checked = [](FrictionLaw f, const char* where) {
      f.check(where);
      return f;
    };
    auto kind_name = [](const FrictionLaw& f) {
      switch (f.kind) {
        case FrictionKind::None: return "none";
        case FrictionKind::Coulomb: return "coulomb";
        case FrictionKind::Rubber: return "rubber";
        case FrictionKind::Stribeck: return "stribeck";
        case FrictionKind::LuGre: return "lugre";
      }
      return "none";
    };
    py::class_<FrictionLaw>(m, "FrictionLaw",
        "A friction law (compliance/friction_law.hpp): tau = -g(|w|) sgn(w) - c w while sliding; made by its static "
        "constructors, which check the coefficients (ArgumentError naming the bad one).")
        .def_static("none", &FrictionLaw::none)
        .def_static("coulomb_viscous", [checked](double F_c, double c) {
              return checked(FrictionLaw::coulomb_viscous(F_c, c), "FrictionLaw.coulomb_viscous"); },
            py::arg("F_c"), py::arg("c") = 0.0, "g = F_c; c: viscous coefficient")
        .def_static("rubber", [checked](double F, double a1, double a2, double lambda_, double c) {
              return checked(FrictionLaw::rubber(F, a1, a2, lambda_, c), "FrictionLaw.rubber"); },
            py::arg("F"), py::arg("a1"), py::arg("a2"), py::arg("lambda_"), py::arg("c") = 0.0,
            "seed 001 eq 2.7: g = F {a1 |w| + a2 (-1 + exp(-lambda |w|)) + 1}")
        .def_static("stribeck", [checked](double F_c, double F_s, double w_s, double delta, double c) {
              return checked(FrictionLaw::stribeck(F_c, F_s, w_s, delta, c), "FrictionLaw.stribeck"); },
            py::arg("F_c"), py::arg("F_s"), py::arg("w_s"), py::arg("delta") = 2.0, py::arg("c") = 0.0,
            "g = F_c + (F_s - F_c) exp(-(|w| / w_s)^delta)")
        .def_static("lugre", [checked](double F_c, double F_s, double w_s, double sigma0, double sigma1, double c,
                                        double delta) {
              return checked(FrictionLaw::lugre(F_c, F_s, w_s, sigma0, sigma1, c, delta), "FrictionLaw.lugre"); },
            py::arg("F_c"), py::arg("F_s"), py::arg("w_s"), py::arg("sigma0"), py::arg("sigma1"), py::arg("c") = 0.0,
            py::arg("delta") = 2.0, "the Stribeck curve as steady state of the bristle state z")
        .def_property_readonly("kind", kind_name)
        .def_readonly("coulomb", &FrictionLaw::coulomb)
        .def_readonly("viscous", &FrictionLaw::viscous)
        .def_readonly("breakaway_level", &FrictionLaw::breakaway_level)
        .def_readonly("stribeck_velocity", &FrictionLaw::stribeck_velocity)
        .def_readonly("stribeck_exponent", &FrictionLaw::stribeck_exponent)
        .def_readonly("a1", &FrictionLaw::a1)
        .def_readonly("a2", &FrictionLaw::a2)
        .def_readonly("lambda_", &FrictionLaw::lambda)
        .def_readonly("sigma0", &FrictionLaw::sigma0)
        .def_readonly("sigma1", &FrictionLaw::sigma1)
        .def_property_readonly("breakaway", &FrictionLaw::breakaway, "g(0): the largest torque held at rest")
        .def("level", [](const FrictionLaw& f, double speed) { return friction_level(f, speed); }, py::arg("speed"),
             "g(speed), speed >= 0")
        .def("torque", [](const FrictionLaw& f, double w) { return friction_torque(f, w); }, py::arg("w"),
             "the sliding torque -g(|w|) sgn(w) - c w (0 at rest but for c w); LuGre: its steady state")
        .def("regularised_torque", [](const FrictionLaw& f, double w, double epsilon) {
              if (!(epsilon > 0)) throw ArgumentError("FrictionLaw.regularised_torque: epsilon = " + std::to_string(epsilon) +
                                                      " (must be > 0)");
              return regularised_friction_torque(f, w, epsilon); },
             py::arg("w"), py::arg("epsilon"), "-g(|w|) tanh(w / epsilon) - c w")
        .def("lugre_bristle_rate", [](const FrictionLaw& f, double w, double z) { return lugre_bristle_rate(f, w, z); },
             py::arg("w"), py::arg("z"), "z' = w - sigma0 |w| z / g(|w|)")
        .def("lugre_torque", [](const FrictionLaw& f, double w, double z) { return lugre_torque(f, w, z); },
             py::arg("w"), py::arg("z"), "-(sigma0 z + sigma1 z' + c w)")
        .def("__repr__", [kind_name](const FrictionLaw& f) {
              return std::string("<flexdyn.FrictionLaw ") + kind_name(f) + ">"; });
  }
  py::class_<CompliantJointParams>(m, "CompliantJointParams",
      "Spring-dashpot, backlash and actuator parameters of one compliant joint (joint frame).")
      .def(py::init<>(), "Zero springs and dampers, gear drive with ratio 1 (set the fields).")
      .def_static("isotropic", &CompliantJointParams::isotropic, py::arg("k_t"), py::arg("c_t"),
                  py::arg("k_r"), py::arg("c_r"), "K_t = k_t I, B_t = c_t I, K_r = k_r I, B_r = c_r I.")
      .def_property("K_t", matrix_field(&CompliantJointParams::K_t), set_matrix_field(&CompliantJointParams::K_t, "K_t"), "translational stiffness 3x3 (N/m)")
      .def_property("B_t", matrix_field(&CompliantJointParams::B_t), set_matrix_field(&CompliantJointParams::B_t, "B_t"), "translational damping 3x3 (N s/m)")
      .def_property("K_r", matrix_field(&CompliantJointParams::K_r), set_matrix_field(&CompliantJointParams::K_r, "K_r"), "rotational stiffness 3x3 (N m/rad)")
      .def_property("B_r", matrix_field(&CompliantJointParams::B_r), set_matrix_field(&CompliantJointParams::B_r, "B_r"), "rotational damping 3x3 (N m s/rad)")
      .def_readwrite("backlash", &CompliantJointParams::backlash, "clearance about the joint axis (rad)")
      .def_property("backlash_law",
          [](const CompliantJointParams& p) {
            return std::string(p.backlash_law == BacklashLaw::PiecewiseLinear ? "piecewise_linear"
                               : p.backlash_law == BacklashLaw::Hertz         ? "hertz"
                                                                              : "continuous_torque");
          },
          [](CompliantJointParams& p, const std::string& s) {
            if (s == "piecewise_linear") p.backlash_law = BacklashLaw::PiecewiseLinear;
            else if (s == "hertz") p.backlash_law = BacklashLaw::Hertz;
            else if (s == "continuous_torque") p.backlash_law = BacklashLaw::ContinuousTorque;
            else throw ArgumentError("backlash_law must be 'piecewise_linear', 'hertz' or 'continuous_torque', not '" + s + "'");
          }, "'piecewise_linear' (seed Fig 7.4), 'hertz' (tooth impact) or 'continuous_torque'")
      .def_readwrite("hertz_stiffness", &CompliantJointParams::hertz_stiffness, "k_h of the Hertz law")
      .def_readwrite("hertz_exponent", &CompliantJointParams::hertz_exponent, "e of the Hertz law (1.5)")
      .def_readwrite("hunt_crossley", &CompliantJointParams::hunt_crossley, "lambda of the Hertz law's damping")
      .def_property("drive",
          [](const CompliantJointParams& p) { return drive_name(p.drive); },
          [](CompliantJointParams& p, const std::string& s) { p.drive = drive_from(s); },
          "'gear' (a rotor through the gear spring), 'direct' (motor torque about the axis) or 'passive'")
      .def_property("rotor_inertia", matrix_field(&CompliantJointParams::rotor_inertia), set_matrix_field(&CompliantJointParams::rotor_inertia, "rotor_inertia"), "3x3 about the rotor centre, joint frame (kg m^2)")
      .def_readwrite("rotor_damping", &CompliantJointParams::rotor_damping, "viscous rotor damping (N m s/rad)")
      .def_readwrite("gear_ratio", &CompliantJointParams::gear_ratio, "N: rotor angle = N x motor-side joint angle")
      .def_readwrite("motor_constant", &CompliantJointParams::motor_constant, "k_m: motor torque per unit command")
      .def_readwrite("kp", &CompliantJointParams::kp, "PD gain k_p (1/rad), seed Fig 8.4")
      .def_readwrite("kv", &CompliantJointParams::kv, "PD gain k_v (s/rad), seed Fig 8.4")
      .def_readwrite("rotor_friction", &CompliantJointParams::rotor_friction,
                     "FrictionLaw on the rotor's speed (gear drive; not LuGre), regularised at zero speed")
      .def_readwrite("joint_friction", &CompliantJointParams::joint_friction,
                     "FrictionLaw in the joint's bearing, on the link's axial rate relative to its parent (not LuGre)")
      .def_readwrite("friction_epsilon", &CompliantJointParams::friction_epsilon,
                     "speed scale (rad/s) of the friction's regularisation sgn(w) -> tanh(w / epsilon); default 1e-3");

  py::class_<CompliantModel> cmodel(m, "CompliantModel",
      "A robot with compliant joints (the exact, finite-rotation formulation): the rigid model plus per-joint "
      "CompliantJointParams. Its configuration q and velocity v are those of the augmented tree (every compliant "
      "link a free body relative to its joint frame, every gear rotor a revolute joint); rigid, prismatic and "
      "floating-base joints mix freely.");
  py::class_<CompliantData> cdata(m, "CompliantData", "Scratch and results of the compliant algorithms for one CompliantModel.");
  cmodel.def(archive_pickle<CompliantModel, &compliant_model_from_archive>());
  cmodel
      .def(py::init([](const Model& rigid, const py::dict& spec) {
             std::vector<bool> is(static_cast<std::size_t>(rigid.njoints), false);
             std::vector<CompliantJointParams> par(static_cast<std::size_t>(rigid.njoints));
             for (const auto& kv : spec) {
               const int j = rigid.joint_id(kv.first.cast<std::string>());
               is[j] = true;
               par[j] = kv.second.cast<CompliantJointParams>();
             }
             return CompliantModel(rigid, is, par);
           }),
           py::arg("rigid"), py::arg("compliance"),
           "compliance: {joint name: CompliantJointParams} for the compliant joints; others stay rigid")
      .def_property_readonly("rigid", [](const CompliantModel& c) { return c.rigid; }, "a copy of the rigid robot")
      .def_property_readonly("augmented", [](const CompliantModel& c) { return c.augmented; },
                             "a copy of the augmented tree the dynamics run on")
      .def_property_readonly("nq", &CompliantModel::nq, "size of q (the augmented tree's)")
      .def_property_readonly("nv", &CompliantModel::nv, "size of v")
      .def_property_readonly("nu", &CompliantModel::nu, "motor inputs: one per rigid dof")
      .def("params", [](const CompliantModel& c, const std::string& joint) {
        const int j = c.rigid.joint_id(joint);
        if (!c.compliant[j]) throw ModelError("joint '" + joint + "' is rigid");
        return c.params[j];
      }, py::arg("joint"), "A copy of a compliant joint's CompliantJointParams.")
      .def_property_readonly("compliant_joints", [](const CompliantModel& c) {
        std::vector<std::string> out;
        for (int i = 1; i < c.rigid.njoints; ++i) if (c.compliant[i]) out.push_back(c.rigid.names[i]);
        return out;
      }, "names of the compliant joints")
      .def_readonly("link_joint", &CompliantModel::link_joint, "per rigid joint: the augmented joint carrying its link")
      .def_readonly("rotor_joint", &CompliantModel::rotor_joint, "per rigid joint: its rotor's augmented joint, or -1")
      .def("create_data", [](const CompliantModel& c) { return CompliantData(c); }, "A new CompliantData.")
      .def("undeformed_configuration",
           [](const CompliantModel& c, const Array& q) {
             return to_array(c.undeformed_configuration(VectorArg(q, "q_rigid", "undeformed_configuration").map()));
           },
           py::arg("q_rigid"), "q with zero deformation at the rigid configuration q_rigid (rotor angles N q).")
      .def("undeformed_velocity",
           [](const CompliantModel& c, const Array& q, const Array& v) {
             return to_array(c.undeformed_velocity(VectorArg(q, "q_rigid", "undeformed_velocity").map(),
                                                   VectorArg(v, "v_rigid", "undeformed_velocity").map()));
           },
           py::arg("q_rigid"), py::arg("v_rigid"), "v with zero deformation rate at the rigid velocity v_rigid.")
      .def("__repr__", [](const CompliantModel& c) {
        int n = 0;
        for (bool b : c.compliant) n += b;
        return "<flexdyn.CompliantModel '" + c.rigid.name + "' nq=" + std::to_string(c.nq()) + " nv=" +
               std::to_string(c.nv()) + " nu=" + std::to_string(c.nu()) + " compliant joints=" + std::to_string(n) + ">";
      });

  cdata
      .def(py::init<const CompliantModel&>(), py::arg("model"))
      .def_property_readonly("tau", [](const CompliantData& d) { return to_array(d.tau); },
                             "generalized forces on the augmented tree of the last call")
      .def_property_readonly("ddq", [](const CompliantData& d) { return to_array(d.data.ddq); },
                             "accelerations of the augmented tree of the last call")
      .def_property_readonly("u", [](const CompliantData& d) { return to_array(d.u); },
                             "motor inputs of the last compliant_inverse_dynamics")
      .def_property_readonly("data", [](const CompliantData& d) { return d.data; }, "a copy of the augmented tree's Data")
      .def("deformation", [](const CompliantData& d, int joint) {
        if (joint < 1 || joint >= static_cast<int>(d.springs.size()))
          throw ArgumentError("deformation: joint index " + std::to_string(joint) + " out of range");
        const auto& s = d.springs[joint];
        return py::dict(py::arg("d") = s.d, py::arg("delta") = s.delta, py::arg("force") = s.force,
                        py::arg("moment") = s.moment, py::arg("potential") = s.potential);
      }, py::arg("joint"), "translational and rotational deformation of a rigid-model joint index, from the last call");

  m.def("compliant_forward_dynamics",
        [](const CompliantModel& c, CompliantData& d, const Array& q, const Array& v, const Array& u) {
          const CompliantArgs a(c, d, q, v, u, "u", "compliant_forward_dynamics");
          return to_array(compliant_forward_dynamics(c, d, a.q.map(), a.v.map(), a.u.map()));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"),
        "Accelerations of the augmented tree (links as free bodies tied by springs, rotors) under motor inputs u "
        "(size nu: rotor torque for gear drive, axial torque for direct drive, joint torque for rigid joints).");
  m.def("compliant_generalized_forces",
        [](const CompliantModel& c, CompliantData& d, const Array& q, const Array& v, const Array& u) {
          const CompliantArgs a(c, d, q, v, u, "u", "compliant_generalized_forces");
          return to_array(compliant_generalized_forces(c, d, a.q.map(), a.v.map(), a.u.map()));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"),
        "Generalized forces of the springs, dampers, backlash, rotor damping and motor inputs on the augmented tree.");
  m.def("compliant_inverse_dynamics",
        [](const CompliantModel& c, CompliantData& d, const Array& q, const Array& v, const Array& qdd) {
          const CompliantArgs a(c, d, q, v, qdd, "qdd_motor", "compliant_inverse_dynamics");
          const VectorXd u = compliant_inverse_dynamics(c, d, a.q.map(), a.v.map(), a.u.map());
          return py::make_tuple(to_array(u), to_array(d.data.ddq));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("qdd_motor"),
        "Motor inputs u (size nu) and accelerations of every augmented coordinate (the links' deformation "
        "accelerations included) when the motors follow the prescribed motor-side accelerations.");
  m.def("sensed_configuration",
        [](const CompliantModel& c, const Array& q) {
          return to_array(sensed_configuration(c, VectorArg(q, "q", "sensed_configuration").map()));
        },
        py::arg("model"), py::arg("q"), "Motor-side joint angles read by the sensors (a rigid-model configuration).");
  m.def("end_effector_error",
        [](const CompliantModel& c, const Array& q, const std::string& frame) {
          const EndEffectorError e = end_effector_error(c, VectorArg(q, "q", "end_effector_error").map(), frame);
          return py::dict(py::arg("actual") = e.actual.homogeneous(), py::arg("sensed") = e.sensed.homogeneous(),
                          py::arg("position") = e.position, py::arg("orientation") = e.orientation);
        },
        py::arg("model"), py::arg("q"), py::arg("frame"),
        "Actual pose of a frame versus the pose the joint-angle sensors report: a dict of actual, sensed (4x4), "
        "position error (m) and orientation error log(R_actual R_sensed^T) (rad), world axes.");
  m.def("compliant_energy",
        [](const CompliantModel& c, CompliantData& d, const Array& q, const Array& v, const Array& u) {
          const CompliantArgs a(c, d, q, v, u, "u", "compliant_energy");
          const CompliantEnergy e = compliant_energy(c, d, a.q.map(), a.v.map(), a.u.map());
          return py::dict(py::arg("kinetic") = e.kinetic, py::arg("gravity") = e.gravity,
                          py::arg("elastic") = e.elastic, py::arg("total") = e.total,
                          py::arg("motor_power") = e.motor_power, py::arg("dissipation") = e.dissipation,
                          py::arg("friction") = e.friction);
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"),
        "Energy balance (J, W): kinetic, gravity, elastic, total; motor_power and dissipation, with "
        "d(total)/dt = motor_power - dissipation.");
  m.def("compliant_forward_dynamics_batch",
        [](const CompliantModel& c, CompliantData& d, const Array& Q, const Array& V, const Array& U, int threads) {
          const char* fn = "compliant_forward_dynamics_batch";
          const Rows3 r(Q, "q", c.nq(), V, "v", c.nv(), U, "u", c.nu(), fn);
          return run_rows(d, r.rows(), c.nv(), thread_count(threads, r.rows(), fn), [&](CompliantData& dk, Eigen::Index k) {
            return compliant_forward_dynamics(c, dk, Rows3::row(r.a, k), Rows3::row(r.b, k), Rows3::row(r.c, k));
          });
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"), py::arg("threads") = 1,
        "Compliant forward dynamics for every row of q, v, u; returns N x nv accelerations. threads: as rnea_batch.");

  // ---- static deflection: one options set and one result for both compliant formulations ----
  py::class_<StaticDeflectionResult>(m, "StaticDeflectionResult",
      "The equilibrium of static_deflection: q (the model's configuration: the augmented q of a CompliantModel, "
      "the state x of a SmallDeformationModel), u (the motor inputs that hold it), iterations, residual (max |r|, "
      "N or N m) and residual_history.")
      .def_property_readonly("q", [](const StaticDeflectionResult& r) { return to_array(r.q); })
      .def_property_readonly("u", [](const StaticDeflectionResult& r) { return to_array(r.u); })
      .def_readonly("iterations", &StaticDeflectionResult::iterations)
      .def_readonly("residual", &StaticDeflectionResult::residual)
      .def_readonly("residual_history", &StaticDeflectionResult::residual_history)
      .def("__repr__", [](const StaticDeflectionResult& r) {
        return "<flexdyn.StaticDeflectionResult iterations=" + std::to_string(r.iterations) +
               " residual=" + py::repr(py::float_(r.residual)).cast<std::string>() + ">";
      });
  const StaticDeflectionOptions defaults;
  m.def("static_deflection",
      [](const CompliantModel& c, const Array& q, const std::string& method, double tol, int max_iter,
         const py::object& frame, const OptionalArray& wrench) {
        StaticDeflectionOptions o;
        o.method = static_deflection_method_from_string(method);
        o.tolerance = tol;
        o.max_iterations = max_iter;
        if (!frame.is_none()) {
          o.frame = frame_index(c.augmented, frame);
          if (wrench.is_none()) throw ArgumentError("static_deflection: a frame needs a wrench (6 numbers, [force; moment])");
          o.wrench = VectorArg(wrench, "wrench", "static_deflection").sized(6).map();
        }
        return static_deflection(c, VectorArg(q, "q_rigid", "static_deflection").map(), o);
      },
      py::arg("model"), py::arg("q_rigid"), py::arg("method") = "newton", py::arg("tolerance") = defaults.tolerance,
      py::arg("max_iterations") = defaults.max_iterations, py::arg("frame") = py::none(), py::arg("wrench") = py::none(),
      "Static equilibrium of the exact model under gravity (and a wrench [force; moment], world axes, at a frame) "
      "with the motor-side configuration held at q_rigid; method 'newton' or 'fixed_point' (the seed's). Returns a "
      "StaticDeflectionResult (q: the augmented configuration).");
}

}  // namespace flexdyn_py
