// Python bindings of the compliant closed-link model (closed_chain/closed_link_*): the joint graph,
// its state and data, the dynamics of seed ch. 9, energy and frame placements.
#include "convert.hpp"
#include "archive_pickle.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

/// An item (link, joint, frame) of a closed-link model given by name or index in [0, count).
int graph_item(const py::handle& x, const char* what, int count, int (ClosedLinkModel::*by_name)(const std::string&) const,
               const ClosedLinkModel& mo, const std::string& fn) {
  if (py::isinstance<py::str>(x)) {
    const std::string n = x.cast<std::string>();
    const int i = (mo.*by_name)(n);
    if (i < 0) throw ModelError(fn + ": no " + what + " named '" + n + "'");
    return i;
  }
  if (!py::isinstance<py::int_>(x))
    throw ArgumentError(fn + ": a " + what + " must be a name (str) or index (int), got " +
                        py::str(py::type::of(x)).cast<std::string>());
  const py::int_ idx = x.cast<py::int_>();
  if (idx < py::int_(0) || idx >= py::int_(count))
    throw ArgumentError(fn + ": " + what + " index " + py::repr(idx).cast<std::string>() + " out of range [0, " +
                        std::to_string(count) + ")");
  return idx.cast<int>();
}

int closed_link_arg(const ClosedLinkModel& mo, const py::handle& link, const std::string& fn) {
  return graph_item(link, "link", mo.nlinks() + 1, &ClosedLinkModel::link_index, mo, fn);
}
int closed_joint_arg(const ClosedLinkModel& mo, const py::handle& joint, const std::string& fn) {
  return graph_item(joint, "joint", mo.njoints(), &ClosedLinkModel::joint_index, mo, fn);
}
int closed_frame_arg(const ClosedLinkModel& mo, const py::handle& frame, const std::string& fn) {
  return graph_item(frame, "frame", static_cast<int>(mo.frames.size()), &ClosedLinkModel::frame_index, mo, fn);
}

/// The state was made for this model (sizes) and is finite.
void check_closed_state(const ClosedLinkModel& mo, const ClosedLinkState& x, const std::string& fn) {
  const auto L = static_cast<std::size_t>(mo.nlinks() + 1);
  if (x.r.size() != L || x.v.size() != L || x.w.size() != L || x.R.size() != L || x.theta.size() != mo.nrotors ||
      x.theta_dot.size() != mo.nrotors)
    throw ArgumentError(fn + ": the state does not match the model (" + std::to_string(mo.nlinks()) + " links, " +
                        std::to_string(mo.nrotors) + " rotors; the state has " + std::to_string(x.r.size() - 1) +
                        " links, " + std::to_string(x.theta.size()) + " rotors): use ClosedLinkState(model)");
  for (std::size_t i = 1; i < L; ++i)
    if (!x.r[i].allFinite() || !x.v[i].allFinite() || !x.w[i].allFinite() || !x.R[i].allFinite())
      throw ArgumentError(fn + ": the state of link '" + mo.links[i].name + "' has non-finite entries");
  if (!x.theta.allFinite() || !x.theta_dot.allFinite())
    throw ArgumentError(fn + ": the rotor angles or rates have non-finite entries");
}

void check_closed_data(const ClosedLinkModel& mo, const ClosedLinkData& d, const std::string& fn) {
  if (d.force.size() != static_cast<std::size_t>(mo.nlinks() + 1) || d.d.size() != static_cast<std::size_t>(mo.njoints()) ||
      d.theta_ddot.size() != mo.nrotors)
    throw ArgumentError(fn + ": data was not created for this model (use ClosedLinkData(model))");
}

namespace {

/// Numpy views of the per-link vectors (or 3x3 matrices) of a state; `base` keeps the state alive.
template <typename T>
py::list link_views(AlignedVector<T>& items, const py::handle& base) {
  py::list out;
  for (auto& item : items) {
    if (T::ColsAtCompileTime == 1)
      out.append(py::array_t<double>({py::ssize_t(3)}, {py::ssize_t(sizeof(double))}, item.data(), base));
    else  // column-major 3x3
      out.append(py::array_t<double>({py::ssize_t(3), py::ssize_t(3)},
                                     {py::ssize_t(sizeof(double)), py::ssize_t(3 * sizeof(double))}, item.data(), base));
  }
  return out;
}

/// Assigns a sequence of L + 1 three-vectors to the per-link vectors in place (the views stay valid).
/// (A sequence of L + 1 three-vectors, or any (L + 1, 3) array argument.)
void set_link_vectors(AlignedVector<Eigen::Vector3d>& items, const Array& val, const char* name) {
  const std::string fn = std::string("ClosedLinkState.") + name;
  const MatrixArg rows(val, name, fn.c_str());
  rows.shaped(static_cast<Eigen::Index>(items.size()), 3);
  if (!rows.map().allFinite()) throw ArgumentError(fn + ": " + name + " has non-finite entries");
  for (std::size_t i = 0; i < items.size(); ++i) items[i] = rows.map().row(static_cast<Eigen::Index>(i)).transpose();
}

/// (A sequence of L + 1 rotation matrices, or any (L + 1, 3, 3) array argument.)
void set_link_rotations(AlignedVector<Eigen::Matrix3d>& items, const Array& val) {
  const std::string fn = "ClosedLinkState.R";
  const py::array R = float64_array(val.obj, "R", fn.c_str(), 3);
  const auto L = static_cast<py::ssize_t>(items.size());
  if (R.shape(0) != L || R.shape(1) != 3 || R.shape(2) != 3)
    throw ArgumentError(fn + ": R must have shape (" + std::to_string(L) + ", 3, 3) (the base and every link), got (" +
                        std::to_string(R.shape(0)) + ", " + std::to_string(R.shape(1)) + ", " +
                        std::to_string(R.shape(2)) + ")");
  const auto* data = static_cast<const double*>(R.data());
  AlignedVector<Eigen::Matrix3d> tmp(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Eigen::Matrix3d M = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data + 9 * i);
    if (!M.allFinite() || (M.transpose() * M - Eigen::Matrix3d::Identity()).norm() > 1e-6 || M.determinant() < 0)
      throw ArgumentError(fn + ": R entry " + std::to_string(i) + " is not a rotation matrix");
    tmp[i] = M;
  }
  for (std::size_t i = 0; i < items.size(); ++i) items[i] = tmp[i];
}

/// Rows of per-link (or per-joint) 3-vectors as an (n, 3) array.
MatrixXd stack3(const AlignedVector<Eigen::Vector3d>& items) {
  MatrixXd out(static_cast<Eigen::Index>(items.size()), 3);
  for (std::size_t i = 0; i < items.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = items[i].transpose();
  return out;
}


}  // namespace

void expose_closed_chain(py::module_& m) {
  py::class_<ClosedLinkBody>(m, "ClosedLinkBody", "A link of a ClosedLinkModel (read-only copy).")
      .def_property_readonly("name", [](const ClosedLinkBody& b) { return b.name; })
      .def_property_readonly("mass", [](const ClosedLinkBody& b) { return b.mass; })
      .def_property_readonly("inertia", [](const ClosedLinkBody& b) -> Eigen::Matrix3d { return b.inertia; },
                             "3x3 inertia about the centre of mass, link (centre-of-mass) frame")
      .def("__repr__", [](const ClosedLinkBody& b) {
        return "<flexdyn.ClosedLinkBody '" + b.name + "' mass=" + py::repr(py::float_(b.mass)).cast<std::string>() + ">";
      });
  py::class_<ClosedLinkJoint>(m, "ClosedLinkJoint",
      "A joint of a ClosedLinkModel (read-only copy): links ir (nearer the base) and it, its frame on each side "
      "(4x4, in the link's centre-of-mass frame), axis and compliance parameters.")
      .def_property_readonly("name", [](const ClosedLinkJoint& j) { return j.name; })
      .def_property_readonly("ir", [](const ClosedLinkJoint& j) { return j.ir; }, "link on the base side")
      .def_property_readonly("it", [](const ClosedLinkJoint& j) { return j.it; }, "link on the end-effector side")
      .def_property_readonly("frame_ir", [](const ClosedLinkJoint& j) -> Eigen::Matrix4d { return j.frame_ir.homogeneous(); },
                             "joint frame (4x4) in link ir's centre-of-mass frame")
      .def_property_readonly("frame_it", [](const ClosedLinkJoint& j) -> Eigen::Matrix4d { return j.frame_it.homogeneous(); },
                             "joint frame (4x4) in link it's centre-of-mass frame")
      .def_property_readonly("axis", [](const ClosedLinkJoint& j) -> Eigen::Vector3d { return j.axis; })
      .def_property_readonly("params", [](const ClosedLinkJoint& j) { return j.params; }, "a copy of its CompliantJointParams")
      .def_property_readonly("drive", [](const ClosedLinkJoint& j) {
        return std::string(j.params.drive == DriveType::Gear ? "gear" : j.params.drive == DriveType::Direct ? "direct" : "passive");
      })
      .def_property_readonly("active", &ClosedLinkJoint::active, "gear-driven (has a rotor state)")
      .def("__repr__", [](const ClosedLinkJoint& j) {
        return "<flexdyn.ClosedLinkJoint '" + j.name + "' ir=" + std::to_string(j.ir) + " it=" + std::to_string(j.it) + ">";
      });
  py::class_<ClosedLinkFrame>(m, "ClosedLinkFrame", "A named frame on a link of a ClosedLinkModel (read-only copy).")
      .def_property_readonly("name", [](const ClosedLinkFrame& f) { return f.name; })
      .def_property_readonly("link", [](const ClosedLinkFrame& f) { return f.link; })
      .def_property_readonly("placement", [](const ClosedLinkFrame& f) -> Eigen::Matrix4d { return f.placement.homogeneous(); },
                             "4x4 placement in the link's centre-of-mass frame")
      .def("__repr__", [](const ClosedLinkFrame& f) {
        return "<flexdyn.ClosedLinkFrame '" + f.name + "' link=" + std::to_string(f.link) + ">";
      });

  py::class_<ClosedLinkModel>(m, "ClosedLinkModel",
      "A robot whose links and joints form a graph (parallel and closed-link manipulators, seed ch. 9). Link 0 is "
      "the base; every joint joins link ir (nearer the base) and link it, and is a 6-DOF spring-dashpot.")
      .def(py::init<>())
      .def(archive_pickle<ClosedLinkModel, &closed_link_model_from_archive>())
      .def_readwrite("name", &ClosedLinkModel::name)
      .def_property("gravity", [](const ClosedLinkModel& mo) -> Eigen::Vector3d { return mo.gravity; },
          [](ClosedLinkModel& mo, const Array& x) {
            mo.gravity = vector3(x.obj, "gravity", "ClosedLinkModel.gravity");
          }, "gravity acceleration in the world frame (m/s^2), default (0, 0, -9.81)")
      .def_property_readonly("nlinks", &ClosedLinkModel::nlinks, "number of links without the base")
      .def_property_readonly("njoints", &ClosedLinkModel::njoints)
      .def_property_readonly("nframes", [](const ClosedLinkModel& mo) { return static_cast<int>(mo.frames.size()); })
      .def_property_readonly("nrotors", [](const ClosedLinkModel& mo) { return mo.nrotors; }, "gear-driven joints")
      .def_property_readonly("nq", &ClosedLinkModel::nq, "size of the configuration q: 7 nlinks + nrotors")
      .def_property_readonly("nv", &ClosedLinkModel::nv, "size of the velocity v: 6 nlinks + nrotors")
      .def_property_readonly("nu", &ClosedLinkModel::nu, "motor inputs: one per gear or direct-drive joint")
      .def_property_readonly("ninputs", [](const ClosedLinkModel& mo) { return mo.ninputs; }, "gear and direct-drive joints")
      .def_property_readonly("links", [](const ClosedLinkModel& mo) { return mo.links; },
                             "ClosedLinkBody of every link, index 0 = the base")
      .def_property_readonly("joints", [](const ClosedLinkModel& mo) { return mo.joints; })
      .def_property_readonly("frames", [](const ClosedLinkModel& mo) { return mo.frames; })
      .def_property_readonly("link_names", [](const ClosedLinkModel& mo) {
        std::vector<std::string> out;
        for (const auto& l : mo.links) out.push_back(l.name);
        return out;
      }, "index 0 = the base")
      .def_property_readonly("joint_names", [](const ClosedLinkModel& mo) {
        std::vector<std::string> out;
        for (const auto& j : mo.joints) out.push_back(j.name);
        return out;
      })
      .def_property_readonly("frame_names", [](const ClosedLinkModel& mo) {
        std::vector<std::string> out;
        for (const auto& f : mo.frames) out.push_back(f.name);
        return out;
      })
      .def_property_readonly("plus", [](const ClosedLinkModel& mo) { return mo.plus; },
                             "+i per link: the joints where link i is the ir side (joint indices)")
      .def_property_readonly("minus", [](const ClosedLinkModel& mo) { return mo.minus; },
                             "-i per link: the joints where link i is the it side (joint indices)")
      .def_property_readonly("rotor", [](const ClosedLinkModel& mo) { return mo.rotor; },
                             "per joint: index of its rotor state (gear drive) or -1")
      .def_property_readonly("input", [](const ClosedLinkModel& mo) { return mo.input; },
                             "per joint: index of its motor input (gear and direct drive) or -1")
      .def("link_index", [](const ClosedLinkModel& mo, const std::string& n) {
            const int i = mo.link_index(n);
            if (i < 0) throw ModelError("no link named '" + n + "'");
            return i;
          }, py::arg("name"))
      .def("joint_index", [](const ClosedLinkModel& mo, const std::string& n) {
            const int j = mo.joint_index(n);
            if (j < 0) throw ArgumentError("no joint named '" + n + "'");
            return j;
          }, py::arg("name"))
      .def("frame_index", [](const ClosedLinkModel& mo, const std::string& n) {
            const int f = mo.frame_index(n);
            if (f < 0) throw ArgumentError("no frame named '" + n + "'");
            return f;
          }, py::arg("name"))
      .def("com", [](const ClosedLinkModel& mo, const py::object& link) -> Eigen::Vector3d {
            return mo.com(closed_link_arg(mo, link, "ClosedLinkModel.com"));
          }, py::arg("link"), "centre of mass of a link (name or index) in the frame it was given in (add_link)")
      .def("add_link",
          [](ClosedLinkModel& mo, const std::string& name, double mass, const Array& com, const Array& I) {
            const std::string fn = "ClosedLinkModel.add_link";
            return mo.add_link(name, mass, vector3(com.obj, "com", fn), matrix3(I.obj, "inertia", fn));
          },
          py::arg("name"), py::arg("mass"), py::arg("com"), py::arg("inertia"),
          "Adds a link of `mass` with its centre of mass at `com` and 3x3 inertia about it, both in the frame the "
          "joints will be placed in; returns its index (1, 2, ...).")
      .def("add_joint",
          [](ClosedLinkModel& mo, const std::string& name, const py::object& ir, const py::object& it,
             const OptionalArray& placement_ir_, const OptionalArray& placement_it_,
             const CompliantJointParams& params, const OptionalArray& axis_) {
            const std::string fn = "ClosedLinkModel.add_joint";
            const Eigen::Matrix4d placement_ir =
                placement_ir_.is_none() ? Eigen::Matrix4d::Identity() : matrix4(placement_ir_.obj, "placement_ir", fn);
            const Eigen::Matrix4d placement_it =
                placement_it_.is_none() ? Eigen::Matrix4d::Identity() : matrix4(placement_it_.obj, "placement_it", fn);
            const Eigen::Vector3d axis = axis_.is_none() ? Eigen::Vector3d::UnitZ() : vector3(axis_.obj, "axis", fn);
            const int a = py::isinstance<py::int_>(ir) ? ir.cast<int>() : closed_link_arg(mo, ir, fn);
            const int b = py::isinstance<py::int_>(it) ? it.cast<int>() : closed_link_arg(mo, it, fn);
            return mo.add_joint(name, a, b, se3_from_matrix(placement_ir, "add_joint (placement_ir)"),
                                se3_from_matrix(placement_it, "add_joint (placement_it)"), params, axis);
          },
          py::arg("name"), py::arg("ir"), py::arg("it"), py::arg("placement_ir") = py::none(),
          py::arg("placement_it") = py::none(), py::kw_only(), py::arg("params"), py::arg("axis") = py::none(),
          "Adds a joint between links ir (nearer the base) and it (index or name); the placements (4x4) are in the "
          "frames the links were given in. params: CompliantJointParams (springs, dampers, drive, rotor). Returns "
          "its index.")
      .def("add_frame",
          [](ClosedLinkModel& mo, const std::string& name, const py::object& link, const OptionalArray& placement_) {
            const Eigen::Matrix4d placement = placement_.is_none() ? Eigen::Matrix4d::Identity()
                                                                   : matrix4(placement_.obj, "placement", "ClosedLinkModel.add_frame");
            const int l = py::isinstance<py::int_>(link) ? link.cast<int>()
                                                        : closed_link_arg(mo, link, "ClosedLinkModel.add_frame");
            return mo.add_frame(name, l, se3_from_matrix(placement, "add_frame"));
          },
          py::arg("name"), py::arg("link"), py::arg("placement") = py::none(),
          "Adds a named frame on a link (index or name), placed in the frame the link was given in.")
      .def("validate", &ClosedLinkModel::validate,
           "Raises ModelError naming the first link not connected to the base through the joints.")
      .def("__repr__", [](const ClosedLinkModel& mo) {
        return "<flexdyn.ClosedLinkModel '" + mo.name + "' links=" + std::to_string(mo.nlinks()) +
               " joints=" + std::to_string(mo.njoints()) + " rotors=" + std::to_string(mo.nrotors) + ">";
      });

  py::class_<ClosedLinkState>(m, "ClosedLinkState",
      "State of the compliant closed-link model. Per link (index 0, the base, is ignored): centre-of-mass position "
      "r and velocity v (world), orientation R (world) and angular velocity w (link frame); per rotor its angle "
      "theta and rate theta_dot. The list entries are numpy views into the state (x.r[1][2] = 0.5 writes through); "
      "assigning a whole list copies it in.")
      .def(py::init<const ClosedLinkModel&>(), py::arg("model"), "the model at rest: every link at the origin, R = I")
      .def_property("r", [](py::object self) { return link_views(self.cast<ClosedLinkState&>().r, self); },
                    [](ClosedLinkState& x, const Array& val) { set_link_vectors(x.r, val, "r"); })
      .def_property("v", [](py::object self) { return link_views(self.cast<ClosedLinkState&>().v, self); },
                    [](ClosedLinkState& x, const Array& val) { set_link_vectors(x.v, val, "v"); })
      .def_property("w", [](py::object self) { return link_views(self.cast<ClosedLinkState&>().w, self); },
                    [](ClosedLinkState& x, const Array& val) { set_link_vectors(x.w, val, "w"); })
      .def_property("R", [](py::object self) { return link_views(self.cast<ClosedLinkState&>().R, self); },
                    [](ClosedLinkState& x, const Array& val) { set_link_rotations(x.R, val); })
      .def_property("theta",
          [](py::object self) {
            VectorXd& t = self.cast<ClosedLinkState&>().theta;
            return py::array_t<double>({py::ssize_t(t.size())}, {py::ssize_t(sizeof(double))}, t.data(), self);
          },
          [](ClosedLinkState& x, const Array& val) {
            x.theta = sized_vector(val.obj, "theta", x.theta.size(), "ClosedLinkState.theta");
          }, "rotor angles (one per gear-driven joint)")
      .def_property("theta_dot",
          [](py::object self) {
            VectorXd& t = self.cast<ClosedLinkState&>().theta_dot;
            return py::array_t<double>({py::ssize_t(t.size())}, {py::ssize_t(sizeof(double))}, t.data(), self);
          },
          [](ClosedLinkState& x, const Array& val) {
            x.theta_dot = sized_vector(val.obj, "theta_dot", x.theta_dot.size(), "ClosedLinkState.theta_dot");
          }, "rotor rates")
      .def_property_readonly("nlinks", [](const ClosedLinkState& x) { return static_cast<int>(x.r.size()) - 1; })
      .def("copy", [](const ClosedLinkState& x) { return ClosedLinkState(x); })
      .def("__copy__", [](const ClosedLinkState& x) { return ClosedLinkState(x); })
      .def("__deepcopy__", [](const ClosedLinkState& x, const py::object&) { return ClosedLinkState(x); }, py::arg("memo"))
      .def("__repr__", [](const ClosedLinkState& x) {
        return "<flexdyn.ClosedLinkState links=" + std::to_string(x.r.size() - 1) +
               " rotors=" + std::to_string(x.theta.size()) + ">";
      });

  py::class_<ClosedLinkData>(m, "ClosedLinkData",
      "Results of closed_link_dynamics: per link (rows, index 0 = the base) force (world, without gravity), moment "
      "about the centre of mass (link frame), v_dot (world), w_dot (link frame); per joint d, delta (rows), "
      "joint_angle, potential (J), dissipation (W); theta_ddot per rotor.")
      .def(py::init<const ClosedLinkModel&>(), py::arg("model"))
      .def_property_readonly("v_dot", [](const ClosedLinkData& d) { return stack3(d.v_dot); })
      .def_property_readonly("w_dot", [](const ClosedLinkData& d) { return stack3(d.w_dot); })
      .def_property_readonly("force", [](const ClosedLinkData& d) { return stack3(d.force); })
      .def_property_readonly("moment", [](const ClosedLinkData& d) { return stack3(d.moment); })
      .def_property_readonly("d", [](const ClosedLinkData& d) { return stack3(d.d); }, "translational deformation per joint")
      .def_property_readonly("delta", [](const ClosedLinkData& d) { return stack3(d.delta); }, "rotational deformation per joint")
      .def_property_readonly("theta_ddot", [](const ClosedLinkData& d) { return VectorXd(d.theta_ddot); })
      .def_property_readonly("joint_angle", [](const ClosedLinkData& d) { return VectorXd(d.joint_angle); },
                             "theta / N (gear) or the free twist (passive, direct) per joint")
      .def_property_readonly("potential", [](const ClosedLinkData& d) { return VectorXd(d.potential); })
      .def_property_readonly("dissipation", [](const ClosedLinkData& d) { return VectorXd(d.dissipation); })
      .def("as_dict", [](const ClosedLinkData& d) {
        return py::dict(py::arg("v_dot") = stack3(d.v_dot), py::arg("w_dot") = stack3(d.w_dot),
                        py::arg("theta_ddot") = d.theta_ddot, py::arg("force") = stack3(d.force),
                        py::arg("moment") = stack3(d.moment), py::arg("d") = stack3(d.d),
                        py::arg("delta") = stack3(d.delta), py::arg("joint_angle") = d.joint_angle,
                        py::arg("potential") = d.potential, py::arg("dissipation") = d.dissipation);
      });
  m.def("closed_link_dynamics",
        [](const ClosedLinkModel& mo, ClosedLinkData& d, const ClosedLinkState& x, const Array& u) -> ClosedLinkData& {
          const std::string fn = "closed_link_dynamics";
          check_closed_data(mo, d, fn);
          check_closed_state(mo, x, fn);
          return const_cast<ClosedLinkData&>(
              closed_link_dynamics<double>(mo, d, x, sized_vector(u.obj, "u", mo.ninputs, fn)));
        },
        py::arg("model"), py::arg("data"), py::arg("state"), py::arg("u"), py::return_value_policy::reference,
        "Link and rotor accelerations at `state` under motor inputs u (size model.nu: the commands of the gear "
        "and direct-drive joints; torque k_m u), seed ch. 9 Fig 9.6. Results in `data`, which is returned.");
  m.def("closed_link_energy",
        [](const ClosedLinkModel& mo, ClosedLinkData& d, const ClosedLinkState& x) {
          check_closed_data(mo, d, "closed_link_energy");
          check_closed_state(mo, x, "closed_link_energy");
          return closed_link_energy<double>(mo, d, x);
        },
        py::arg("model"), py::arg("data"), py::arg("state"),
        "Kinetic energy of the links and rotors plus gravitational and spring potential energy (J).");
  m.def("pack_closed_link_state",
        [](const ClosedLinkModel& mo, const ClosedLinkState& x) {
          check_closed_state(mo, x, "pack_closed_link_state");
          VectorXd q, v;
          pack_closed_link_state(mo, x, q, v);
          return py::make_tuple(to_array(q), to_array(v));
        },
        py::arg("model"), py::arg("state"),
        "(q, v): q = [r_i, quaternion_i (w, x, y, z) for links 1..L; theta], v = [v_i, w_i for links 1..L; "
        "theta_dot] (sizes model.nq, model.nv), the model's state as simulate() takes and returns it.");
  m.def("unpack_closed_link_state",
        [](const ClosedLinkModel& mo, const Array& q, const Array& v) {
          const char* fn = "unpack_closed_link_state";
          return closed_link_state(mo, VectorArg(q, "q", fn).map(), VectorArg(v, "v", fn).map(), fn);
        },
        py::arg("model"), py::arg("q"), py::arg("v"), "The ClosedLinkState of (q, v) (quaternions normalised).");
  m.def("closed_link_joint_angles",
        [](const ClosedLinkModel& mo, ClosedLinkData& d, const Array& q) {
          check_closed_data(mo, d, "closed_link_joint_angles");
          return to_array(closed_link_joint_angles(mo, d, VectorArg(q, "q", "closed_link_joint_angles").map()));
        },
        py::arg("model"), py::arg("data"), py::arg("q"),
        "Per joint at configuration q: theta / N (gear drive) or the free twist (passive, direct drive).");
  m.def("closed_link_frame_placement",
        [](const ClosedLinkModel& mo, const ClosedLinkState& x, const py::object& frame) -> Eigen::Matrix4d {
          const std::string fn = "closed_link_frame_placement";
          check_closed_state(mo, x, fn);
          return closed_link_frame_placement(mo, x, closed_frame_arg(mo, frame, fn)).homogeneous();
        },
        py::arg("model"), py::arg("state"), py::arg("frame"),
        "World placement (4x4) of a frame (name or index into model.frames) at the state.");
}

}  // namespace flexdyn_py
