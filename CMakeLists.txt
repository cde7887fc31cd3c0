cmake_minimum_required(VERSION 3.18)
project(flexdyn VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build libflexdyn as a shared library" ON)
option(FLEXDYN_BUILD_TESTS "Build the C++ tests" ON)
option(FLEXDYN_BUILD_BENCH "Build the bench binaries" ON)
option(FLEXDYN_BUILD_EXAMPLES "Build the examples" ON)
option(FLEXDYN_BUILD_PYTHON "Build the Python extension module" OFF)
option(FLEXDYN_SANITIZE "Build with -fsanitize=address,undefined" OFF)

if(FLEXDYN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

# --- dependencies (Debian packages; scripts/install-deps.sh installs them) ---
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED CONFIG)
message(STATUS "flexdyn: SUNDIALS ${SUNDIALS_VERSION} from ${SUNDIALS_DIR}")
find_path(TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
find_library(TINYXML_LIBRARY tinyxml REQUIRED)
message(STATUS "flexdyn: urdfdom from ${urdfdom_DIR}")

# --- the library ---
add_library(flexdyn
  src/algorithm/kinematics.cpp
  src/algorithm/rnea.cpp
  src/algorithm/crba.cpp
  src/algorithm/aba.cpp
  src/algorithm/derivatives.cpp
  src/numerics/newton.cpp
  src/numerics/psd_solve.cpp
  src/numerics/tree_ltdl.cpp
  src/compliant/model.cpp
  src/compliant/dynamics.cpp
  src/compliant/static_deflection.cpp
  src/compliant/end_effector_error.cpp
  src/small_deformation/model.cpp
  src/small_deformation/dynamics.cpp
  src/small_deformation/state_conversion.cpp
  src/small_deformation/static_deflection.cpp
  src/closed_chain/closed_link_data.cpp
  src/closed_chain/closed_link_dynamics.cpp
  src/closed_chain/rigid_loop_model.cpp
  src/closed_chain/loop_closure.cpp
  src/closed_chain/constrained_dynamics.cpp
  src/contact/contact.cpp
  src/contact/contact_model.cpp
  src/contact/contact_kinematics.cpp
  src/contact/contact_dynamics.cpp
  src/contact/contact_modes.cpp
  src/contact/compliant_contact.cpp
  src/contact/contact_joint_forces.cpp
  src/contact/output_following.cpp
  src/contact/gait.cpp
  src/simulation/options.cpp
  src/simulation/trajectory.cpp
  src/simulation/controller.cpp
  src/simulation/saturated_controller.cpp
  src/compliance/friction_law.cpp
  src/drivetrain/model.cpp
  src/drivetrain/dynamics.cpp
  src/drivetrain/linearization.cpp
  src/calibration/dh_robot.cpp
  src/calibration/dh_compliance.cpp
  src/calibration/identification_model.cpp
  src/calibration/pose_selection.cpp
  src/calibration/calibrate.cpp
  src/io/drivetrain_file.cpp
  src/estimation/extended_kalman_filter.cpp
  src/simulation/drivetrain_simulation.cpp
  src/simulation/sampled_control.cpp
  src/simulation/reversal_trajectory.cpp
  src/simulation/compliant_simulation.cpp
  src/simulation/small_deformation_simulation.cpp
  src/simulation/closed_link_simulation.cpp
  src/simulation/rigid_loop_simulation.cpp
  src/simulation/contact_simulation.cpp
  src/simulation/compliant_contact_simulation.cpp
  src/simulation/integrators/integrate.cpp
  src/simulation/tool_levers.cpp
  src/simulation/integrators/cvode.cpp
  src/simulation/integrators/arkode.cpp
  src/simulation/integrators/choose_method.cpp
  src/simulation/integrators/newton_system.cpp
  src/simulation/integrators/serial_vector_ops.cpp
  src/simulation/integrators/schur_band_solver.cpp
  src/simulation/integrators/block_band_lu.cpp
  src/simulation/integrators/ida.cpp
  src/simulation/integrators/fixed_step.cpp
  src/analysis/manipulability.cpp
  src/analysis/closed_chain_manipulability.cpp
  src/analysis/measure_gradients.cpp
  src/analysis/linearization.cpp
  src/analysis/sector_small_gain.cpp
  src/io/urdf.cpp
  src/io/urdf_xml.cpp
  src/io/xml_nesting.cpp
  src/io/inertia_checks.cpp
  src/io/compliant_urdf.cpp
  src/io/closed_link_urdf.cpp
  src/io/model_archive.cpp)
add_library(flexdyn::flexdyn ALIAS flexdyn)
set_target_properties(flexdyn PROPERTIES POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(flexdyn PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(flexdyn SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${TINYXML_INCLUDE_DIR})
target_compile_definitions(flexdyn PRIVATE TIXML_USE_STL)
target_link_libraries(flexdyn PUBLIC Eigen3::Eigen PRIVATE ${urdfdom_LIBRARIES} ${TINYXML_LIBRARY}
  SUNDIALS::cvode_shared SUNDIALS::arkode_shared SUNDIALS::ida_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixband_shared SUNDIALS::sunlinsolband_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  SUNDIALS::sunmatrixsparse_shared SUNDIALS::sunlinsolklu_shared)
target_compile_options(flexdyn PRIVATE -Wall -Wextra)
# Eigen parsed once per build, not once per source file (not flexdyn's own headers: the files that
# instantiate the templates define FLEXDYN_INSTANTIATING before including them)
target_precompile_headers(flexdyn PRIVATE <Eigen/Dense> <Eigen/Geometry> <vector> <string> <sstream> <algorithm>)

# --- install and package config: find_package(flexdyn CONFIG REQUIRED) -> flexdyn::flexdyn ---
include(CMakePackageConfigHelpers)
install(TARGETS flexdyn EXPORT flexdynTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/flexdyn DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT flexdynTargets NAMESPACE flexdyn:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexdyn)
configure_package_config_file(cmake/flexdynConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/flexdynConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexdyn)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flexdynConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flexdynConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/flexdynConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexdyn)

if(FLEXDYN_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(FLEXDYN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLEXDYN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FLEXDYN_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
