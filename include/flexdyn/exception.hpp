// Every exception flexdyn throws, in one place. Every message names the offending item
// (file, line, link, joint, argument, value).
//   Error
//   ├── ArgumentError      wrong sizes, non-finite entries, unknown names, bad options
//   ├── ModelError         an inconsistent model (bad inertia, joint, parameter)
//   │   └── UrdfError      a URDF that cannot be read or describes an invalid robot
//   ├── ConvergenceError   static deflection, quadrature
//   ├── LoopClosureError   loops that cannot close, singular loop configurations
//   └── SimulationError    integrator failures
#pragma once
#include <stdexcept>
#include <string>

namespace flexdyn {

/// Base class of every error flexdyn raises.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A function received an argument of the wrong size or an invalid value.
class ArgumentError : public Error {
 public:
  using Error::Error;
};

/// A model is inconsistent (bad inertia, bad joint, bad parameter); a name the model does not
/// have, asked for by a caller, is an ArgumentError.
class ModelError : public Error {
 public:
  using Error::Error;
};

/// A URDF file could not be read or describes an invalid robot.
class UrdfError : public ModelError {
 public:
  using ModelError::ModelError;
};

/// An iteration (static deflection, quadrature) did not converge; the message gives the residual
/// and the joint where it is largest.
class ConvergenceError : public Error {
 public:
  using Error::Error;
};

/// A loop cannot close (no configuration satisfies the constraints for the given active joints),
/// or a solve met a singular configuration. The message names the loop or the joints.
class LoopClosureError : public Error {
 public:
  using Error::Error;
};

/// An integration failed: the message carries the time, a state summary and the integrator's own
/// message (SUNDIALS return code and text).
class SimulationError : public Error {
 public:
  using Error::Error;
};

}  // namespace flexdyn
