// Exceptions thrown by flexdyn. Every message names the offending item
// (file, line, link, joint, argument, value).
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

/// A model is inconsistent (bad inertia, bad joint, unknown name, ...).
class ModelError : public Error {
 public:
  using Error::Error;
};

/// A URDF file could not be read or describes an invalid robot.
class UrdfError : public ModelError {
 public:
  using ModelError::ModelError;
};

}  // namespace flexdyn
