# Builds the mission program emitted by `mforge runtime emit` (the Makefile beside this file does the
# same without CMake). Cross-build with a toolchain file, e.g. -DCMAKE_CXX_COMPILER=aarch64-linux-gnu-g++.
cmake_minimum_required(VERSION 3.13)
project(mforge_mission LANGUAGES CXX)

file(GLOB MISSION_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/src/*.cpp)
add_executable(mission main.cpp mission_tables.cpp ${MISSION_RUNTIME_SOURCES})
target_include_directories(mission PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/runtime/include ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(mission PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
# The same flags as the Makefile: -ffp-contract=off keeps every platform's commands bit-identical.
target_compile_options(mission PRIVATE -std=c++17 -O2 -fno-exceptions -fno-rtti -ffp-contract=off -Wall -Wextra)
