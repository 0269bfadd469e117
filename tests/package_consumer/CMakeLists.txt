# A program outside the vdwsph tree that uses the installed package (tests/package_test.cmake
# configures it against a fresh install prefix): find_package must find every dependency again
# and vdwsph::vdwsph must link on its own.
cmake_minimum_required(VERSION 3.25)
project(vdwsph_package_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(vdwsph 0.1 REQUIRED CONFIG)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vdwsph::vdwsph)
