# The `filmcomp` Python module (pybind11), built into lib/python3/dist-packages/ of the build tree
# as it is installed: PYTHONPATH=<build or prefix>/lib/python3/dist-packages finds it, and for
# prefix /usr it is where Debian's python3 looks. Literal "lib", not CMAKE_INSTALL_LIBDIR
# (lib/x86_64-linux-gnu): Debian's python3 looks for modules in lib/python3/dist-packages.
#
# Built for /usr/bin/python3 (the Python the tests and scripts use; a python3 earlier on PATH
# may lack numpy); set Python_EXECUTABLE to build for another.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the filmcomp module is built for")
find_package(Python 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

# The library's sources are every .cpp under engine/ (the top-level glob), these ones included:
# they are the module's alone. (Excluding /engine/python/ in that glob would make this moot.)
get_target_property(FILMCOMP_LIBRARY_SOURCES filmcomp SOURCES)
list(FILTER FILMCOMP_LIBRARY_SOURCES EXCLUDE REGEX "/engine/python/")
set_target_properties(filmcomp PROPERTIES SOURCES "${FILMCOMP_LIBRARY_SOURCES}")

set(FILMCOMP_PYTHON_DIR lib/python3/dist-packages)
file(GLOB FILMCOMP_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(filmcomp_python MODULE ${FILMCOMP_PYTHON_SOURCES})
set_target_properties(filmcomp_python PROPERTIES
  OUTPUT_NAME filmcomp
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${FILMCOMP_PYTHON_DIR})
target_link_libraries(filmcomp_python PRIVATE filmcomp)
install(TARGETS filmcomp_python LIBRARY DESTINATION ${FILMCOMP_PYTHON_DIR})

# The library finds its OpenColorIO config at ../share/filmcomp/ocio beside the program or the
# module holding it: for this module in the build tree that is lib/python3/share/. (Installed
# under /usr, /usr/bin/python3 finds /usr/share/filmcomp/ocio, which the CLI's install provides.)
configure_file(${CMAKE_SOURCE_DIR}/nodes/ocio/config.ocio
               ${CMAKE_BINARY_DIR}/lib/python3/share/filmcomp/ocio/config.ocio COPYONLY)
