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

set(FILMCOMP_PYTHON_DIR lib/python3/dist-packages)
file(GLOB FILMCOMP_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no link-time optimisation of the module (slow, and noisy with GCC); it is glue.
pybind11_add_module(filmcomp_python MODULE NO_EXTRAS ${FILMCOMP_PYTHON_SOURCES})
set_target_properties(filmcomp_python PROPERTIES
  OUTPUT_NAME filmcomp
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${FILMCOMP_PYTHON_DIR}
  # A shared libfilmcomp is found from the installed module wherever the prefix is moved.
  INSTALL_RPATH "$ORIGIN/../../../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(filmcomp_python PRIVATE filmcomp)
install(TARGETS filmcomp_python LIBRARY DESTINATION ${FILMCOMP_PYTHON_DIR})
