cmake_minimum_required(VERSION 3.25)
project(fivebar VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Verification framework for controllers of a planar five-bar parallel robot")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FIVEBAR_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(FIVEBAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Built into someone else's project (add_subdirectory), fivebar is a library:
# its tests, benchmarks and tools are off unless asked for.
option(FIVEBAR_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(FIVEBAR_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
option(FIVEBAR_BUILD_TOOLS "Build the study and paper-page tools (bench/, report/)" ${PROJECT_IS_TOP_LEVEL})
option(FIVEBAR_FUZZ "Build only the scenario-parser fuzz target (clang, libFuzzer)" OFF)
option(FIVEBAR_BUILD_PYTHON "Build the Python module (pybind11, numpy; docs/python.md)" ${PROJECT_IS_TOP_LEVEL})
option(FIVEBAR_MPI "Build the MPI sweep engine: mpirun -n P fivebar sweep (Open MPI; docs/sweeps.md)" OFF)
option(FIVEBAR_INSTALL "Generate the install rules and the CMake package" ${PROJECT_IS_TOP_LEVEL})

# Static libraries by default, position independent so that a shared
# library or a Python module can link them (BUILD_SHARED_LIBS=ON for shared).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
include(cmake/warnings.cmake)
include(cmake/sundials_version.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

if(FIVEBAR_FUZZ)
  add_subdirectory(model)
  add_subdirectory(controller)
  add_subdirectory(plant)
  add_subdirectory(dae)  # only its options library in a fuzz build
  add_subdirectory(ode)
  add_subdirectory(validation)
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

# fivebar::fivebar: one target that brings every library (docs/library.md)
add_library(fivebar_all INTERFACE)
add_library(fivebar::fivebar ALIAS fivebar_all)
target_link_libraries(fivebar_all INTERFACE fivebar_validation fivebar_report)
set_target_properties(fivebar_all PROPERTIES EXPORT_NAME fivebar)

if(FIVEBAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# Not under the sanitizers: the module would load into an uninstrumented
# interpreter, which cannot host ASan's runtime.
if(FIVEBAR_BUILD_PYTHON AND NOT FIVEBAR_SANITIZE)
  add_subdirectory(python)
endif()
if(FIVEBAR_BUILD_TOOLS OR FIVEBAR_BUILD_TESTS)
  add_subdirectory(bench)  # the micro-benchmarks inside only with FIVEBAR_BUILD_BENCHMARKS
endif()

if(FIVEBAR_INSTALL)
  include(cmake/install.cmake)
endif()
