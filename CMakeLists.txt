cmake_minimum_required(VERSION 3.21)
project(filmcomp VERSION 1.0.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
# The static libraries also go into the Python module and into consumers' shared libraries.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Tests and benchmarks are this project's own: a parent project that add_subdirectory()s filmcomp
# gets the library and the program only, unless it asks.
option(FILMCOMP_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(FILMCOMP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(BUILD_SHARED_LIBS "Build libfilmcomp as a shared library (static by default)" OFF)
set(FILMCOMP_SANITIZE "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread'")

# Warnings and sanitizers are for filmcomp's own code, not a parent project's.
add_compile_options(-Wall -Wextra -Wpedantic)
if(FILMCOMP_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(FILMCOMP_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

include(GNUInstallDirs)
# Debian's CMake package configs for OpenImageIO and OpenColorIO point at wrong include folders;
# their pkg-config files are right. cmake/filmcompConfig.cmake.in finds them the same way.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)

configure_file(${PROJECT_SOURCE_DIR}/include/filmcomp/version.h.in ${PROJECT_BINARY_DIR}/include/filmcomp/version.h @ONLY)

# Only what include/filmcomp/ declares (FILMCOMP_API) is exported from the shared library; the
# nodes and kernels stay inside, so they can change without breaking programs linked to it.
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

# The numeric kernels (apertures, stains, the exact scatter): free functions with no graph, so
# they are tested and benchmarked on their own.
file(GLOB FILMCOMP_KERNEL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/nodes/kernels/*.cpp)
add_library(filmcomp_kernels OBJECT ${FILMCOMP_KERNEL_SOURCES})
target_include_directories(filmcomp_kernels PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR})

# The engine: every .cpp of graph/, engine/ and nodes/ (one node = one file pair there, so adding
# a node needs no edit here), compiled once for the library and for the tests, which also reach
# the private parts (nodes/, engine/) the library does not export.
file(GLOB_RECURSE FILMCOMP_SOURCES CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/graph/*.cpp ${PROJECT_SOURCE_DIR}/engine/*.cpp ${PROJECT_SOURCE_DIR}/nodes/*.cpp)
list(FILTER FILMCOMP_SOURCES EXCLUDE REGEX "/engine/cli/|/engine/python/|/nodes/kernels/")
# The shipped OCIO config, also compiled in (nodes/color_management.h says when it is used).
file(READ ${PROJECT_SOURCE_DIR}/nodes/ocio/config.ocio FILMCOMP_OCIO_CONFIG_TEXT)
configure_file(${PROJECT_SOURCE_DIR}/nodes/ocio/builtin_config.cpp.in ${PROJECT_BINARY_DIR}/generated/builtin_config.cpp @ONLY)
add_library(filmcomp_objects OBJECT ${FILMCOMP_SOURCES} ${PROJECT_BINARY_DIR}/generated/builtin_config.cpp)
target_include_directories(filmcomp_objects PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include
                                            ${PROJECT_SOURCE_DIR})
target_link_libraries(filmcomp_objects PUBLIC filmcomp_kernels PkgConfig::OIIO PkgConfig::OCIO TBB::tbb yaml-cpp
                                              ${CMAKE_DL_LIBS})

# What programs link: libfilmcomp.a (or .so) of both, seeing only include/filmcomp/.
add_library(filmcomp $<TARGET_OBJECTS:filmcomp_objects> $<TARGET_OBJECTS:filmcomp_kernels>)
add_library(filmcomp::filmcomp ALIAS filmcomp)
set_target_properties(filmcomp PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                          EXPORT_NAME filmcomp)
target_include_directories(filmcomp PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(filmcomp PUBLIC cxx_std_17)
target_link_libraries(filmcomp PRIVATE PkgConfig::OIIO PkgConfig::OCIO TBB::tbb yaml-cpp ${CMAKE_DL_LIBS})

# Tests and benchmarks link the objects, private parts included.
function(filmcomp_link_internals target)
  target_link_libraries(${target} PRIVATE filmcomp_objects filmcomp_kernels)
endfunction()

# The shipped OCIO config is found at run time beside the program or library (../share/filmcomp/ocio),
# so a build tree is laid out as an installed one: programs in bin/, the config in share/.
configure_file(${PROJECT_SOURCE_DIR}/nodes/ocio/config.ocio
               ${PROJECT_BINARY_DIR}/share/filmcomp/ocio/config.ocio COPYONLY)

file(GLOB FILMCOMP_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/engine/cli/*.cpp)
add_executable(filmcomp_cli ${FILMCOMP_CLI_SOURCES})
set_target_properties(filmcomp_cli PROPERTIES OUTPUT_NAME filmcomp
                      # An installed program finds libfilmcomp.so in ../lib wherever the prefix is moved.
                      INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_include_directories(filmcomp_cli PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(filmcomp_cli PRIVATE filmcomp)

add_executable(embed_example ${PROJECT_SOURCE_DIR}/examples/embed/embed.cpp)
target_link_libraries(embed_example PRIVATE filmcomp)

# --- Install and export (as OpenImageIO does) -----------------------------------------------------
# bin/filmcomp, lib/libfilmcomp.*, include/filmcomp/*.h (the public headers only), the CMake package
# (find_package(filmcomp) -> filmcomp::filmcomp), lib/pkgconfig/filmcomp.pc and share/filmcomp/.
install(TARGETS filmcomp_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS filmcomp EXPORT filmcompTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/filmcomp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/include/filmcomp/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/filmcomp)
install(FILES ${PROJECT_SOURCE_DIR}/nodes/ocio/config.ocio DESTINATION ${CMAKE_INSTALL_DATADIR}/filmcomp/ocio)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/filmcomp-completion.bash
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME filmcomp)

set(FILMCOMP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/filmcomp)
install(EXPORT filmcompTargets NAMESPACE filmcomp:: DESTINATION ${FILMCOMP_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/engine/package/filmcompConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/filmcompConfig.cmake INSTALL_DESTINATION ${FILMCOMP_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/filmcompConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/filmcompConfig.cmake ${PROJECT_BINARY_DIR}/filmcompConfigVersion.cmake
        DESTINATION ${FILMCOMP_CMAKE_DIR})

# pkg-config: a shared library needs only -lfilmcomp; a static one also its dependencies, which
# `pkg-config --static` adds from Requires.private and Libs.private.
file(RELATIVE_PATH FILMCOMP_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" FILMCOMP_PC_TO_PREFIX "${FILMCOMP_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/engine/package/filmcomp.pc.in ${PROJECT_BINARY_DIR}/filmcomp.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/filmcomp.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(FILMCOMP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB FILMCOMP_KERNEL_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/kernels/*.cpp)
  add_executable(filmcomp_kernel_tests ${FILMCOMP_KERNEL_TEST_SOURCES})
  target_link_libraries(filmcomp_kernel_tests PRIVATE filmcomp_kernels GTest::gtest_main)
  gtest_discover_tests(filmcomp_kernel_tests DISCOVERY_TIMEOUT 60)

  file(GLOB_RECURSE FILMCOMP_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/*.cpp)
  list(FILTER FILMCOMP_TEST_SOURCES EXCLUDE REGEX "/tests/(bench|fuzz|kernels)/")
  # The progress display is the program's own (engine/cli/), tested here too.
  add_executable(filmcomp_tests ${FILMCOMP_TEST_SOURCES} ${PROJECT_SOURCE_DIR}/engine/cli/progress_display.cpp)
  filmcomp_link_internals(filmcomp_tests)
  target_link_libraries(filmcomp_tests PRIVATE GTest::gmock GTest::gtest_main)
  target_compile_definitions(filmcomp_tests PRIVATE
    FILMCOMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FILMCOMP_CLI="$<TARGET_FILE:filmcomp_cli>")
  add_dependencies(filmcomp_tests filmcomp_cli)
  gtest_discover_tests(filmcomp_tests WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60)

  # Script-level checks, run through Debian's python3 (a python3 earlier on PATH may lack numpy).
  file(GLOB FILMCOMP_SCRIPT_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/scripts/test_*.py)
  foreach(script ${FILMCOMP_SCRIPT_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME script.${name} COMMAND /usr/bin/python3 ${script}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(script.${name} PROPERTIES
      ENVIRONMENT "FILMCOMP_CLI=$<TARGET_FILE:filmcomp_cli>;FILMCOMP_BUILD_DIR=${PROJECT_BINARY_DIR}"
      SKIP_RETURN_CODE 77)
  endforeach()
endif()

if(FILMCOMP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB FILMCOMP_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/bench/*.cpp)
  foreach(src ${FILMCOMP_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    filmcomp_link_internals(${name})
    target_link_libraries(${name} PRIVATE benchmark::benchmark)
  endforeach()
endif()

# On at top level; a parent project that add_subdirectory()s filmcomp need not have pybind11.
option(FILMCOMP_BUILD_PYTHON "Build the Python module" ${PROJECT_IS_TOP_LEVEL})
if(FILMCOMP_BUILD_PYTHON)
  add_subdirectory(engine/python)
endif()
