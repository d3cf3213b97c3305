# The Python module `sightline` (pybind11 from Debian): built into <build>/python/, installed to
# <prefix>/lib/python3.X/dist-packages, where Debian's python3 looks under /usr and /usr/local.
set(SIGHTLINE_PYTHON /usr/bin/python3 CACHE FILEPATH
    "Interpreter the Python module is built for (Debian's python3, which has numpy)")
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${SIGHTLINE_PYTHON})
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "pybind11 not found: the Python module is not built (Debian: pybind11-dev)")
  return()
endif()

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
pybind11_add_module(sightline_python ${sources})
set_target_properties(sightline_python PROPERTIES OUTPUT_NAME sightline
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(sightline_python PRIVATE sightline_experiments)
sightline_target_options(sightline_python)

set(SIGHTLINE_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")
install(TARGETS sightline_python LIBRARY DESTINATION ${SIGHTLINE_PYTHON_INSTALL_DIR})
set(SIGHTLINE_PYTHON_TESTED ${Python_EXECUTABLE} PARENT_SCOPE)
