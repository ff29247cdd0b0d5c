# graspd: capture server for hand-grasping motion-capture labs. One static library per folder; see README.
cmake_minimum_required(VERSION 3.25)
project(graspd VERSION 0.1.0 DESCRIPTION "Grasp capture and prediction daemon" LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(GRASPD_WERROR "Treat warnings as errors (on in CI)" OFF)
option(GRASPD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRASPD_TESTS "Build the test suite" ON)
option(GRASPD_BENCH "Build the benchmarks in bench/" ON)
option(GRASPD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

include(GNUInstallDirs)
include(cmake/GraspdTargets.cmake)
include(cmake/GraspdDependencies.cmake)

# Dependency DAG (the data flow's direction; docs/architecture.md):
#   core <- protocol, drivers, fusion, matcher; importers <- matcher; recorder <- drivers, fusion, protocol;
#   capture <- all of those; mqtt <- capture; daemon <- capture, mqtt; tools <- everything
add_subdirectory(core)
add_subdirectory(protocol)
add_subdirectory(drivers)
add_subdirectory(fusion)
add_subdirectory(matcher)
add_subdirectory(importers)
add_subdirectory(recorder)
add_subdirectory(capture)
add_subdirectory(mqtt)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(udev)
add_subdirectory(systemd)
graspd_check_compiled("sources" PATTERNS *.cpp *.proto
  DIRS ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/protocol ${PROJECT_SOURCE_DIR}/drivers
       ${PROJECT_SOURCE_DIR}/fusion ${PROJECT_SOURCE_DIR}/matcher ${PROJECT_SOURCE_DIR}/importers
       ${PROJECT_SOURCE_DIR}/recorder ${PROJECT_SOURCE_DIR}/capture ${PROJECT_SOURCE_DIR}/mqtt ${PROJECT_SOURCE_DIR}/daemon
       ${PROJECT_SOURCE_DIR}/tools)

if(GRASPD_TESTS OR GRASPD_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRASPD_BENCH)
  add_subdirectory(bench)
endif()
