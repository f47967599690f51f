cmake_minimum_required(VERSION 3.18)
project(stringnet VERSION 0.1.0 LANGUAGES CXX)

# Defaults suit a developer configuring by hand (core + tests). The wheel build
# (pyproject.toml) switches the module on and the tests off; an option() must
# not default to ${SKBUILD}, which scikit-build-core sets to 2 and option() reads as OFF.
option(STRINGNET_BUILD_PYTHON "Build the private _core Python module" OFF)
option(STRINGNET_BUILD_TESTS "Build the GoogleTest unit tests (ctest)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Debian's libeigen3-dev ships a CMake config; nothing is downloaded.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(stringnet_core STATIC
  cpp/src/validate.cpp
  cpp/src/blend.cpp
  cpp/src/potential.cpp
  cpp/src/superellipse.cpp
  cpp/src/virtual_agent.cpp
  cpp/src/barrier.cpp
  cpp/src/bounds.cpp
  cpp/src/params.cpp
  cpp/src/grid.cpp
  cpp/src/path.cpp
  cpp/src/reference.cpp
  cpp/src/gathering.cpp
  cpp/src/net_fit.cpp
  cpp/src/herd_route.cpp
  cpp/src/assignment.cpp
  cpp/src/scenario.cpp
  cpp/src/world.cpp
  cpp/src/flocking.cpp
  cpp/src/adversary.cpp
  cpp/src/safety.cpp
  cpp/src/defense.cpp
  cpp/src/supervision.cpp
  cpp/src/metrics.cpp
  cpp/src/swarms.cpp
  cpp/src/teams.cpp
  cpp/src/multi_defense.cpp
  cpp/src/simulator.cpp
)
target_include_directories(stringnet_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>)
target_link_libraries(stringnet_core PUBLIC Eigen3::Eigen)
target_compile_options(stringnet_core PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)

if(STRINGNET_BUILD_PYTHON)
  find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  find_package(Threads REQUIRED)
  pybind11_add_module(_core cpp/bindings/module.cpp)
  target_link_libraries(_core PRIVATE stringnet_core Threads::Threads)
  install(TARGETS _core LIBRARY DESTINATION stringnet)
  install(DIRECTORY scenarios/ DESTINATION stringnet/scenarios FILES_MATCHING PATTERN "*.toml")
  install(DIRECTORY campaigns/ DESTINATION stringnet/campaigns FILES_MATCHING PATTERN "*.toml")
endif()

if(STRINGNET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(cpp/tests)
endif()
