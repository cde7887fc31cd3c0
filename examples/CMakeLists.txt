add_executable(flexdyn_demo demo.cpp)
target_link_libraries(flexdyn_demo PRIVATE flexdyn::flexdyn)
target_compile_definitions(flexdyn_demo PRIVATE FLEXDYN_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/models/planar_2r.urdf")
