# A stand-alone CMake project that uses an installed gpiftc (CI builds it against the install tree):
#
#   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGPIFTC_BUILD_TESTS=OFF && cmake --install build --prefix /opt/gpiftc
#   cmake -S examples/consumer -B consumer-build -DCMAKE_PREFIX_PATH="/opt/gpiftc;<dir holding Eigen>"
#   cmake --build consumer-build && ctest --test-dir consumer-build
#
# Eigen 3.4 must be findable too (gpiftcConfig.cmake looks it up with find_dependency): a system
# Eigen (libeigen3-dev), or PyPI's cmeel-eigen, whose site-packages directory is then the prefix.
cmake_minimum_required(VERSION 3.18)
project(gpiftc_consumer LANGUAGES CXX)

find_package(gpiftc 0.1 CONFIG REQUIRED)
message(STATUS "gpiftc ${gpiftc_VERSION} from ${gpiftc_DIR}")

add_executable(gpiftc_consumer main.cpp)
target_link_libraries(gpiftc_consumer PRIVATE gpiftc::gpiftc)

enable_testing()
add_test(NAME gpiftc_consumer COMMAND gpiftc_consumer)
