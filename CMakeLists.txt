cmake_minimum_required(VERSION 3.20)
project(filmcomp VERSION 1.0.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# The static libraries also go into the Python module and into consumers' shared libraries.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(FILMCOMP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FILMCOMP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
set(FILMCOMP_SANITIZE "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread'")

add_compile_options(-Wall -Wextra -Wpedantic)
if(FILMCOMP_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(FILMCOMP_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

# Debian's CMake package configs for OpenImageIO and OpenColorIO point at wrong include folders;
# their pkg-config files are right.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)

# The engine library: every .cpp of graph/, engine/ and nodes/ (one node = one file pair there,
# so adding a node needs no edit here).
# The numeric kernels (apertures, stains, the exact scatter): free functions with no graph, so
# they are tested and benchmarked on their own.
file(GLOB FILMCOMP_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/nodes/kernels/*.cpp)
add_library(filmcomp_kernels STATIC ${FILMCOMP_KERNEL_SOURCES})
target_include_directories(filmcomp_kernels PUBLIC ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR})

file(GLOB_RECURSE FILMCOMP_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/graph/*.cpp ${CMAKE_SOURCE_DIR}/engine/*.cpp ${CMAKE_SOURCE_DIR}/nodes/*.cpp)
list(FILTER FILMCOMP_SOURCES EXCLUDE REGEX "/engine/cli/|/nodes/kernels/")
add_library(filmcomp STATIC ${FILMCOMP_SOURCES})
configure_file(${CMAKE_SOURCE_DIR}/include/filmcomp/version.h.in ${CMAKE_BINARY_DIR}/include/filmcomp/version.h @ONLY)
target_include_directories(filmcomp PUBLIC ${CMAKE_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(filmcomp PUBLIC filmcomp_kernels TBB::tbb PRIVATE PkgConfig::OIIO PkgConfig::OCIO yaml-cpp)
target_link_libraries(filmcomp PRIVATE ${CMAKE_DL_LIBS})
# The shipped OCIO config is found at run time beside the program (../share/filmcomp/ocio), so a
# build tree is laid out as an installed one: programs in bin/, the config in share/.
configure_file(${CMAKE_SOURCE_DIR}/nodes/ocio/config.ocio
               ${CMAKE_BINARY_DIR}/share/filmcomp/ocio/config.ocio COPYONLY)

file(GLOB FILMCOMP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/cli/*.cpp)
add_executable(filmcomp_cli ${FILMCOMP_CLI_SOURCES})
set_target_properties(filmcomp_cli PROPERTIES OUTPUT_NAME filmcomp)
target_include_directories(filmcomp_cli PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(filmcomp_cli PRIVATE filmcomp)
# The program and the config it finds beside it (share/ next to bin/); the library, headers and
# package files are not installed yet.
include(GNUInstallDirs)
install(TARGETS filmcomp_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_SOURCE_DIR}/nodes/ocio/config.ocio DESTINATION ${CMAKE_INSTALL_DATADIR}/filmcomp/ocio)

add_executable(embed_example ${CMAKE_SOURCE_DIR}/examples/embed/embed.cpp)
target_link_libraries(embed_example PRIVATE filmcomp)

if(FILMCOMP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB FILMCOMP_KERNEL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/kernels/*.cpp)
  add_executable(filmcomp_kernel_tests ${FILMCOMP_KERNEL_TEST_SOURCES})
  target_link_libraries(filmcomp_kernel_tests PRIVATE filmcomp_kernels GTest::gtest_main)
  gtest_discover_tests(filmcomp_kernel_tests DISCOVERY_TIMEOUT 60)

  file(GLOB_RECURSE FILMCOMP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  list(FILTER FILMCOMP_TEST_SOURCES EXCLUDE REGEX "/tests/(bench|fuzz|kernels)/")
  add_executable(filmcomp_tests ${FILMCOMP_TEST_SOURCES})
  target_include_directories(filmcomp_tests PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(filmcomp_tests PRIVATE filmcomp PkgConfig::OIIO GTest::gmock GTest::gtest_main)
  target_compile_definitions(filmcomp_tests PRIVATE
    FILMCOMP_SOURCE_DIR="${CMAKE_SOURCE_DIR}" FILMCOMP_CLI="$<TARGET_FILE:filmcomp_cli>")
  add_dependencies(filmcomp_tests filmcomp_cli)
  gtest_discover_tests(filmcomp_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_TIMEOUT 60)

  # Script-level checks, run through Debian's python3 (a python3 earlier on PATH may lack numpy).
  file(GLOB FILMCOMP_SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/scripts/test_*.py)
  foreach(script ${FILMCOMP_SCRIPT_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME script.${name} COMMAND /usr/bin/python3 ${script}
             WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
    set_tests_properties(script.${name} PROPERTIES
      ENVIRONMENT "FILMCOMP_CLI=$<TARGET_FILE:filmcomp_cli>;FILMCOMP_BUILD_DIR=${CMAKE_BINARY_DIR}")
  endforeach()
endif()

if(FILMCOMP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB FILMCOMP_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/bench/*.cpp)
  foreach(src ${FILMCOMP_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE filmcomp PkgConfig::OIIO benchmark::benchmark)
  endforeach()
endif()

option(FILMCOMP_BUILD_PYTHON "Build the Python module" ON)
if(FILMCOMP_BUILD_PYTHON)
  add_subdirectory(engine/python)
endif()
