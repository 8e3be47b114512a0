# The Python bindings: the _stepmap extension module (pybind11) and the `stepmap` package around
# it, laid out in the build tree as ${PROJECT_BINARY_DIR}/python/stepmap/ (put
# ${PROJECT_BINARY_DIR}/python on PYTHONPATH) and installed to
# <prefix>/lib/python3/dist-packages/stepmap (Debian's layout for /usr/bin/python3).
# Without Python's development files or pybind11 the bindings are skipped, saying so; nothing else
# depends on them. NumPy is needed at run time only.

# Debian's interpreter (with python3-numpy and python3-pytest) rather than whatever python3 comes
# first on PATH, unless the user named one.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the bindings are built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 CONFIG)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python bindings: skipped (Python3 development files found: ${Python3_FOUND}, "
                 "pybind11 found: ${pybind11_FOUND}; install python3-dev and pybind11-dev)")
  return()
endif()

execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE numpy_missing
                OUTPUT_QUIET ERROR_QUIET)
if(numpy_missing)
  message(WARNING "Python bindings: ${Python3_EXECUTABLE} has no numpy; `import stepmap` will "
                  "fail until it does (python3-numpy)")
endif()

set(STEPMAP_PYTHON_INSTALL_DIR lib/python3/dist-packages/stepmap
    CACHE STRING "Where the stepmap Python package is installed, relative to the prefix")
message(STATUS "Python bindings: ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 "
               "${pybind11_VERSION}; installed to ${STEPMAP_PYTHON_INSTALL_DIR}")

# NO_EXTRAS: no link-time optimisation of the module (the libraries it links are not built for
# it, and it doubles the link on small machines).
pybind11_add_module(stepmap_python NO_EXTRAS stepmap_module.cpp bind_files.cpp bind_mapping.cpp
                    bind_planner.cpp bind_recording.cpp)
set_target_properties(stepmap_python PROPERTIES OUTPUT_NAME _stepmap
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/stepmap)
target_link_libraries(stepmap_python PRIVATE stepmap_options stepmap_mapping stepmap_planner
                      stepmap_loop stepmap_localize stepmap_core stepmap_runtime)
configure_file(stepmap/__init__.py ${PROJECT_BINARY_DIR}/python/stepmap/__init__.py COPYONLY)

install(TARGETS stepmap_python LIBRARY DESTINATION ${STEPMAP_PYTHON_INSTALL_DIR})
install(FILES stepmap/__init__.py DESTINATION ${STEPMAP_PYTHON_INSTALL_DIR})
