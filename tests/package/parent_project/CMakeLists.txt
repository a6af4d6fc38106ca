# A parent project that builds filmcomp from its sources as a subproject.
cmake_minimum_required(VERSION 3.21)
project(filmcomp_parent LANGUAGES CXX)
add_subdirectory(${FILMCOMP_SOURCE_DIR} filmcomp)
add_executable(embed ${FILMCOMP_SOURCE_DIR}/examples/embed/embed.cpp)
target_link_libraries(embed PRIVATE filmcomp::filmcomp)
