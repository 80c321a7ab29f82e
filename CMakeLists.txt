cmake_minimum_required(VERSION 3.18)
# The version is stated once, in python/gpiftc/__init__.py (pyproject.toml reads it too).
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/python/gpiftc/__init__.py" _gpiftc_version_line REGEX "^__version__ = ")
string(REGEX REPLACE "^__version__ = \"([0-9.]+)\".*$" "\\1" _gpiftc_version "${_gpiftc_version_line}")
project(gpiftc VERSION ${_gpiftc_version} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Eigen 3.4: the PyPI build requirement cmeel-eigen (under site-packages/cmeel.prefix) or a system
# install (Debian's libeigen3-dev). Every sys.path entry of the Python doing the build is a prefix.
if(SKBUILD)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
else()
  find_package(Python COMPONENTS Interpreter QUIET)
endif()
if(Python_EXECUTABLE)
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import sys; print(';'.join(p for p in sys.path if p))"
                  OUTPUT_VARIABLE _gpiftc_sys_path OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND CMAKE_PREFIX_PATH ${_gpiftc_sys_path})
endif()
find_package(Eigen3 3.4 CONFIG REQUIRED PATH_SUFFIXES cmeel.prefix/share/eigen3/cmake)

# Pinocchio (libpinocchio from PyPI, a cmeel package: its CMake configs, and those of its
# dependencies urdfdom, console_bridge, Boost, coal, ..., are under site-packages/cmeel.prefix).
# Defines the interface target gpiftc_pinocchio: Pinocchio's model, algorithms and URDF parser.
macro(gpiftc_find_pinocchio)
  foreach(_gpiftc_prefix IN LISTS _gpiftc_sys_path)
    if(EXISTS "${_gpiftc_prefix}/cmeel.prefix")
      list(APPEND CMAKE_PREFIX_PATH "${_gpiftc_prefix}/cmeel.prefix")
    endif()
  endforeach()
  find_package(pinocchio 4.1 CONFIG ${ARGN})
  find_package(console_bridge CONFIG ${ARGN})  # urdfdom's logger: the loader reads the parser's messages
  if(pinocchio_FOUND AND console_bridge_FOUND AND NOT TARGET gpiftc_pinocchio)
    add_library(gpiftc_pinocchio INTERFACE)
    target_link_libraries(gpiftc_pinocchio INTERFACE pinocchio::pinocchio_default pinocchio::pinocchio_parsers
                                                     console_bridge::console_bridge)
  endif()
endmacro()

# The header-only kernel.
add_library(gpiftc INTERFACE)
add_library(gpiftc::gpiftc ALIAS gpiftc)
target_include_directories(gpiftc INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
                                            $<INSTALL_INTERFACE:include>)
target_link_libraries(gpiftc INTERFACE Eigen3::Eigen)
target_compile_features(gpiftc INTERFACE cxx_std_17)

if(SKBUILD)
  # The Python extension (pip install .).
  find_package(pybind11 3 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE bindings/module.cpp bindings/config.cpp bindings/runs.cpp bindings/batch.cpp)
  target_link_libraries(_core PRIVATE gpiftc)
  install(TARGETS _core LIBRARY DESTINATION gpiftc)

  # The robots module (URDF through Pinocchio): always built, against libpinocchio from the build
  # requirements; it imports only where the robots extra installs libpinocchio (_core never links it).
  gpiftc_find_pinocchio(REQUIRED)
  # NO_EXTRAS: no link-time optimization here: over Pinocchio's templates it costs minutes of build
  # (README command 1); the robot's dynamics are Pinocchio's precompiled algorithms either way.
  pybind11_add_module(_robots MODULE NO_EXTRAS bindings/robots.cpp bindings/runs.cpp bindings/batch.cpp)
  # One translation unit: Pinocchio's headers (with coal's and Boost's) are parsed, and the URDF
  # plant's runs instantiated, once instead of once per source file.
  set_target_properties(_robots PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  target_link_libraries(_robots PRIVATE gpiftc gpiftc_pinocchio)
  # runs.cpp and batch.cpp dispatch the URDF plants here (the built-in ones run in _core).
  target_compile_definitions(_robots PRIVATE GPIFTC_WITH_PINOCCHIO GPIFTC_DISPATCH_URDF_ONLY)
  # At run time the shared libraries come from the robots extra's wheels (libpinocchio, cmeel-boost,
  # cmeel-urdfdom, libcoal, ...), all in site-packages/cmeel.prefix/lib next to site-packages/gpiftc.
  set_target_properties(_robots PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
  install(TARGETS _robots LIBRARY DESTINATION gpiftc)
else()
  option(GPIFTC_BUILD_TESTS "Build the C++ tests" ON)
  option(GPIFTC_SANITIZE "Build the C++ tests with ASan and UBSan" OFF)
  option(GPIFTC_BUILD_EXAMPLES "Build examples/firmware_loop.cpp (-fno-exceptions -fno-rtti) as a test" OFF)
  option(GPIFTC_BUILD_C_API "Build the C API (gpiftc/c_api.h) as the static library gpiftc::c_api" ON)
  # AUTO: use Pinocchio when its CMake config is found (e.g. pip install libpinocchio in the venv of
  # Python_EXECUTABLE); ON: require it; OFF: never. Defines the target gpiftc_pinocchio for C++ tests.
  set(GPIFTC_WITH_PINOCCHIO AUTO CACHE STRING "Find Pinocchio for the robot C++ tests (AUTO, ON, OFF)")
  set_property(CACHE GPIFTC_WITH_PINOCCHIO PROPERTY STRINGS AUTO ON OFF)
  if(GPIFTC_WITH_PINOCCHIO STREQUAL "ON")
    gpiftc_find_pinocchio(REQUIRED)
  elseif(GPIFTC_WITH_PINOCCHIO STREQUAL "AUTO")
    gpiftc_find_pinocchio(QUIET)
  elseif(NOT GPIFTC_WITH_PINOCCHIO STREQUAL "OFF")
    message(FATAL_ERROR "GPIFTC_WITH_PINOCCHIO must be AUTO, ON or OFF, got '${GPIFTC_WITH_PINOCCHIO}'")
  endif()
  if(TARGET gpiftc_pinocchio)
    message(STATUS "gpiftc: Pinocchio ${pinocchio_VERSION} found (target gpiftc_pinocchio)")
  endif()
  if(GPIFTC_BUILD_C_API)
    # The controller for C callers: FtcController around PD+ for the pendulum and the arm, float
    # and double, in caller-owned storage (cpp/src/c_api.cpp, c_api_design.cpp).
    enable_language(C)
    add_library(gpiftc_c_api STATIC cpp/src/c_api.cpp cpp/src/c_api_design.cpp)
    add_library(gpiftc::c_api ALIAS gpiftc_c_api)
    target_link_libraries(gpiftc_c_api PUBLIC gpiftc)
    set_target_properties(gpiftc_c_api PROPERTIES EXPORT_NAME c_api OUTPUT_NAME gpiftc_c POSITION_INDEPENDENT_CODE ON)
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
      target_compile_options(gpiftc_c_api PRIVATE -Wall -Wextra -ffunction-sections -fdata-sections)
    endif()
  endif()
  if(GPIFTC_BUILD_TESTS OR GPIFTC_BUILD_EXAMPLES)
    enable_testing()
  endif()
  if(GPIFTC_BUILD_TESTS)
    add_subdirectory(cpp/tests)
  endif()
  if(GPIFTC_BUILD_EXAMPLES)
    # The fixed-rate loop as firmware builds it: no exceptions, no RTTI (constructors then report
    # invalid parameters through is_valid()/status() instead of throwing).
    add_executable(gpiftc_firmware_loop examples/firmware_loop.cpp)
    target_link_libraries(gpiftc_firmware_loop PRIVATE gpiftc::gpiftc)
    if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
      target_compile_options(gpiftc_firmware_loop PRIVATE -fno-exceptions -fno-rtti -Wall -Wextra)
    endif()
    add_test(NAME gpiftc.firmware_loop COMMAND gpiftc_firmware_loop)
  endif()
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY cpp/include/gpiftc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS gpiftc EXPORT gpiftcTargets)
  if(GPIFTC_BUILD_C_API)
    install(TARGETS gpiftc_c_api EXPORT gpiftcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  endif()
  install(EXPORT gpiftcTargets NAMESPACE gpiftc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gpiftc)
  configure_package_config_file(cmake/gpiftcConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/gpiftcConfig.cmake
                                INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gpiftc)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gpiftcConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gpiftcConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/gpiftcConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gpiftc)
endif()
