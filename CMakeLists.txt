cmake_minimum_required(VERSION 3.25)
project(fivebar VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Verification framework for controllers of a planar five-bar parallel robot")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FIVEBAR_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(FIVEBAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FIVEBAR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FIVEBAR_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(FIVEBAR_FUZZ "Build only the scenario-parser fuzz target (clang, libFuzzer)" OFF)

include(cmake/warnings.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

if(FIVEBAR_FUZZ)
  add_subdirectory(model)
  add_subdirectory(controller)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(model)
add_subdirectory(controller)
add_subdirectory(plant)
add_subdirectory(dae)
add_subdirectory(ode)
add_subdirectory(validation)
add_subdirectory(report)
add_subdirectory(app)

if(FIVEBAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)  # the micro-benchmarks inside only with FIVEBAR_BUILD_BENCHMARKS
