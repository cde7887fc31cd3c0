// The pieces of the flexdyn._core module, one per folder of the house (module.cpp calls them in
// order: later pieces use the classes of earlier ones in their signatures).
#pragma once
#include <pybind11/pybind11.h>

namespace flexdyn_py {
void expose_model(pybind11::module_& m);             // Model, Data, configurations, kinematics, Jacobians
void expose_algorithm(pybind11::module_& m);         // rnea, aba, crba, derivatives, batched calls
void expose_compliant(pybind11::module_& m);         // CompliantJointParams, CompliantModel and its algorithms
void expose_small_deformation(pybind11::module_& m); // SmallDeformationModel and its algorithms
void expose_drivetrain(pybind11::module_& m);        // DrivetrainModel, its file format, rates and energy
void expose_closed_chain(pybind11::module_& m);      // ClosedLinkModel, its state and dynamics
void expose_rigid_loop(pybind11::module_& m);        // RigidLoopModel: loop closure, constrained dynamics
void expose_contact(pybind11::module_& m);           // ContactModel: contacts, rigid contact dynamics, impacts
void expose_contact_control(pybind11::module_& m);   // OutputFollowingController (after the controllers)
void expose_gait(pybind11::module_& m);              // gait descriptors (after the simulation results)
void expose_simulation(pybind11::module_& m);        // options, results, trajectories, controllers, simulate
void expose_estimation(pybind11::module_& m);       // the extended Kalman filter
void expose_calibration(pybind11::module_& m);       // DH robots, identification, calibrate
void expose_analysis(pybind11::module_& m);          // Jacobian performance measures
void expose_io(pybind11::module_& m);                // URDF loaders
}  // namespace flexdyn_py
