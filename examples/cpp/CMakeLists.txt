# An outside project on the installed package:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-example
cmake_minimum_required(VERSION 3.20)
project(fiberflow_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(fiberflow 0.9 REQUIRED)
add_executable(torus_volumes torus_volumes.cpp)
target_link_libraries(torus_volumes PRIVATE fiberflow::fiberflow)
