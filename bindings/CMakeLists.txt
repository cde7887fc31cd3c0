# The pybind11 extension flexdyn._core (built by `pip install .` through scikit-build-core), one
# source per folder of the house (expose_<folder>.cpp) plus the shared conversions.
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core
  module.cpp
  convert.cpp
  expose_model.cpp
  expose_algorithm.cpp
  expose_compliant.cpp
  expose_small_deformation.cpp
  expose_drivetrain.cpp
  expose_closed_chain.cpp
  expose_rigid_loop.cpp
  expose_contact.cpp
  expose_simulation.cpp
  expose_analysis.cpp
  expose_estimation.cpp
  expose_calibration.cpp
  expose_io.cpp)
target_link_libraries(_core PRIVATE flexdyn::flexdyn)
# pybind11 and the public API parsed once, not once per expose_<folder>.cpp
target_precompile_headers(_core PRIVATE <pybind11/pybind11.h> <pybind11/eigen.h> <pybind11/numpy.h> <pybind11/stl.h>
                          <flexdyn/flexdyn.hpp>)

# Type stubs (_core.pyi) generated from the built module by pybind11-stubgen, shipped beside it with
# py.typed, so that type checkers and editors see every function's signature and docstring.
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pybind11_stubgen" RESULT_VARIABLE _fd_no_stubgen
                OUTPUT_QUIET ERROR_QUIET)
if(SKBUILD)
  set(_fd_stub_dir ${CMAKE_CURRENT_BINARY_DIR}/stubs)
else()
  set(_fd_stub_dir ${PROJECT_BINARY_DIR}/python/flexdyn)
endif()
# (not in a sanitized build: its module imports only with the sanitizer runtime preloaded)
if(_fd_no_stubgen EQUAL 0 AND NOT FLEXDYN_SANITIZE)
  add_custom_command(TARGET _core POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=$<TARGET_FILE_DIR:_core>
            "${Python_EXECUTABLE}" -m pybind11_stubgen _core -o ${_fd_stub_dir} --numpy-array-remove-parameters
            --ignore-invalid-expressions ".*" --exit-code
    COMMENT "flexdyn: type stubs _core.pyi (pybind11-stubgen)" VERBATIM)
  set(FLEXDYN_STUBS ${_fd_stub_dir}/_core.pyi)
elseif(NOT FLEXDYN_SANITIZE)
  message(WARNING "flexdyn: pybind11-stubgen not found (pip install pybind11-stubgen): no type stubs")
endif()
if(SKBUILD)
  install(TARGETS _core LIBRARY DESTINATION flexdyn COMPONENT python)
  if(FLEXDYN_STUBS)
    install(FILES ${FLEXDYN_STUBS} ${PROJECT_SOURCE_DIR}/python/flexdyn/py.typed DESTINATION flexdyn COMPONENT python)
  endif()
  # the shipped robot models, for the experiments (flexdyn.models_dir())
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION flexdyn/models COMPONENT python FILES_MATCHING PATTERN "*.urdf"
          PATTERN "*.drivetrain")
else()
  # Developer build: a complete package in <build>/python/flexdyn, importable with
  # PYTHONPATH=<build>/python (what `make test-python` does): the module and its stubs, and links to
  # the pure-Python files and subpackages of python/flexdyn (edits to them need no rebuild).
  set(_fd_pkg ${PROJECT_BINARY_DIR}/python/flexdyn)
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_fd_pkg})
  file(MAKE_DIRECTORY ${_fd_pkg})
  file(GLOB _fd_items CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/python/flexdyn
       ${PROJECT_SOURCE_DIR}/python/flexdyn/*)
  foreach(_fd_item IN LISTS _fd_items)
    if(NOT _fd_item MATCHES "^(_core.*|__pycache__)$")
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/python/flexdyn/${_fd_item} ${_fd_pkg}/${_fd_item} SYMBOLIC)
    endif()
  endforeach()
endif()
