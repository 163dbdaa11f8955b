find_package(yaml-cpp REQUIRED)

# The scenario: its type, the YAML parser and the defaults derived from it.
# Its own library so that a parser-only build (the fuzz target) and users
# who read scenario files without running them need neither SUNDIALS nor Boost.
add_library(fivebar_scenario scenario.cpp input_file.cpp controller_types.cpp yaml_reader.cpp mechanism_file.cpp)
add_library(fivebar::scenario ALIAS fivebar_scenario)
target_link_libraries(fivebar_scenario
  PUBLIC fivebar_model fivebar_controller fivebar_plant fivebar_dae_options fivebar_ode_options nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp $<BUILD_INTERFACE:fivebar_flags>)
if(FIVEBAR_FUZZ)
  return()
endif()

add_library(fivebar_validation runner.cpp verdict.cpp run_directory.cpp output.cpp sweep.cpp sweep_run.cpp mechanism_run.cpp mechanism_output.cpp linkage_scenario.cpp)
add_library(fivebar::validation ALIAS fivebar_validation)
target_link_libraries(fivebar_validation
  PUBLIC fivebar_scenario fivebar_model fivebar_controller fivebar_plant fivebar_dae fivebar_ode nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp $<BUILD_INTERFACE:fivebar_flags>)

# The distributed sweep engine (sweep_mpi.hpp): its own library, built only
# with FIVEBAR_MPI, so that nothing else links MPI.
if(FIVEBAR_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API only: no MPI C++ bindings
  find_package(MPI 3.0 REQUIRED COMPONENTS CXX)
  add_library(fivebar_sweep_mpi sweep_mpi.cpp)
  target_link_libraries(fivebar_sweep_mpi PUBLIC fivebar_validation PRIVATE MPI::MPI_CXX $<BUILD_INTERFACE:fivebar_flags>)
endif()
