cmake_minimum_required(VERSION 3.20)
project(fiberflow VERSION 0.9.0 LANGUAGES CXX)
include(GNUInstallDirs)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FF_NATIVE "Compile for the build machine (-march=native)" ON)
option(FF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FF_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(FF_PYTHON "Build the Python module (pybind11)" ON)
set(FF_MPI AUTO CACHE STRING
  "fiberflow run/bench-step over MPI ranks (z-slabs; OpenMPI, FFTW-MPI): AUTO (if found), ON, OFF")
option(FF_WERROR "Warnings in fiberflow's own code are errors (.ci/run)" OFF)
option(FF_FUZZ "Only the libFuzzer targets of the readers (clang; ASan + UBSan): tools/fuzz" OFF)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# Third-party headers (xsimd, toml++, CLI11, FFTW, GCC's intrinsics) come from system
# directories, whose warnings GCC does not report; kernels/simd.hpp silences GCC 12's own
# bug in its AVX-512 intrinsics where it includes them.
add_compile_options(-Wall -Wextra)
if(FF_WERROR)
  add_compile_options(-Werror)
endif()
# No silent FMA contraction (g++ contracts a*b + c by default in C++): the scalar reference
# rounds exactly as written, the SIMD kernels fuse where they say fmadd, and results do
# not depend on the compiler's choices.
add_compile_options(-ffp-contract=off)
if(FF_NATIVE)
  add_compile_options(-march=native)
endif()
if(FF_SANITIZE)
  # -O1: the sanitized build compiles in a third of the time of -O3 and still inlines. -g1: line
  # tables only (a report's stack has file:line), 2.5x faster to compile than -g (run.cpp: 94 s
  # against 241 s).
  set(CMAKE_CXX_FLAGS_RELEASE "-O1 -DNDEBUG")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

if(FF_FUZZ)
  set(CMAKE_CXX_FLAGS_RELEASE "-O1 -g1")  # assertions on; line tables for the reports
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3 fftw3f)
find_package(OpenMP REQUIRED)
find_package(xsimd REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# FFTW's OpenMP libraries have no pkg-config file of their own.
find_library(FFTW_OMP fftw3_omp REQUIRED)
find_library(FFTWF_OMP fftw3f_omp REQUIRED)

# The kernel library: header kernels plus the solver driver.
add_library(ffcore STATIC
  solver/api/simulation.cpp
  solver/store/central_memory.cpp
  solver/store/plane_store.cpp
  solver/scene/contractile.cpp
  solver/scene/fiber_file.cpp
  solver/scene/scene.cpp
  solver/scene/scene_keys.cpp
  solver/scene/fibers.cpp
  solver/scene/sources.cpp
  solver/scene/torus.cpp
  solver/scene/volume.cpp
  solver/output/atomic_file.cpp
  solver/output/checkpoint.cpp
  solver/output/field.cpp
  solver/output/frames.cpp
  solver/output/summary.cpp
  solver/output/vtk.cpp
  solver/commands/bench_step.cpp
  solver/commands/converge.cpp
  solver/commands/interrupt.cpp
  solver/commands/restart.cpp
  solver/commands/run.cpp
  solver/commands/setup.cpp
  solver/commands/stability.cpp
  solver/commands/tradeoff.cpp
  solver/commands/trial.cpp
  solver/ranks/errors.cpp
  solver/ranks/ib_solver_double.cpp
  solver/ranks/ib_solver_float.cpp
  solver/output/shared_file.cpp
  solver/ranks/slabs_none.cpp)
# xsimd's exported target names a library 'xtl' that Debian does not need: take its headers only.
target_compile_definitions(ffcore PRIVATE FF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FF_VERSION="${PROJECT_VERSION}")
target_include_directories(ffcore PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fiberflow> ${xsimd_INCLUDE_DIRS})
target_link_libraries(ffcore PUBLIC PkgConfig::FFTW ${FFTW_OMP} ${FFTWF_OMP}
  OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# The kernels are templates compiled in the user's code: the same target and rounding rules
# as the library's (one vector width on both sides of a call).
target_compile_options(ffcore INTERFACE -ffp-contract=off $<$<BOOL:${FF_NATIVE}>:-march=native>)
set_target_properties(ffcore PROPERTIES OUTPUT_NAME fiberflow EXPORT_NAME fiberflow
  POSITION_INDEPENDENT_CODE ON)
add_library(fiberflow::fiberflow ALIAS ffcore)

add_executable(fiberflow solver/commands/main.cpp)
# Regenerates kernels/fftw_wisdom.inc: build/ff_wisdom > kernels/fftw_wisdom.inc
add_executable(ff_wisdom tools/fft_wisdom.cpp)
target_link_libraries(ff_wisdom PRIVATE ffcore)
target_link_libraries(fiberflow PRIVATE ffcore CLI11::CLI11)
# MPI in the program only: the library (and the Python module) stay one process. The program's
# own slabs.cpp, built with MPI, takes the place of the library's one-process version.
set(FF_WITH_MPI OFF)
if(FF_MPI AND NOT FF_FUZZ)
  find_package(MPI QUIET COMPONENTS CXX)
  find_library(FFTW_MPI fftw3_mpi)
  find_library(FFTWF_MPI fftw3f_mpi)
  if(MPI_CXX_FOUND AND FFTW_MPI AND FFTWF_MPI)
    set(FF_WITH_MPI ON)
  elseif(FF_MPI STREQUAL "AUTO")
    message(STATUS "fiberflow: without MPI (no OpenMPI or FFTW-MPI; tools/setup installs "
      "libopenmpi-dev, openmpi-bin, libfftw3-mpi-dev)")
  else()
    message(FATAL_ERROR "FF_MPI: OpenMPI and FFTW-MPI not found (tools/setup installs "
      "libopenmpi-dev, openmpi-bin, libfftw3-mpi-dev; or configure with -DFF_MPI=OFF)")
  endif()
endif()
if(FF_WITH_MPI)
  add_library(ffmpi OBJECT solver/ranks/slabs.cpp solver/ranks/mpi_fft3d.cpp)
  target_link_libraries(ffmpi PRIVATE ffcore MPI::MPI_CXX)
  target_link_libraries(fiberflow PRIVATE ffmpi ${FFTW_MPI} ${FFTWF_MPI} MPI::MPI_CXX)
endif()

if(FF_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
include(cmake/install.cmake)
enable_testing()
if(FF_PYTHON AND NOT FF_SANITIZE)
  add_subdirectory(python)
endif()
find_package(GTest QUIET)
if(GTest_FOUND)
  add_subdirectory(tests)
else()
  message(STATUS "fiberflow: no GoogleTest, no tests (tools/test installs libgtest-dev)")
endif()
if(FF_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "fiberflow: no Google Benchmark, no benchmarks (tools/test installs "
      "libbenchmark-dev)")
  endif()
endif()
