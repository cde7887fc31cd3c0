# A downstream project that uses an installed flexdyn.
cmake_minimum_required(VERSION 3.18)
project(flexdyn_consumer LANGUAGES CXX)
find_package(flexdyn CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE flexdyn::flexdyn)
