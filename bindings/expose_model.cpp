// Python bindings of the rigid tree (model/, algorithm/kinematics, jacobian): Model, Data,
// configurations, forward kinematics, frame placements and Jacobians.
#include <Eigen/Eigenvalues>
#include <random>

#include "convert.hpp"
#include "archive_pickle.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

void expose_model(py::module_& m) {
  // both classes first, so that each one's signatures name the other (and so do the stubs)
  py::class_<Model> model(m, "Model", "What the robot is: joints, bodies, frames, gravity (immutable during algorithm calls).");
  py::class_<Data> data(m, "Data", "Scratch space and results of the rigid algorithms for one Model (one per thread).");
  // per-coordinate limits and joint properties (URDF <limit> and <dynamics>), sizes nq or nv
  auto limits = [&model](const char* name, VectorXd Model::*member, bool per_q, const char* doc) {
    model.def_property(name, [member](const Model& mo) { return to_array(mo.*member); },
        [member, name, per_q](Model& mo, const Array& x) {
          const std::string fn = std::string("Model.") + name;
          const VectorArg val(x, name, fn.c_str());
          val.sized(per_q ? mo.nq : mo.nv);
          mo.*member = val.map();
        }, doc);
  };
  limits("lower_position_limit", &Model::lower_position_limit, true, "per coordinate of q (-inf: none)");
  limits("upper_position_limit", &Model::upper_position_limit, true, "per coordinate of q (inf: none)");
  limits("velocity_limit", &Model::velocity_limit, false, "per coordinate of v (inf: none)");
  limits("effort_limit", &Model::effort_limit, false, "per coordinate of v (inf: none)");
  limits("damping", &Model::damping, false, "URDF <dynamics damping>, per coordinate of v");
  limits("friction", &Model::friction, false, "URDF <dynamics friction>, per coordinate of v");
  model.def_property("armature", [](const Model& mo) { return to_array(mo.armature); },
      [](Model& mo, const Array& x) {
        const VectorArg val(x, "armature", "Model.armature");
        val.sized(mo.nv);
        for (Eigen::Index k = 0; k < val.size(); ++k)
          if (val.map()[k] < 0)
            throw ArgumentError("Model.armature: entry " + std::to_string(k) + " is " + std::to_string(val.map()[k]) +
                                "; a reflected rotor inertia must be >= 0");
        mo.armature = val.map();
      },
      "per coordinate of v (default 0): a geared rotor's reflected inertia N^2 I_a, added to the diagonal of M "
      "by crba, rnea (armature * a) and aba, as Pinocchio's model.armature");
  model.def(archive_pickle<Model, &model_from_archive>());
  model
      .def(py::init<>())
      .def_readonly("nq", &Model::nq)
      .def_readonly("nv", &Model::nv)
      .def_readonly("njoints", &Model::njoints, "number of joints including the universe (joint 0)")
      .def_property_readonly("nframes", &Model::nframes)
      .def_readwrite("name", &Model::name)
      .def_property_readonly("joint_names", [](const Model& mo) {
        return std::vector<std::string>(mo.names.begin() + 1, mo.names.end());
      }, "names of the moving joints, in model order (the universe is joint 0 and not listed)")
      .def_property_readonly("frame_names", [](const Model& mo) {
        std::vector<std::string> out;
        for (const auto& f : mo.frames) out.push_back(f.name);
        return out;
      })
      .def_property_readonly("frame_types", [](const Model& mo) {
        std::vector<std::string> out;
        for (const auto& f : mo.frames) out.push_back(frame_type_name(f.type));
        return out;
      })
      .def_property_readonly("frame_parents", [](const Model& mo) {
        std::vector<int> out;
        for (const auto& f : mo.frames) out.push_back(f.parent_joint);
        return out;
      }, "parent joint index of every frame")
      .def_property_readonly("joint_types", [](const Model& mo) {
        std::vector<std::string> out;
        for (int i = 1; i < mo.njoints; ++i) out.push_back(joint_type_name(mo.joints[i].type));
        return out;
      })
      .def_property_readonly("joint_axes", [](const Model& mo) {
        std::vector<Eigen::Vector3d> out;
        for (int i = 1; i < mo.njoints; ++i) out.push_back(mo.joints[i].axis);
        return out;
      }, "unit axis of every moving joint in its joint frame (free flyers: unused)")
      .def_readonly("parents", &Model::parents, "parent joint index of every joint (joint 0: universe)")
      .def_property_readonly("idx_q", [](const Model& mo) {
        std::vector<int> out;
        for (int i = 1; i < mo.njoints; ++i) out.push_back(mo.joints[i].idx_q);
        return out;
      })
      .def_property_readonly("idx_v", [](const Model& mo) {
        std::vector<int> out;
        for (int i = 1; i < mo.njoints; ++i) out.push_back(mo.joints[i].idx_v);
        return out;
      })
      .def_property("gravity",
          [](const Model& mo) { return Eigen::Vector3d(mo.gravity.head<3>()); },
          [](Model& mo, const Array& x) {
            const VectorArg g(x, "gravity", "Model.gravity");
            g.sized(3);
            mo.gravity.head<3>() = g.map();
            mo.gravity.tail<3>().setZero();
          },
          "gravity acceleration in the world frame (m/s^2), default (0, 0, -9.81)")
      .def_property_readonly("warnings", [](const Model& mo) { return mo.warnings; },
          "what the loader accepted but you should read (e.g. physically inconsistent URDF inertias), "
          "one message per item naming file, line, link and values")
      .def("create_data", [](const Model& mo) { return Data(mo); }, "A new Data for this model.")
      .def("joint_id", &Model::joint_id, py::arg("name"), "Joint index by name (ModelError if there is none).")
      .def("frame_id", [](const Model& mo, const std::string& n) { return mo.frame_id(n, FrameType::Body); },
           py::arg("name"), "frame index by name (a body frame wins when a joint has the same name)")
      .def("body_mass", [](const Model& mo, int j) { mo.check_joint_index(j, "body_mass"); return mo.inertias[j].mass; },
           py::arg("joint"), "Mass (kg) of the body carried by joint j.")
      .def("body_com", [](const Model& mo, int j) -> Eigen::Vector3d { mo.check_joint_index(j, "body_com"); return mo.inertias[j].com; },
           py::arg("joint"), "Centre of mass of the body carried by joint j, in its joint frame.")
      .def("body_inertia", [](const Model& mo, int j) {
        mo.check_joint_index(j, "body_inertia");
        return mo.inertias[j].matrix();
      }, py::arg("joint"), "6x6 spatial inertia of the body carried by joint j, in its joint frame")
      .def("add_joint",
          [](Model& mo, int parent, const std::string& type, const OptionalArray& axis, const OptionalArray& placement,
             const std::string& name) {
            const char* fn = "Model.add_joint";
            const JointType t = joint_type_from(type);
            const Eigen::Vector3d a = axis.is_none() ? Eigen::Vector3d::UnitZ() : vector3(axis.obj, "axis", fn);
            const Eigen::Matrix4d T = placement.is_none() ? Eigen::Matrix4d::Identity() : matrix4(placement.obj, "placement", fn);
            return mo.add_joint(parent, JointModelTpl<double>::make(t, a), se3_from_matrix(T, "add_joint"), name);
          },
          py::arg("parent"), py::arg("type"), py::arg("axis") = py::none(), py::arg("placement") = py::none(),
          py::kw_only(), py::arg("name"),
          "Adds a joint under joint `parent` placed at `placement` (4x4) in the parent joint frame; returns its index.")
      .def("append_body",
          [](Model& mo, int joint, double mass, const Array& com_, const Array& I_, const OptionalArray& placement_) {
            const char* fn = "Model.append_body";
            const Eigen::Vector3d com = vector3(com_.obj, "com", fn, false);  // NaN: the ModelError of Inertia
            const Eigen::Matrix3d I = matrix3(I_.obj, "inertia", fn);
            const Eigen::Matrix4d placement =
                placement_.is_none() ? Eigen::Matrix4d::Identity() : matrix4(placement_.obj, "placement", fn);
            if (!(mass >= 0) || !std::isfinite(mass))
              throw ModelError("append_body: mass must be finite and >= 0, got " + std::to_string(mass));
            if ((I - I.transpose()).norm() > 1e-9 * (1 + I.norm()))
              throw ModelError("append_body: rotational inertia is not symmetric");
            const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
            if (ev[0] < -1e-12 * (1 + ev.cwiseAbs().maxCoeff()))
              throw ModelError("append_body: rotational inertia is not positive semi-definite");
            if (ev[0] + ev[1] < ev[2] * (1 - 1e-9) - 1e-15)
              throw ModelError("append_body: rotational inertia violates the triangle inequality");
            mo.append_body(joint, Inertia(mass, com, I), se3_from_matrix(placement, "append_body"));
          },
          py::arg("joint"), py::arg("mass"), py::arg("com"), py::arg("inertia"), py::arg("placement") = py::none(),
          "Rigidly attaches a body (mass, centre of mass, 3x3 inertia about the CoM) to a joint.")
      .def("add_frame",
          [](Model& mo, const std::string& name, int joint, const OptionalArray& placement_) {
            const Eigen::Matrix4d placement = placement_.is_none() ? Eigen::Matrix4d::Identity()
                                                                   : matrix4(placement_.obj, "placement", "Model.add_frame");
            FrameTpl<double> f;
            f.name = name;
            f.parent_joint = joint;
            f.placement = se3_from_matrix(placement, "add_frame");
            f.type = FrameType::Operational;
            return mo.add_frame(f);
          },
          py::arg("name"), py::arg("joint"), py::arg("placement") = py::none(),
          "Adds an operational frame on joint `joint`, placed at `placement` (4x4) in its joint frame; returns its index.")
      .def("__repr__", [](const Model& mo) {
        return "<flexdyn.Model '" + mo.name + "' nq=" + std::to_string(mo.nq) + " nv=" +
               std::to_string(mo.nv) + " joints=" + std::to_string(mo.njoints - 1) + ">";
      });

  data
      .def(py::init<const Model&>(), py::arg("model"))
      .def_property_readonly("tau", [](const Data& d) { return d.tau; }, "joint torques of the last rnea")
      .def_property_readonly("ddq", [](const Data& d) { return d.ddq; }, "joint accelerations of the last aba")
      .def_property_readonly("M", [](const Data& d) { return d.M; }, "mass matrix of the last crba")
      .def_property_readonly("nle", [](const Data& d) { return d.nle; })
      .def_property_readonly("g", [](const Data& d) { return d.g; })
      .def_property_readonly("J", [](const Data& d) { return d.J; }, "world-frame joint Jacobians of the last compute_joint_jacobians")
      .def_property_readonly("oMi", [](const Data& d) {
        std::vector<Eigen::Matrix4d> out;
        for (const auto& X : d.oMi) out.push_back(X.homogeneous());
        return out;
      }, "world placement (4x4) of every joint frame, from the last forward_kinematics")
      .def_property_readonly("oMf", [](const Data& d) {
        std::vector<Eigen::Matrix4d> out;
        for (const auto& X : d.oMf) out.push_back(X.homogeneous());
        return out;
      }, "world placement (4x4) of every frame, from the last forward_kinematics")
      .def_property_readonly("v", [](const Data& d) {
        MatrixXd out(d.v.size(), 6);
        for (std::size_t i = 0; i < d.v.size(); ++i) out.row(i) = d.v[i].transpose();
        return out;
      }, "spatial velocity [v; w] of every joint frame, in that frame (njoints x 6)")
      .def_property_readonly("a", [](const Data& d) {
        MatrixXd out(d.a.size(), 6);
        for (std::size_t i = 0; i < d.a.size(); ++i) out.row(i) = d.a[i].transpose();
        return out;
      }, "spatial acceleration (without gravity) of every joint frame, in that frame (njoints x 6), "
         "from forward_kinematics(model, data, q, v, a)");

  m.def("forward_kinematics",
      [](const Model& mo, Data& d, const Array& q_, const OptionalArray& v, const OptionalArray& a) {
        const char* fn = "forward_kinematics";
        check_data(mo, d, fn);
        const VectorXd q = configuration(mo, q_.obj, fn).map();
        if (v.is_none() && !a.is_none()) throw ArgumentError("forward_kinematics: an acceleration a needs a velocity v");
        if (v.is_none()) forward_kinematics(mo, d, q);
        else if (a.is_none()) forward_kinematics(mo, d, q, VectorArg(v, "v", fn).map());
        else forward_kinematics(mo, d, q, VectorArg(v, "v", fn).map(), VectorArg(a, "a", fn).map());
        update_frame_placements(mo, d);
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(), py::arg("a") = py::none(),
      "Placements of all joints and frames (data.oMi, data.oMf); with v (and a), velocities (and accelerations).");
  m.def("frame_placement",
      [](const Model& mo, Data& d, const py::object& frame) -> Eigen::Matrix4d {
        check_data(mo, d, "frame_placement");
        return update_frame_placement(mo, d, frame_index(mo, frame)).homogeneous();
      },
      py::arg("model"), py::arg("data"), py::arg("frame"),
      "World placement (4x4) of a frame (name or index) from the last forward_kinematics.");
  m.def("compute_joint_jacobians",
        [](const Model& mo, Data& d, const Array& q) {
          check_data(mo, d, "compute_joint_jacobians");
          return to_array(compute_joint_jacobians(mo, d, configuration(mo, q.obj, "compute_joint_jacobians").map()));
        },
        py::arg("model"), py::arg("data"), py::arg("q"),
        "World-frame Jacobians of every joint (6 x nv, data.J), after forward kinematics at q.");
  m.def("frame_jacobian",
      [](const Model& mo, Data& d, const Array& q, const py::object& frame, const std::string& reference) {
        check_data(mo, d, "frame_jacobian");
        const int id = frame_index(mo, frame);
        const ReferenceFrame ref = reference_from(reference);
        compute_joint_jacobians(mo, d, configuration(mo, q.obj, "frame_jacobian").map());
        MatrixXd J(6, mo.nv);
        frame_jacobian(mo, d, id, ref, J);
        return to_array(J);
      },
      py::arg("model"), py::arg("data"), py::arg("q"), py::arg("frame"), py::arg("reference") = "world",
      "6 x nv Jacobian of a frame, rows [linear; angular]. reference: 'world' (spatial velocity at the "
      "world origin, world axes), 'local' (frame origin, frame axes) or 'local_world_aligned' (frame "
      "origin, world axes).");
  m.def("neutral", [](const Model& mo) { return to_array(neutral(mo)); }, py::arg("model"),
        "The neutral configuration: zero angles, unit quaternions, (cos, sin) = (1, 0).");
  m.def("random_configuration",
      [](const Model& mo, const py::object& seed) {
        static std::mt19937 shared_rng(5489u);
        if (seed.is_none()) return to_array(random_configuration(mo, shared_rng));
        if (!py::isinstance<py::int_>(seed) || seed.cast<py::int_>() < py::int_(0) ||
            seed.cast<py::int_>() > py::int_(0xFFFFFFFFu))
          throw ArgumentError("random_configuration: seed must be an int in [0, 2**32)");
        std::mt19937 rng(seed.cast<unsigned>());
        return to_array(random_configuration(mo, rng));
      },
      py::arg("model"), py::arg("seed") = py::none(),
      "A configuration drawn within the position limits (unbounded coordinates in [-pi, pi], random unit "
      "quaternions); seed: an int in [0, 2**32) for a reproducible draw.");
  m.def("integrate",
        [](const Model& mo, const Array& q, const Array& v) {
          const VectorArg vv(v, "v", "integrate");
          vv.sized(mo.nv);
          return to_array(integrate(mo, configuration(mo, q.obj, "integrate").map(), vv.map()));
        },
        py::arg("model"), py::arg("q"), py::arg("v"), "q (+) v: the configuration after moving with velocity v for unit time.");
  m.def("normalize",
        [](const Model& mo, const Array& q) {
          const VectorArg qq(q, "q", "normalize");
          qq.sized(mo.nq);
          VectorXd out = qq.map();
          normalize(mo, out);
          return to_array(out);
        },
        py::arg("model"), py::arg("q"), "q with its quaternions and (cos, sin) pairs scaled back to unit norm.");
}

}  // namespace flexdyn_py
