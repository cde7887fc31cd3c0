// Internal: the lever arms of a robot's tool (simulate()'s tool_tolerance, SimulationOptions):
// how far a frame moves per unit of each state entry, by central differences of its position.
// Not installed.
#pragma once
#include <functional>
#include <string>

#include "flexdyn/compliant/model.hpp"

namespace flexdyn {
namespace detail {

/// `frame` if given (ArgumentError when the robot has no such frame), else the body frame "tool"
/// if the robot has one, else the last body frame (the last link).
std::string tool_frame_of(const CompliantModel& cm, const std::string& frame);

/// The world position of body frame `frame` of the augmented model at its configuration q.
Eigen::Vector3d tool_position(const CompliantModel& cm, const Eigen::VectorXd& q, const std::string& frame);

/// |d p(x + s e_k) / ds| at s = 0 for every k, by central differences (steps 1e-6 (1 + |x_k|)).
Eigen::VectorXd position_levers(const std::function<Eigen::Vector3d(const Eigen::VectorXd&)>& p,
                                const Eigen::VectorXd& x);

}  // namespace detail
}  // namespace flexdyn
