# Timing benchmark: flexdyn against Pinocchio's C++ implementation, in one binary and one run.
#
#   cmake --build <build> --target bench      # builds flexdyn_bench_timing (+ the Pinocchio reference)
#   <build>/bench/flexdyn_bench_timing [--quick] [--json FILE] [--robots DIR] [--only M1,M2]
#
# Nothing here is part of the default ("all") build: the Pinocchio reference is one header-only
# translation unit that takes ~2 minutes and ~4.5 GiB to compile.
#
# Pinocchio comes from the PyPI wheels (`pip install pin`), which install a CMake-style prefix
# <site-packages>/cmeel.prefix with its own Eigen (3.4.1), Boost and urdfdom. flexdyn uses the system
# Eigen and urdfdom, so the two must never meet in one translation unit, nor in one symbol scope:
#  - flexdyn_pinocchio_reference is a SHARED library compiled against the wheel's include dirs only,
#    with hidden visibility, exporting one plain-C entry point (pinocchio_reference.h: no Eigen or
#    Pinocchio types, plain double arrays, an opaque handle);
#  - the timing binary loads it with dlopen(RTLD_LOCAL | RTLD_DEEPBIND) instead of linking it: the
#    system liburdfdom_model.so.3.0 (flexdyn) and the wheel's liburdfdom_model.so.6 (Pinocchio) export
#    the same symbol urdf::parseURDF for differently laid out classes (urdfdom_headers 1.0 vs 3.0), and
#    with both in the global scope every caller binds to whichever was loaded first.

option(FLEXDYN_BENCH_PINOCCHIO "Compare against Pinocchio (pip wheel 'pin') in the timing bench" ON)
set(FLEXDYN_PINOCCHIO_PREFIX "" CACHE PATH
    "cmeel.prefix of the Pinocchio wheel (empty: ask the Python interpreter)")
set(FLEXDYN_BENCH_ROBOTS_DIR "" CACHE PATH
    "example-robot-data robots directory (default: <cmeel.prefix>/share/example-robot-data/robots)")

if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(WARNING "flexdyn bench: CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}', timings are only meaningful in Release")
endif()

# --- locate the wheel's prefix -------------------------------------------------------------------
set(_fd_pin_prefix "${FLEXDYN_PINOCCHIO_PREFIX}")
if(FLEXDYN_BENCH_PINOCCHIO AND NOT _fd_pin_prefix)
  find_program(FLEXDYN_BENCH_PYTHON NAMES python3 python)
  if(FLEXDYN_BENCH_PYTHON)
    execute_process(
      COMMAND "${FLEXDYN_BENCH_PYTHON}" -c [=[
import os, site, sys, sysconfig
cands = [sysconfig.get_paths().get(k) for k in ("purelib", "platlib")]
try:
    cands += site.getsitepackages() + [site.getusersitepackages()]
except Exception:
    pass
cands += sys.path
for d in cands:
    p = os.path.join(d or "", "cmeel.prefix")
    if os.path.isfile(os.path.join(p, "include", "pinocchio", "algorithm", "rnea.hpp")):
        print(os.path.realpath(p)); break
]=]
      OUTPUT_VARIABLE _fd_pin_prefix OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  endif()
endif()

set(_fd_have_pin OFF)
if(NOT "${_fd_pin_prefix}" STREQUAL "${_FLEXDYN_PIN_PREFIX_USED}")  # prefix changed: search again
  unset(FLEXDYN_PIN_PARSERS_LIB CACHE)
  unset(FLEXDYN_PIN_DEFAULT_LIB CACHE)
  unset(FLEXDYN_PIN_BOOST_SER_LIB CACHE)
  unset(FLEXDYN_PIN_URDFDOM_LIB CACHE)
  set(_FLEXDYN_PIN_PREFIX_USED "${_fd_pin_prefix}" CACHE INTERNAL "")
endif()
if(FLEXDYN_BENCH_PINOCCHIO AND _fd_pin_prefix)
  find_library(FLEXDYN_PIN_PARSERS_LIB pinocchio_parsers PATHS "${_fd_pin_prefix}/lib" NO_DEFAULT_PATH)
  find_library(FLEXDYN_PIN_DEFAULT_LIB pinocchio_default PATHS "${_fd_pin_prefix}/lib" NO_DEFAULT_PATH)
  find_library(FLEXDYN_PIN_BOOST_SER_LIB boost_serialization PATHS "${_fd_pin_prefix}/lib" NO_DEFAULT_PATH)
  find_library(FLEXDYN_PIN_URDFDOM_LIB urdfdom_model PATHS "${_fd_pin_prefix}/lib" NO_DEFAULT_PATH)
  if(FLEXDYN_PIN_PARSERS_LIB AND FLEXDYN_PIN_DEFAULT_LIB AND FLEXDYN_PIN_BOOST_SER_LIB AND FLEXDYN_PIN_URDFDOM_LIB
     AND EXISTS "${_fd_pin_prefix}/include/eigen3/Eigen/Core"
     AND EXISTS "${_fd_pin_prefix}/include/urdfdom_headers/urdf_model/model.h")
    set(_fd_have_pin ON)
  endif()
endif()

if(NOT FLEXDYN_BENCH_ROBOTS_DIR AND _fd_pin_prefix
   AND EXISTS "${_fd_pin_prefix}/share/example-robot-data/robots")
  set(FLEXDYN_BENCH_ROBOTS_DIR "${_fd_pin_prefix}/share/example-robot-data/robots")
endif()

# --- the timing binary ---------------------------------------------------------------------------
add_executable(flexdyn_bench_timing EXCLUDE_FROM_ALL timing.cpp)
target_link_libraries(flexdyn_bench_timing PRIVATE flexdyn::flexdyn ${CMAKE_DL_LIBS})
target_compile_options(flexdyn_bench_timing PRIVATE -Wall -Wextra)
target_compile_definitions(flexdyn_bench_timing PRIVATE
  "FLEXDYN_BENCH_ROBOTS_DIR=\"${FLEXDYN_BENCH_ROBOTS_DIR}\""
  "FLEXDYN_BENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\""
  "FLEXDYN_BENCH_MODELS_DIR=\"${PROJECT_SOURCE_DIR}/models\"")
add_custom_target(bench DEPENDS flexdyn_bench_timing)

if(_fd_have_pin)
  set(_fd_urdfh_version "3.0.0")
  set(_fd_vfile "${_fd_pin_prefix}/lib/urdfdom_headers/cmake/urdfdom_headers-config-version.cmake")
  if(EXISTS "${_fd_vfile}")
    file(STRINGS "${_fd_vfile}" _fd_vline REGEX "^set\\(PACKAGE_VERSION \"[0-9]+\\.[0-9]+\\.[0-9]+\"\\)")
    if(_fd_vline MATCHES "\"([0-9]+\\.[0-9]+\\.[0-9]+)\"")
      set(_fd_urdfh_version "${CMAKE_MATCH_1}")
    endif()
  endif()
  string(REPLACE "." ";" _fd_urdfh_parts "${_fd_urdfh_version}")
  list(GET _fd_urdfh_parts 0 _fd_urdfh_major)
  list(GET _fd_urdfh_parts 1 _fd_urdfh_minor)
  list(GET _fd_urdfh_parts 2 _fd_urdfh_patch)

  # Header-only Pinocchio (no PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION): the algorithms are compiled
  # here with the same -O3 -DNDEBUG (CMAKE_CXX_FLAGS_RELEASE) as flexdyn. Never link flexdyn here.
  add_library(flexdyn_pinocchio_reference SHARED EXCLUDE_FROM_ALL pinocchio_reference.cpp)
  target_include_directories(flexdyn_pinocchio_reference SYSTEM PRIVATE
    "${_fd_pin_prefix}/include"
    "${_fd_pin_prefix}/include/eigen3"
    "${_fd_pin_prefix}/include/urdfdom_headers")
  target_compile_definitions(flexdyn_pinocchio_reference PRIVATE
    BOOST_MPL_LIMIT_LIST_SIZE=30 BOOST_MPL_LIMIT_VECTOR_SIZE=30 BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS
    BOOST_FUSION_INVOKE_MAX_ARITY=12
    PINOCCHIO_WITH_URDFDOM
    PINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=${_fd_urdfh_major}
    PINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=${_fd_urdfh_minor}
    PINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=${_fd_urdfh_patch}
    FDPIN_BUILDING)
  target_compile_options(flexdyn_pinocchio_reference PRIVATE -Wno-deprecated-declarations)
  set_target_properties(flexdyn_pinocchio_reference PROPERTIES
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    BUILD_RPATH "${_fd_pin_prefix}/lib")
  target_link_libraries(flexdyn_pinocchio_reference PRIVATE
    "${FLEXDYN_PIN_PARSERS_LIB}" "${FLEXDYN_PIN_DEFAULT_LIB}" "${FLEXDYN_PIN_BOOST_SER_LIB}"
    "${FLEXDYN_PIN_URDFDOM_LIB}")
  target_link_options(flexdyn_pinocchio_reference PRIVATE -Wl,--no-undefined)

  add_dependencies(flexdyn_bench_timing flexdyn_pinocchio_reference)
  add_dependencies(bench flexdyn_pinocchio_reference)
  target_compile_definitions(flexdyn_bench_timing PRIVATE
    FLEXDYN_HAVE_PINOCCHIO_REFERENCE
    "FLEXDYN_PINOCCHIO_REFERENCE_PATH=\"$<TARGET_FILE:flexdyn_pinocchio_reference>\"")
  message(STATUS "flexdyn bench: Pinocchio reference from ${_fd_pin_prefix} (urdfdom_headers ${_fd_urdfh_version})")
elseif(FLEXDYN_BENCH_PINOCCHIO)
  message(STATUS "flexdyn bench: Pinocchio wheel (pip install pin) not found; "
                 "the timing bench will time flexdyn alone (set FLEXDYN_PINOCCHIO_PREFIX to its cmeel.prefix)")
else()
  message(STATUS "flexdyn bench: FLEXDYN_BENCH_PINOCCHIO is OFF; the timing bench will time flexdyn alone")
endif()
if(FLEXDYN_BENCH_ROBOTS_DIR)
  message(STATUS "flexdyn bench: robots from ${FLEXDYN_BENCH_ROBOTS_DIR}")
else()
  message(STATUS "flexdyn bench: example-robot-data not found; only generated chains will be timed (--robots DIR)")
endif()

# Operation counts with the counting scalar (cheap to build: part of the default build).
add_executable(flexdyn_bench_opcount opcount.cpp)
target_link_libraries(flexdyn_bench_opcount PRIVATE flexdyn::flexdyn)
target_compile_options(flexdyn_bench_opcount PRIVATE -Wall -Wextra)
target_compile_definitions(flexdyn_bench_opcount PRIVATE "FLEXDYN_BENCH_MODELS_DIR=\"${PROJECT_SOURCE_DIR}/models\"")

# Scaling of compliant forward dynamics with n: built by default (so every build checks it compiles), run by `make bench`.
add_executable(flexdyn_bench_scaling scaling.cpp)
target_link_libraries(flexdyn_bench_scaling PRIVATE flexdyn::flexdyn)
add_dependencies(bench flexdyn_bench_scaling)

# MuJoCo as a peer in the work-precision study (pip wheel `mujoco`, benchmark only): the wheel ships
# its C headers and libmujoco.so; MuJoCo's C API takes plain arrays, so flexdyn links it directly.
option(FLEXDYN_BENCH_MUJOCO "Time MuJoCo (pip wheel 'mujoco') on the seed arm in the work-precision study" ON)
set(FLEXDYN_MUJOCO_DIR "" CACHE PATH "the mujoco wheel's package directory (empty: ask the Python interpreter)")
set(_fd_mj_dir "${FLEXDYN_MUJOCO_DIR}")
if(FLEXDYN_BENCH_MUJOCO AND NOT _fd_mj_dir)
  find_program(FLEXDYN_BENCH_PYTHON NAMES python3 python)
  if(FLEXDYN_BENCH_PYTHON)
    execute_process(
      COMMAND "${FLEXDYN_BENCH_PYTHON}" -c "import mujoco, os; print(os.path.dirname(os.path.realpath(mujoco.__file__)))"
      OUTPUT_VARIABLE _fd_mj_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  endif()
endif()
set(_fd_mj_lib "")
if(FLEXDYN_BENCH_MUJOCO AND _fd_mj_dir AND EXISTS "${_fd_mj_dir}/include/mujoco/mujoco.h")
  file(GLOB _fd_mj_libs "${_fd_mj_dir}/libmujoco.so*")
  if(_fd_mj_libs)
    list(GET _fd_mj_libs 0 _fd_mj_lib)
  endif()
endif()
if(_fd_mj_lib)
  add_executable(flexdyn_bench_mujoco mujoco_peer.cpp)  # built by default: its test runs it
  target_include_directories(flexdyn_bench_mujoco SYSTEM PRIVATE "${_fd_mj_dir}/include")
  target_link_libraries(flexdyn_bench_mujoco PRIVATE flexdyn::flexdyn "${_fd_mj_lib}")
  target_compile_options(flexdyn_bench_mujoco PRIVATE -Wall -Wextra)
  set_target_properties(flexdyn_bench_mujoco PROPERTIES BUILD_RPATH "${_fd_mj_dir}")
  add_dependencies(bench flexdyn_bench_mujoco)
  message(STATUS "flexdyn bench: MuJoCo from ${_fd_mj_lib}")
else()
  message(STATUS "flexdyn bench: MuJoCo wheel (pip install mujoco) not found; the work-precision study runs without it")
endif()
