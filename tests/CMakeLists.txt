find_package(Catch2 2 REQUIRED)
include(Catch)

# Catch's main, compiled once for both test executables (not with the precompiled header: it must
# define CATCH_CONFIG_MAIN before including Catch).
add_library(flexdyn_catch_main OBJECT cpp/main.cpp)
target_link_libraries(flexdyn_catch_main PRIVATE Catch2::Catch2)

add_executable(flexdyn_tests
  cpp/spatial/test_spatial.cpp
  cpp/scalar/test_scalars.cpp
  cpp/algorithm/test_algorithms.cpp
  cpp/io/test_urdf.cpp
  cpp/io/test_urdf_hardening.cpp
  cpp/io/test_model_archive.cpp
  cpp/compliant/test_compliant.cpp
  cpp/compliant/test_compliant_friction.cpp
  cpp/compliance/test_friction_law.cpp
  cpp/small_deformation/test_small_deformation.cpp
  cpp/simulation/test_simulation.cpp
  cpp/simulation/test_robot_simulation.cpp
  cpp/simulation/test_serial_vector_ops.cpp
  cpp/simulation/test_saturated_controller.cpp
  cpp/simulation/test_sampled_control.cpp
  cpp/analysis/test_manipulability.cpp
  cpp/closed_chain/test_closed_chain.cpp
  cpp/contact/test_contact.cpp
  cpp/contact/test_output_following.cpp
  cpp/contact/test_compliant_joint_contact.cpp
  cpp/contact/test_gait.cpp
  cpp/analysis/test_closed_chain_manipulability.cpp
  cpp/analysis/test_linearization.cpp
  cpp/drivetrain/test_drivetrain.cpp
  cpp/estimation/test_extended_kalman_filter.cpp
  cpp/calibration/test_calibration.cpp
  cpp/calibration/test_compliant_calibration.cpp)
target_include_directories(flexdyn_tests PRIVATE cpp)
# the integrators' internal kernels are tested against SUNDIALS' own (test_serial_vector_ops.cpp)
target_include_directories(flexdyn_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(flexdyn_tests PRIVATE flexdyn_catch_main flexdyn::flexdyn Catch2::Catch2
  SUNDIALS::nvecserial_shared)
# Catch and the whole public API are parsed once per build, not once per test file
target_precompile_headers(flexdyn_tests PRIVATE <catch2/catch.hpp> <flexdyn/flexdyn.hpp> <random>)
# example-robot-data's robots (a test-only reference, from PyPI); the robot tests warn and pass without it
find_program(FLEXDYN_TEST_PYTHON NAMES python3 python)
set(FLEXDYN_ROBOTS_DIR "" CACHE PATH "example-robot-data robots directory (empty: ask the Python interpreter)")
set(_fd_robots "${FLEXDYN_ROBOTS_DIR}")
if(NOT _fd_robots AND FLEXDYN_TEST_PYTHON)
  execute_process(COMMAND "${FLEXDYN_TEST_PYTHON}" -c
    "import sysconfig, os; ps = sysconfig.get_paths(); print(next((p for p in (os.path.join(ps[k], 'cmeel.prefix', 'share', 'example-robot-data', 'robots') for k in ('purelib', 'platlib')) if os.path.isdir(p)), ''))"
    OUTPUT_VARIABLE _fd_robots OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
target_compile_definitions(flexdyn_tests PRIVATE
  FLEXDYN_ROBOTS_DIR="${_fd_robots}"
  FLEXDYN_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  FLEXDYN_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_compile_options(flexdyn_tests PRIVATE -Wall -Wextra)
# -w NoTests: a name ctest cannot pass back to Catch (a ";" splits it) fails instead of running nothing
catch_discover_tests(flexdyn_tests EXTRA_ARGS -w NoTests)

# Heap allocations inside algorithm calls, counted by an interposed malloc
# (AddressSanitizer owns malloc, so not in the sanitizer build).
if(NOT FLEXDYN_SANITIZE)
  add_executable(flexdyn_test_noalloc cpp/algorithm/test_no_allocation.cpp)
  target_include_directories(flexdyn_test_noalloc PRIVATE cpp)
  target_link_libraries(flexdyn_test_noalloc PRIVATE flexdyn_catch_main flexdyn::flexdyn Catch2::Catch2)
  target_compile_definitions(flexdyn_test_noalloc PRIVATE FLEXDYN_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  catch_discover_tests(flexdyn_test_noalloc EXTRA_ARGS -w NoTests)
endif()

# A consumer project built against the installed tree: find_package(flexdyn CONFIG REQUIRED).
if(NOT FLEXDYN_SANITIZE)
  add_test(NAME install_and_consume
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DCONSUMER_SRC=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
      -DMODEL=${PROJECT_SOURCE_DIR}/models/planar_2r.urdf
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
endif()
