// Internal: reads a <flexdyn:compliance> element (io/compliant_urdf.hpp) into
// CompliantJointParams; errors name the file, line and joint. Not installed.
#pragma once
#include <tinyxml.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "flexdyn/compliance/joint_compliance.hpp"
#include "flexdyn/exception.hpp"
#include "friction_reader.hpp"

namespace flexdyn {
namespace detail {

class ComplianceReader {
 public:
  ComplianceReader(const std::string& source, const std::string& joint, int line)
      : source_(source), joint_(joint), line_(line) {}

  [[noreturn]] void fail(const TiXmlElement* e, const std::string& what) const {
    throw UrdfError(source_ + ":" + std::to_string(e ? e->Row() : line_) + ": joint '" + joint_ +
                    "': " + what);
  }

  std::vector<double> numbers(const TiXmlElement* e, const char* attr) const {
    std::vector<double> out;
    const char* text = e->Attribute(attr);
    if (!text) return out;
    std::istringstream is(text);
    std::string tok;
    while (is >> tok) {
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
        fail(e, std::string("<") + e->Value() + "> " + attr + "=\"" + text + "\" is not a list of numbers");
      out.push_back(x);
    }
    return out;
  }

  double scalar(const TiXmlElement* e, const char* attr, double fallback) const {
    const std::vector<double> v = numbers(e, attr);
    if (v.empty()) return fallback;
    if (v.size() != 1) fail(e, std::string("<") + e->Value() + "> " + attr + " must be one number");
    return v[0];
  }

  /// 1 number: isotropic, 3: diagonal, 9: full (row-major).
  Eigen::Matrix3d matrix(const TiXmlElement* e, const char* attr, const Eigen::Matrix3d& fallback) const {
    const std::vector<double> v = numbers(e, attr);
    if (v.empty()) return fallback;
    if (v.size() == 1) return v[0] * Eigen::Matrix3d::Identity();
    if (v.size() == 3) return Eigen::Vector3d(v[0], v[1], v[2]).asDiagonal();
    if (v.size() == 9) return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v.data());
    fail(e, std::string("<") + e->Value() + "> " + attr + " takes 1, 3 or 9 numbers, got " +
                std::to_string(v.size()));
  }

  std::string word(const TiXmlElement* e, const char* attr, const std::string& fallback) const {
    const char* t = e->Attribute(attr);
    return t ? std::string(t) : fallback;
  }

  CompliantJointParams read(const TiXmlElement* comp) const {
    CompliantJointParams p;
    for (const TiXmlElement* e = comp->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Value();
      if (tag == "translational") {
        p.K_t = matrix(e, "stiffness", p.K_t);
        p.B_t = matrix(e, "damping", p.B_t);
      } else if (tag == "rotational") {
        p.K_r = matrix(e, "stiffness", p.K_r);
        p.B_r = matrix(e, "damping", p.B_r);
      } else if (tag == "backlash") {
        p.backlash = scalar(e, "gap", 0.0);
        const std::string law = word(e, "law", "piecewise_linear");
        if (law == "piecewise_linear") p.backlash_law = BacklashLaw::PiecewiseLinear;
        else if (law == "hertz") p.backlash_law = BacklashLaw::Hertz;
        else if (law == "continuous_torque") p.backlash_law = BacklashLaw::ContinuousTorque;
        else fail(e, "unknown backlash law '" + law + "' (piecewise_linear, hertz, continuous_torque)");
        p.hertz_stiffness = scalar(e, "hertz_stiffness", 0.0);
        p.hertz_exponent = scalar(e, "hertz_exponent", 1.5);
        p.hunt_crossley = scalar(e, "hunt_crossley", 0.0);
      } else if (tag == "actuator") {
        const std::string drive = word(e, "drive", "gear");
        if (drive == "gear") p.drive = DriveType::Gear;
        else if (drive == "direct") p.drive = DriveType::Direct;
        else if (drive == "passive") p.drive = DriveType::Passive;
        else fail(e, "unknown drive '" + drive + "' (gear, direct, passive)");
        p.gear_ratio = scalar(e, "gear_ratio", 1.0);
        p.rotor_inertia = matrix(e, "rotor_inertia", p.rotor_inertia);
        p.rotor_damping = scalar(e, "rotor_damping", 0.0);
        p.motor_constant = scalar(e, "motor_constant", 1.0);
      } else if (tag == "friction") {
        const std::string on = word(e, "on", "");
        FrictionLaw* law = on == "rotor" ? &p.rotor_friction : on == "joint" ? &p.joint_friction : nullptr;
        if (!law) fail(e, "<friction> needs on=\"rotor\" or on=\"joint\", got '" + on + "'");
        *law = read_friction_law(word(e, "law", ""), FrictionKeys{*this, e});
        p.friction_epsilon = scalar(e, "epsilon", p.friction_epsilon);
      } else if (tag == "controller") {
        p.kp = scalar(e, "kp", 0.0);
        p.kv = scalar(e, "kv", 0.0);
      } else {
        fail(e, "unknown element <" + tag + "> in <flexdyn:compliance> "
                "(translational, rotational, backlash, actuator, friction, controller)");
      }
    }
    try {
      p.validate(joint_);
    } catch (const ModelError& err) {
      throw UrdfError(source_ + ":" + std::to_string(comp->Row()) + ": " + err.what());
    }
    return p;
  }

 private:
  /// A <friction> element's attributes for read_friction_law.
  struct FrictionKeys {
    const ComplianceReader& r;
    const TiXmlElement* e;
    double need(const char* key) const {
      if (!e->Attribute(key)) fail(std::string("the law needs ") + key + "=\"...\"");
      return r.scalar(e, key, 0.0);
    }
    double get(const char* key, double fallback) const { return r.scalar(e, key, fallback); }
    bool has(const char* key) const { return e->Attribute(key) != nullptr; }
    [[noreturn]] void fail(const std::string& what) const { r.fail(e, "<friction>: " + what); }
  };

  std::string source_, joint_;
  int line_;
};

}  // namespace detail
}  // namespace flexdyn
