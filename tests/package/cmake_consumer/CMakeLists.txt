# A program of someone else's, built against an installed filmcomp: the README's C++ example.
cmake_minimum_required(VERSION 3.21)
project(filmcomp_consumer LANGUAGES CXX)
find_package(filmcomp 1.0 REQUIRED)
add_executable(embed embed.cpp)
target_link_libraries(embed PRIVATE filmcomp::filmcomp)
