# cmake --install: the program, the library, the public headers, a CMake package
# (find_package(fiberflow): target fiberflow::fiberflow) and fiberflow.pc.
# The public API: kernels/ and layout/ (the kernel library), solver/api/simulation.hpp (a run
# from a program) and solver/scene/scene.hpp (scenes); the rest of solver/ is private.
include(CMakePackageConfigHelpers)
set(FF_INC ${CMAKE_INSTALL_INCLUDEDIR}/fiberflow)
set(FF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/fiberflow)
install(TARGETS fiberflow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ffcore EXPORT fiberflowTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY kernels layout DESTINATION ${FF_INC} FILES_MATCHING PATTERN "*.hpp"
  PATTERN "*.inc")
install(FILES solver/api/simulation.hpp DESTINATION ${FF_INC}/solver/api)
install(FILES solver/scene/scene.hpp DESTINATION ${FF_INC}/solver/scene)
install(EXPORT fiberflowTargets NAMESPACE fiberflow:: DESTINATION ${FF_CMAKE_DIR})
configure_package_config_file(cmake/fiberflowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/fiberflowConfig.cmake INSTALL_DESTINATION ${FF_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/fiberflowConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fiberflowConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/fiberflowConfigVersion.cmake DESTINATION ${FF_CMAKE_DIR})
set(FF_PC_CFLAGS "-ffp-contract=off -fopenmp")
if(FF_NATIVE)
  string(APPEND FF_PC_CFLAGS " -march=native")
endif()
configure_file(cmake/fiberflow.pc.in ${CMAKE_CURRENT_BINARY_DIR}/fiberflow.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fiberflow.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
