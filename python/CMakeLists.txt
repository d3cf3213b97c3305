# The Python module `sightline` (pybind11 from Debian): built into <build>/python/, installed to
# <prefix>/lib/python3.X/dist-packages, where Debian's python3 looks under /usr and /usr/local.
# pybind11 is found by the top-level CMakeLists.txt, which adds this folder only when it is.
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
