# The URDF robot bench program (robot_tick_bench.cpp), configured and built by bench/run.py:
#   cmake -S bench -B build/bench/robots -DCMAKE_PREFIX_PATH=<site-packages>/cmeel.prefix \
#         -DBENCH_CXX_FLAGS="<the bench's flags>"
# Eigen, Pinocchio and urdfdom's logger (console_bridge) come from the CMake configs under the
# venv's cmeel.prefix (the bench and robots extras), as for the root project's gpiftc_pinocchio.
cmake_minimum_required(VERSION 3.18)
project(gpiftc_robot_bench LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# No -march=native: Eigen's alignment is part of libpinocchio's ABI (bench/run.py, compile_robot_bench).
set(BENCH_CXX_FLAGS "-O2 -DNDEBUG" CACHE STRING "compiler flags of the bench program")

find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(pinocchio 4.1 CONFIG REQUIRED)
find_package(console_bridge CONFIG REQUIRED)

add_executable(robot_tick_bench robot_tick_bench.cpp)
target_include_directories(robot_tick_bench PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../cpp/include")
target_link_libraries(robot_tick_bench PRIVATE Eigen3::Eigen pinocchio::pinocchio_default
                                               pinocchio::pinocchio_parsers console_bridge::console_bridge)
separate_arguments(_bench_flags UNIX_COMMAND "${BENCH_CXX_FLAGS}")
target_compile_options(robot_tick_bench PRIVATE ${_bench_flags})
# the URDF plant only in gpiftc::dispatch (as gpiftc._robots is built)
target_compile_definitions(robot_tick_bench PRIVATE GPIFTC_WITH_PINOCCHIO GPIFTC_DISPATCH_URDF_ONLY)
