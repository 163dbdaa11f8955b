find_package(yaml-cpp REQUIRED)

# The scenario: its type, the YAML parser and the defaults derived from it.
# Its own library so that a parser-only build (the fuzz target) and users
# who read scenario files without running them need neither SUNDIALS nor Boost.
add_library(fivebar_scenario scenario.cpp input_file.cpp controller_types.cpp)
add_library(fivebar::scenario ALIAS fivebar_scenario)
target_link_libraries(fivebar_scenario
  PUBLIC fivebar_model fivebar_controller fivebar_plant fivebar_dae_options fivebar_ode_options nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp $<BUILD_INTERFACE:fivebar_flags>)
if(FIVEBAR_FUZZ)
  return()
endif()

add_library(fivebar_validation runner.cpp verdict.cpp run_directory.cpp output.cpp sweep.cpp sweep_run.cpp)
add_library(fivebar::validation ALIAS fivebar_validation)
target_link_libraries(fivebar_validation
  PUBLIC fivebar_scenario fivebar_model fivebar_controller fivebar_plant fivebar_dae fivebar_ode nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp $<BUILD_INTERFACE:fivebar_flags>)
