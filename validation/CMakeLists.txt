find_package(yaml-cpp REQUIRED)

add_library(fivebar_validation scenario.cpp input_file.cpp runner.cpp verdict.cpp run_directory.cpp output.cpp)
target_link_libraries(fivebar_validation
  PUBLIC fivebar_model fivebar_controller fivebar_plant fivebar_dae fivebar_ode nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp fivebar_flags)
