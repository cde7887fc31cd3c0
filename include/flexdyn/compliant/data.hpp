// Scratch and results of the exact compliant dynamics (compliant/dynamics.hpp) for one
// CompliantModel: the augmented tree's Data, the generalized forces, every joint's spring
// result, and the inverse dynamics' inputs. One per thread; the model is shared read-only.
#pragma once
#include <vector>

#include "flexdyn/compliance/joint_spring.hpp"
#include "flexdyn/compliant/model.hpp"
#include "flexdyn/model/data.hpp"

namespace flexdyn {

struct CompliantData {
  explicit CompliantData(const CompliantModel& cm);
  Data data;              ///< scratch and results of the augmented tree (data.ddq: accelerations)
  Eigen::VectorXd tau;    ///< generalized forces on the augmented tree
  std::vector<JointSpringResult<double>> springs;  ///< per rigid joint (compliant ones filled)
  Eigen::VectorXd u;            ///< motor inputs found by compliant_inverse_dynamics (size nu)
  Eigen::VectorXd qdd_given;    ///< prescribed accelerations on the augmented tree (inverse dynamics)
  std::vector<bool> prescribed; ///< augmented joints whose acceleration is prescribed: rotors, rigid joints
};

}  // namespace flexdyn
