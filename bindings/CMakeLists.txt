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
  expose_closed_chain.cpp
  expose_rigid_loop.cpp
  expose_simulation.cpp
  expose_analysis.cpp
  expose_io.cpp)
target_link_libraries(_core PRIVATE flexdyn::flexdyn)
if(SKBUILD)
  install(TARGETS _core LIBRARY DESTINATION flexdyn COMPONENT python)
  # the shipped robot models, for the experiments (flexdyn.models_dir())
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/ DESTINATION flexdyn/models COMPONENT python FILES_MATCHING PATTERN "*.urdf")
else()
  # Developer build: place the module next to the pure-Python package in the build tree.
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/flexdyn)
endif()
