// Python bindings of the contact folder (contact/*): contacts against world planes, the rigid
// contact dynamics for given modes and the impact map.
#include "convert.hpp"
#include "expose.hpp"

namespace flexdyn_py {

using namespace flexdyn;

namespace {

ContactMode mode_from(const std::string& s, const std::string& fn) {
  if (s == "open") return ContactMode::Open;
  if (s == "stick") return ContactMode::Stick;
  if (s == "slide") return ContactMode::Slide;
  throw ArgumentError(fn + ": unknown contact mode '" + s + "' (expected 'open', 'stick' or 'slide')");
}

/// modes: a list of mode names (one per contact), or a dict {contact name: mode}, the others open.
std::vector<ContactMode> modes_arg(const ContactModel& m, const py::object& modes, const std::string& fn) {
  std::vector<ContactMode> out(static_cast<std::size_t>(m.ncontacts()), ContactMode::Open);
  if (py::isinstance<py::dict>(modes)) {
    for (auto item : modes.cast<py::dict>()) {
      if (!py::isinstance<py::str>(item.first)) throw ArgumentError(fn + ": the keys of modes must be contact names");
      const int k = m.contact_id(item.first.cast<std::string>());
      if (!py::isinstance<py::str>(item.second))
        throw ArgumentError(fn + ": the mode of contact '" + item.first.cast<std::string>() + "' must be a str");
      out[static_cast<std::size_t>(k)] = mode_from(item.second.cast<std::string>(), fn);
    }
    return out;
  }
  if (py::isinstance<py::str>(modes) || !py::isinstance<py::sequence>(modes))
    throw ArgumentError(fn + ": modes must be a list of mode names (one per contact) or a dict {contact: mode}");
  const auto seq = modes.cast<py::sequence>();
  if (static_cast<int>(seq.size()) != m.ncontacts())
    throw ArgumentError(fn + ": modes has " + std::to_string(seq.size()) + " entries, the model has " +
                        std::to_string(m.ncontacts()) + " contacts");
  for (std::size_t k = 0; k < seq.size(); ++k) {
    if (!py::isinstance<py::str>(seq[k])) throw ArgumentError(fn + ": modes[" + std::to_string(k) + "] must be a str");
    out[k] = mode_from(seq[k].cast<std::string>(), fn);
  }
  return out;
}

void check_contact_data(const ContactModel& m, const ContactData& d, const std::string& fn) {
  if (!d.fits(m)) throw ArgumentError(fn + ": the ContactData was made for another model");
}

ContactOptions contact_options(double rank_tolerance, double alpha, double beta, const std::string& fn) {
  if (!(rank_tolerance >= 0) || !std::isfinite(rank_tolerance))
    throw ArgumentError(fn + ": rank_tolerance must be finite and >= 0, got " + std::to_string(rank_tolerance));
  if (!std::isfinite(alpha) || !std::isfinite(beta))
    throw ArgumentError(fn + ": baumgarte_alpha and baumgarte_beta must be finite");
  ContactOptions o;
  o.rank_tolerance = rank_tolerance;
  o.baumgarte_alpha = alpha;
  o.baumgarte_beta = beta;
  return o;
}

}  // namespace

void expose_contact(py::module_& m) {
  py::class_<ContactModel>(m, "ContactModel",
      "A robot (a Model, fixed or floating base, or a CompliantModel) and its contacts with world planes. What the "
      "robot touches, not what it is doing: the contact modes ('open', 'stick', 'slide') are arguments of the "
      "algorithms. Copies the model. With a CompliantModel the robot is its augmented tree (states: its augmented "
      "q, v; inputs: its motor inputs, size nu; contacts on its links' frames by their names), its joint springs "
      "load the tree and an impact reaches only the touching link's rigid body.")
      .def(py::init<const Model&>(), py::arg("robot"))
      .def(py::init<const CompliantModel&>(), py::arg("robot"))
      .def_property_readonly("compliance",
          [](const ContactModel& cm) { return cm.compliance.get(); }, py::return_value_policy::reference_internal,
          "the CompliantModel whose augmented tree this is (make its PDController with it), or None")
      .def_property_readonly("nu", &ContactModel::nu, "size of the inputs u")
      .def("add_contact",
           [](ContactModel& cm, const std::string& name, const py::object& frame, const std::string& type,
              const Array& point, const Array& normal, double offset, double friction, double restitution,
              double stiffness, double dissipation, double stiction_speed, bool bilateral, const std::string& surface) {
             const std::string fn = "add_contact('" + name + "')";
             Contact c;
             c.name = name;
             if (py::isinstance<py::int_>(frame)) {
               const int f = frame_index(cm.robot, frame);
               c.frame = cm.robot.frames[static_cast<std::size_t>(f)].name;
             } else if (py::isinstance<py::str>(frame)) {
               c.frame = frame.cast<std::string>();
             } else {
               throw ArgumentError(fn + ": frame must be a frame name (str) or index (int)");
             }
             if (type == "point") c.type = ContactType::Point;
             else if (type == "flat") c.type = ContactType::Flat;
             else throw ArgumentError(fn + ": unknown contact type '" + type + "' (expected 'point' or 'flat')");
             c.point = vector3(point.obj, "point", fn);
             c.normal = vector3(normal.obj, "normal", fn);
             c.offset = offset;
             c.friction = friction;
             c.restitution = restitution;
             c.stiffness = stiffness;
             c.dissipation = dissipation;
             c.stiction_speed = stiction_speed;
             c.bilateral = bilateral;
             c.surface = surface;
             return cm.add_contact(c);
           },
           py::arg("name"), py::arg("frame"), py::arg("type") = "point", py::arg("point") = std::vector<double>{0, 0, 0},
           py::arg("normal") = std::vector<double>{0, 0, 1}, py::arg("offset") = 0.0, py::arg("friction") = 1.0,
           py::arg("restitution") = 0.0, py::arg("stiffness") = 1e6, py::arg("dissipation") = 0.5,
           py::arg("stiction_speed") = 1e-3, py::arg("bilateral") = false, py::arg("surface") = "",
           "Adds a contact of `frame` (a frame name or index; `point` in its axes) against the world plane "
           "normal . x = offset, or (points only) against that plane fixed in the frame named `surface` (normal and "
           "offset in its axes: a link touching another link; rows of the point's velocity relative to the "
           "surface, the force on both links, equal and opposite), with Coulomb friction `friction` (mu >= 0) and normal restitution in [0, 1]; "
           "type 'point' (3 rows: t1, t2, n) or 'flat' (6 rows: the contact frame welded, its LOCAL twist). "
           "For compliant contact (simulate(..., contact_model='compliant')): stiffness k (f_n = k d^1.5 (1 + 1.5 "
           "dissipation d_dot), N/m^1.5), dissipation (Hunt-Crossley alpha, s/m) and stiction_speed (m/s). "
           "bilateral=True (rigid contact): once closed it holds its point with whatever force it takes (no lift-off, "
           "no slip) until another contact lands, which releases it (seed 002's pinned stance foot). "
           "Returns the contact's index.")
      .def("contact_id", &ContactModel::contact_id, py::arg("name"), "index of the contact named `name`")
      .def("lock_at_impact", &ContactModel::lock_at_impact, py::arg("joint"),
           "Holds the joint's velocity through impacts (actuators rigid over the instant of impact, seed 002 eq 35).")
      .def_property_readonly("impact_locked_dofs", [](const ContactModel& cm) { return cm.impact_locked_dofs; },
                             "dofs whose velocities impacts leave unchanged")
      .def_property_readonly("robot", [](const ContactModel& cm) { return cm.robot; }, "a copy of the robot model")
      .def_property_readonly("names", [](const ContactModel& cm) {
        std::vector<std::string> out;
        for (const auto& c : cm.contacts) out.push_back(c.name);
        return out;
      }, "contact names, in index order")
      .def_property_readonly("ncontacts", &ContactModel::ncontacts, "number of contacts")
      .def_property_readonly("nq", &ContactModel::nq, "size of q")
      .def_property_readonly("nv", &ContactModel::nv, "size of v")
      .def("contact", [](const ContactModel& cm, const py::object& c) {
            const int k = py::isinstance<py::str>(c) ? cm.contact_id(c.cast<std::string>()) : c.cast<int>();
            if (k < 0 || k >= cm.ncontacts()) throw ArgumentError("contact index out of range");
            const Contact& x = cm.contacts[static_cast<std::size_t>(k)];
            py::dict d;
            d["name"] = x.name;
            d["type"] = to_string(x.type);
            d["frame"] = x.frame;
            d["point"] = to_array(x.point);
            d["normal"] = to_array(x.normal);
            d["offset"] = x.offset;
            d["surface"] = x.surface;
            d["friction"] = x.friction;
            d["restitution"] = x.restitution;
            d["bilateral"] = x.bilateral;
            d["stiffness"] = x.stiffness;
            d["dissipation"] = x.dissipation;
            d["stiction_speed"] = x.stiction_speed;
            d["basis"] = to_array(cm.basis[static_cast<std::size_t>(k)]);
            return d;
          }, py::arg("contact"), "a contact's description (name or index) as a dict, with its plane basis [t1 t2 n] (in its surface's axes)")
      .def("rows", [](const ContactModel& cm, const py::object& modes) { return cm.rows(modes_arg(cm, modes, "rows")); },
           py::arg("modes"), "constraint rows of a set of modes")
      .def("create_data", [](const ContactModel& cm) { return ContactData(cm); }, "A new ContactData.")
      .def("__repr__", [](const ContactModel& cm) {
        return "<flexdyn.ContactModel '" + cm.robot.name + "' nv=" + std::to_string(cm.nv()) +
               " contacts=" + std::to_string(cm.ncontacts()) + ">";
      });
  py::class_<ContactData>(m, "ContactData", "Scratch and results of the contact algorithms for one ContactModel.")
      .def(py::init<const ContactModel&>(), py::arg("model"))
      .def_property_readonly("gap", [](const ContactData& d) { return to_array(d.gap); }, "per contact: n . p - offset (m)")
      .def_property_readonly("velocity", [](const ContactData& d) { return to_array(d.velocity); },
                             "per contact (row): its point's velocity (t1, t2, n), m/s")
      .def_property_readonly("J", [](const ContactData& d) { return to_array(d.J); }, "constraint rows x nv")
      .def_property_readonly("Jf", [](const ContactData& d) { return to_array(d.Jf); },
                             "force rows x nv: the generalized contact force is Jf^T lambda")
      .def_property_readonly("drift", [](const ContactData& d) { return to_array(d.drift); }, "J_dot v of the rows")
      .def_property_readonly("ddq", [](const ContactData& d) { return to_array(d.ddq); }, "contact_forward_dynamics' a")
      .def_property_readonly("lambda_", [](const ContactData& d) { return to_array(d.lambda); },
                             "per row: the forces (contact_forward_dynamics) or impulses (contact_impulse)")
      .def_property_readonly("v_after", [](const ContactData& d) { return to_array(d.v_after); }, "contact_impulse's v+")
      .def_property_readonly("rank", [](const ContactData& d) { return d.rank; }, "rank of the Delassus matrix")
      .def_property_readonly("normal_force", [](const ContactData& d) { return to_array(d.normal_force); },
                             "per contact: normal force (N) or impulse (N s) of the last solve")
      .def_property_readonly("tangential_force", [](const ContactData& d) { return to_array(d.tangential_force); },
                             "per contact (row): tangential force or impulse (t1, t2)")
      .def("set_slip_direction", [](ContactData& d, int k, const Array& s) {
            if (k < 0 || k >= static_cast<int>(d.slip_direction.size())) throw ArgumentError("contact index out of range");
            const VectorXd x = sized_vector(s.obj, "direction", 2, "set_slip_direction");
            if (x.norm() == 0) throw ArgumentError("set_slip_direction: the direction must be non-zero");
            d.slip_direction[static_cast<std::size_t>(k)] = x.normalized();
          }, py::arg("contact"), py::arg("direction"),
          "the slip direction (t1, t2) a sliding contact uses while its tangential speed is below 1e-9 m/s");
  m.def("contact_gaps",
        [](const ContactModel& cm, ContactData& d, const Array& q_, const OptionalArray& v_) {
          const std::string fn = "contact_gaps";
          check_contact_data(cm, d, fn);
          const VectorXd q = sized_vector(q_.obj, "q", cm.nq(), fn);
          if (v_.is_none()) return to_array(contact_gaps(cm, d, q));
          return to_array(contact_gaps(cm, d, q, sized_vector(v_.obj, "v", cm.nv(), fn)));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v") = py::none(),
        "Per contact: the gap n . p - offset (m); with v also data.velocity.");
  m.def("contact_rows",
        [](const ContactModel& cm, ContactData& d, const Array& q_, const Array& v_, const py::object& modes) {
          const std::string fn = "contact_rows";
          check_contact_data(cm, d, fn);
          contact_rows(cm, d, sized_vector(q_.obj, "q", cm.nq(), fn), sized_vector(v_.obj, "v", cm.nv(), fn),
                       modes_arg(cm, modes, fn));
          return py::make_tuple(to_array(d.J), to_array(d.Jf), to_array(d.drift));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("modes"),
        "(J, Jf, drift) of the rows of `modes` at (q, v).");
  m.def("contact_forward_dynamics",
        [](const ContactModel& cm, ContactData& d, const Array& q_, const Array& v_, const Array& tau_,
           const py::object& modes, double rtol, double alpha, double beta) {
          const std::string fn = "contact_forward_dynamics";
          check_contact_data(cm, d, fn);
          return to_array(contact_forward_dynamics(cm, d, sized_vector(q_.obj, "q", cm.nq(), fn),
                                                   sized_vector(v_.obj, "v", cm.nv(), fn),
                                                   sized_vector(tau_.obj, "tau", cm.nv(), fn), modes_arg(cm, modes, fn),
                                                   contact_options(rtol, alpha, beta, fn)));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("modes"),
        py::arg("rank_tolerance") = 1e-10, py::arg("baumgarte_alpha") = 0.0, py::arg("baumgarte_beta") = 0.0,
        "M a + h = tau + Jf^T lambda with J a = -J_dot v on the rows of `modes` (a list, one per contact, or a "
        "dict {contact: mode}). Returns a; data.lambda_, data.normal_force, data.tangential_force, data.rank. "
        "Does not check the friction cone or the forces' sign.");
  m.def("contact_joint_forces",
        [](const ContactModel& cm, ContactData& d, const Array& q_, const Array& v_, const Array& u_) {
          const std::string fn = "contact_joint_forces";
          check_contact_data(cm, d, fn);
          return to_array(contact_joint_forces(cm, d, sized_vector(q_.obj, "q", cm.nq(), fn),
                                               sized_vector(v_.obj, "v", cm.nv(), fn),
                                               sized_vector(u_.obj, "u", cm.nu(), fn), fn.c_str()));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("u"),
        "The generalized forces tau the inputs u put on the tree: u itself for a rigid robot; with compliant joints "
        "their springs, dampers, backlash and rotor damping at (q, v) and the motor inputs u (size nu).");
  m.def("compliant_contact_dynamics",
        [](const ContactModel& cm, ContactData& d, const Array& q_, const Array& v_, const Array& tau_) {
          const std::string fn = "compliant_contact_dynamics";
          check_contact_data(cm, d, fn);
          return to_array(compliant_contact_dynamics(cm, d, sized_vector(q_.obj, "q", cm.nq(), fn),
                                                     sized_vector(v_.obj, "v", cm.nv(), fn),
                                                     sized_vector(tau_.obj, "tau", cm.nv(), fn)));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v"), py::arg("tau"),
        "The accelerations under compliant contact (Hunt-Crossley normal force, regularised Coulomb friction at "
        "every point contact): aba with the contacts' forces; data.normal_force, data.tangential_force.");
  m.def("contact_acceleration_response",
        [](const ContactModel& cm, ContactData& d, const Array& X_) {
          const std::string fn = "contact_acceleration_response";
          check_contact_data(cm, d, fn);
          return to_array(contact_acceleration_response(cm, d, as_matrix(X_.obj, "X", fn)));
        },
        py::arg("model"), py::arg("data"), py::arg("X"),
        "After contact_forward_dynamics with this data (same state and modes): the accelerations' change per unit "
        "of each column of X (nv x k generalized forces), the contact forces adjusting. Exact (the dynamics are "
        "affine in tau); reuses the factors of M and of the Delassus matrix.");
  m.def("contact_impulse",
        [](const ContactModel& cm, ContactData& d, const Array& q_, const Array& v_, const py::object& modes,
           double rtol) {
          const std::string fn = "contact_impulse";
          check_contact_data(cm, d, fn);
          return to_array(contact_impulse(cm, d, sized_vector(q_.obj, "q", cm.nq(), fn),
                                          sized_vector(v_.obj, "v_before", cm.nv(), fn), modes_arg(cm, modes, fn),
                                          contact_options(rtol, 0, 0, fn)));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("v_before"), py::arg("modes"),
        py::arg("rank_tolerance") = 1e-10,
        "The impact map M (v+ - v-) = Jf^T Lambda, J v+ = -E J v- (E: the points' restitution on their normal row). "
        "Returns v+; the impulses in data.lambda_, data.normal_force, data.tangential_force.");
}

namespace {

const ContactModel& cm_of(const OutputFollowingController& c) {
  return *static_cast<const ContactModel*>(c.model());
}

}  // namespace

void expose_contact_control(py::module_& m) {
  py::class_<OutputPhase>(m, "OutputPhase",
      "One phase of an OutputFollowingController: the contacts closed during it (stance), the outputs y = C qs "
      "(qs: the joint coordinates, indexed like v: 1-dof joints' and planar joints' rotation angles, angles in "
      "(-pi, pi]), the desired y_d(tau) timed from the phase's start, and an optional spring law "
      "-k (spring . qs) spring (the ankle torque u_a = -k theta_a, seed 002 eq 42); for swing_guard s after its "
      "start the other contacts cannot land (swing-foot scuffing neglected). inputs: the columns of S this "
      "phase drives, ascending (empty, the default: all), one per row of C; output i takes input inputs[i]'s "
      "gains. prescribed: a Trajectory of the other inputs' values by the time since the phase began (None: 0), "
      "e.g. a sole's moment on a wall (seed 003).")
      .def(py::init([](const std::string& name, const std::vector<std::string>& stance, const Array& C,
                       std::shared_ptr<const Trajectory> desired, const OptionalArray& spring, double k,
                       double swing_guard, const std::vector<int>& inputs,
                       std::shared_ptr<const Trajectory> prescribed) {
             OutputPhase p;
             p.inputs = inputs;
             p.prescribed = std::move(prescribed);
             p.name = name;
             p.stance = stance;
             p.C = as_matrix(C.obj, "C", "OutputPhase");
             p.desired = std::move(desired);
             if (!spring.is_none()) p.spring = as_vector(spring.obj, "spring", "OutputPhase");
             p.spring_stiffness = k;
             p.swing_guard = swing_guard;
             return p;
           }),
           py::arg("name"), py::arg("stance"), py::arg("C"), py::arg("desired"), py::arg("spring") = py::none(),
           py::arg("spring_stiffness") = 0.0, py::arg("swing_guard") = 0.0,
           py::arg("inputs") = std::vector<int>(), py::arg("prescribed") = std::shared_ptr<const Trajectory>())
      .def_readonly("name", &OutputPhase::name)
      .def_readonly("inputs", &OutputPhase::inputs)
      .def_readonly("swing_guard", &OutputPhase::swing_guard)
      .def_readonly("stance", &OutputPhase::stance)
      .def_property_readonly("C", [](const OutputPhase& p) { return to_array(p.C); })
      .def_property_readonly("spring", [](const OutputPhase& p) { return to_array(p.spring); })
      .def_readonly("spring_stiffness", &OutputPhase::spring_stiffness);
  py::class_<OutputFollowingController, Controller, std::shared_ptr<OutputFollowingController>>(m,
      "OutputFollowingController",
      "Seed 002 eqs 36-41: w = A(q)^-1 (y_d'' + K_D (y_d' - y') + K_P (y_d - y) - B) through the constrained "
      "dynamics of the current phase's stance contacts; u = S w (+ the phase's spring torque). For a "
      "ContactModel; the hybrid simulation switches the phase at every mode change.")
      .def(py::init([](const ContactModel& cm, const Array& S, const std::vector<OutputPhase>& phases,
                       const Array& kp, const Array& kd) {
             const std::string fn = "OutputFollowingController";
             const MatrixXd Sm = as_matrix(S.obj, "S", fn);
             if (Sm.rows() != cm.nv())
               throw ArgumentError(fn + ": S has " + std::to_string(Sm.rows()) + " rows, expected nv = " +
                                   std::to_string(cm.nv()));
             if (!phases.empty() && phases[0].inputs.empty() && Sm.cols() != phases[0].C.rows())
               throw ArgumentError(fn + ": S has " + std::to_string(Sm.cols()) + " columns, expected one per output (" +
                                   std::to_string(phases[0].C.rows()) + ", the rows of phase '" + phases[0].name +
                                   "''s C, which drives every input)");
             return std::make_shared<OutputFollowingController>(cm, Sm, phases, sized_vector(kp.obj, "kp", Sm.cols(), fn),
                                                                sized_vector(kd.obj, "kd", Sm.cols(), fn));
           }),
           py::arg("model"), py::arg("S"), py::arg("phases"), py::arg("kp"), py::arg("kd"), py::keep_alive<1, 2>(),
           "S: nv x na, each actuator input's generalized force; kp, kd: the gains K_P, K_D (one per input, for the "
           "output it drives).")
      .def_property_readonly("phase", [](const OutputFollowingController& c) {
            return c.phase() < 0 ? std::string() : c.phases()[static_cast<std::size_t>(c.phase())].name;
          }, "the name of the phase in force ('' when none matches)")
      .def_property_readonly("phase_start", &OutputFollowingController::phase_start, "when the phase began (s)")
      .def("scalar_coordinates", [](const OutputFollowingController& c, const Array& q) {
            return to_array(c.scalar_coordinates(sized_vector(q.obj, "q", cm_of(c).nq(), "scalar_coordinates")));
          }, py::arg("q"), "qs: the joint coordinates at q (1-dof joints', planar joints' angles), indexed like v")
      .def("set_modes", [](OutputFollowingController& c, const ContactModel& cm, double t, const py::object& modes) {
            c.set_modes(t, modes_arg(cm, modes, "set_modes"));
          }, py::arg("model"), py::arg("t"), py::arg("modes"), "selects the phase of these modes (outside a simulation)")
      .def("compute", [](OutputFollowingController& c, double t, const Array& q, const Array& v) {
            const char* fn = "OutputFollowingController.compute";
            VectorXd u;
            c.compute(t, sized_vector(q.obj, "q", cm_of(c).nq(), fn), sized_vector(v.obj, "v", cm_of(c).nv(), fn), u);
            return to_array(u);
          }, py::arg("t"), py::arg("q"), py::arg("v"), "u (size nv) at (t, q, v) in the current phase");
}

void expose_gait(py::module_& m) {
  py::class_<GaitStep>(m, "GaitStep",
      "One step of a walker (flexdyn.gait): from the heel strike at t_start to the next at t_end, on the stance "
      "contact; the stance feet's positions along the walking axis, the mechanical energy after the opening strike and "
      "before the closing one, what that strike dissipates and the actuators' work W (eq 46; NaN without powers).")
      .def_readonly("t_start", &GaitStep::t_start)
      .def_readonly("t_end", &GaitStep::t_end)
      .def_readonly("stance", &GaitStep::stance)
      .def_readonly("foot_x", &GaitStep::foot_x)
      .def_readonly("next_foot_x", &GaitStep::next_foot_x)
      .def_readonly("energy_after_strike", &GaitStep::energy_after_strike)
      .def_readonly("energy_before_strike", &GaitStep::energy_before_strike)
      .def_readonly("strike_loss", &GaitStep::strike_loss)
      .def_readonly("input_work", &GaitStep::input_work)
      .def_property_readonly("period", &GaitStep::period, "t_end - t_start (s)")
      .def_property_readonly("length", &GaitStep::length, "next_foot_x - foot_x (m)")
      .def_property_readonly("speed", &GaitStep::speed, "length / period (m/s)")
      .def("__repr__", [](const GaitStep& s) {
        return "<GaitStep " + std::to_string(s.t_start) + " s to " + std::to_string(s.t_end) + " s on '" + s.stance +
               "'>";
      });
  py::class_<Gait>(m, "Gait", "The steps of a walker's simulation (compute_gait, flexdyn.gait.gait) and the seed's descriptors.")
      .def_readonly("steps", &Gait::steps)
      .def_readonly("total_mass", &Gait::total_mass)
      .def_readonly("gravity", &Gait::gravity)
      .def("last", &Gait::last, py::return_value_policy::copy, "the last complete step (SimulationError: none)")
      .def("specific_resistance", [](const Gait& g, const GaitStep* s) {
            return g.specific_resistance(s ? *s : g.last());
          }, py::arg("step") = nullptr, "W / (M g step length) of a step (default: the last)")
      .def("converged", &Gait::converged, py::arg("rtol") = 1e-6, py::arg("steps") = 3,
           "whether the last `steps` periods and speeds agree to rtol (a steady gait)")
      .def("descriptors", [](const Gait& g, const GaitStep* step) {
            const GaitStep& s = step ? *step : g.last();
            py::dict d;
            d["walking_speed"] = s.speed();
            d["step_length"] = s.length();
            d["step_period"] = s.period();
            d["energy_after_strike"] = s.energy_after_strike;
            d["energy_before_strike"] = s.energy_before_strike;
            d["strike_loss"] = s.strike_loss;
            d["input_work"] = s.input_work;
            d["mean_input_power"] = s.input_work / s.period();
            d["specific_resistance"] = g.specific_resistance(s);
            return d;
          }, py::arg("step") = nullptr, "the seed's gait descriptors of one step (default: the last) as a dict");
  m.def("compute_gait", [](const ContactModel& cm, const SimulationResult& res, const OptionalArray& power, int horizontal) {
        const MatrixXd P = power.is_none() ? MatrixXd() : as_matrix(power.obj, "actuator_power", "compute_gait");
        return compute_gait(cm, res, P, horizontal);
      }, py::arg("model"), py::arg("result"), py::arg("actuator_power") = py::none(), py::arg("horizontal") = 0,
      "The steps of a simulation result of a rigid ContactModel: actuator_power (None, or K x n_actuators: each "
      "actuator's power at the output times, W) integrated in absolute value per step (eq 46); horizontal: the "
      "world axis it walks along.");
  m.def("mechanical_energy", [](const Model& model, const Array& q, const Array& v) {
        Data d(model);
        const MechanicalEnergy e = mechanical_energy(model, d, sized_vector(q.obj, "q", model.nq, "mechanical_energy"),
                                                     sized_vector(v.obj, "v", model.nv, "mechanical_energy"));
        return py::make_tuple(e.kinetic, e.potential);
      }, py::arg("model"), py::arg("q"), py::arg("v"),
      "(kinetic, potential): K = v M v / 2 (CRBA, with the armature), P = -sum m_i g . c_i of a rigid Model");
  m.def("contact_position", [](const ContactModel& cm, const Array& q, const std::string& contact) {
        Data d(cm.robot);
        return to_array(Eigen::VectorXd(
            contact_position(cm, d, sized_vector(q.obj, "q", cm.robot.nq, "contact_position"), cm.contact_id(contact))));
      }, py::arg("model"), py::arg("q"), py::arg("contact"), "world position of a contact's point at q (robot's nq)");
  m.def("zero_moment_point", &zero_moment_point, py::arg("ankle_torque"), py::arg("normal_force"),
        "X_zmp = -u_a / R_z (seed 002 eq 48), from the ankle; NaN where R_z <= 0");
}

}  // namespace flexdyn_py
