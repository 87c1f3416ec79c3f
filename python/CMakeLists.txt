# The Python module `fiberflow` (pybind11), into build/python/: PYTHONPATH=build/python.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's, with its NumPy and matplotlib
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(STATUS "fiberflow: no pybind11, no Python module (tools/test installs pybind11-dev)")
  return()
endif()
pybind11_add_module(fiberflow_py fiberflow_module.cpp)
set_target_properties(fiberflow_py PROPERTIES OUTPUT_NAME fiberflow
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(fiberflow_py PRIVATE ffcore)
# pybind11 links the module with -flto: its LTRANS jobs in parallel, as GCC suggests (else the
# link says so in a warning)
target_link_options(fiberflow_py PRIVATE -flto=auto)
# lib/python3/dist-packages: on sys.path of Debian's python3 for the prefix /usr; else PYTHONPATH
install(TARGETS fiberflow_py LIBRARY DESTINATION lib/python3/dist-packages)
if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  add_test(NAME Python.Module COMMAND ${Python_EXECUTABLE} -m unittest -v test_module
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(Python.Module PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};FF_BINARY=$<TARGET_FILE:fiberflow>;FF_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  foreach(ex torus fibers_from_numpy)
    add_test(NAME Python.Example.${ex} COMMAND ${Python_EXECUTABLE}
      ${PROJECT_SOURCE_DIR}/examples/python/${ex}.py WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(Python.Example.${ex} PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};MPLBACKEND=Agg")
  endforeach()
  # docs/your-own-structure.md: every sh block of the tutorial, its assertions included
  add_test(NAME Docs.YourOwnStructure COMMAND ${PROJECT_SOURCE_DIR}/tests/run_doc.sh
    ${PROJECT_SOURCE_DIR}/docs/your-own-structure.md ${PROJECT_BINARY_DIR})
  set_tests_properties(Docs.YourOwnStructure PROPERTIES TIMEOUT 600)
endif()
