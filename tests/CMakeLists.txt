find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB FF_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
if(FF_SANITIZE)
  # Under the sanitizers, the tests that exercise memory: kernels, parsers, checkpoints, the
  # step in one process, the hardening and CLI cases. The long studies and the runs that repeat
  # the step for physics (the Release suite runs them) are left out, and MPI is off.
  foreach(long study heart_run divfree_run implicit cli_streamed torus relax mpi mpi_faults
      mpi_pressure sources_run own_structure_run bending_run)
    list(REMOVE_ITEM FF_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${long}.cpp)
  endforeach()
endif()
# the fuzz targets, replayed on tests/corpus by test_fuzz_corpus.cpp
file(GLOB FF_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
add_executable(ff_tests ${FF_TESTS} ${FF_FUZZ_TARGETS})
target_link_libraries(ff_tests PRIVATE ffcore GTest::gtest_main)
target_compile_definitions(ff_tests PRIVATE FF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FF_BINARY="$<TARGET_FILE:fiberflow>")
add_dependencies(ff_tests fiberflow)
# The MPI runs (tests/test_mpi.cpp) through mpiexec: with MPI, not under the sanitizers.
if(FF_WITH_MPI AND NOT FF_SANITIZE AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(ff_tests PRIVATE FF_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
gtest_discover_tests(ff_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
if(NOT FF_SANITIZE)
  add_test(NAME Install.TheExampleBuildsAgainstTheInstalledPackage
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_example.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(Install.TheExampleBuildsAgainstTheInstalledPackage PROPERTIES TIMEOUT 600)
endif()
