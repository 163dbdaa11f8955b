# The scenario-parser fuzz target: only with clang (libFuzzer), in its own
# build tree (preset `fuzz`), from the few sources the parser needs.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FIVEBAR_FUZZ needs clang (libFuzzer); use the fuzz preset")
endif()
find_package(yaml-cpp REQUIRED)
add_executable(fivebar_scenario_fuzz
  scenario_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/validation/scenario.cpp
  ${PROJECT_SOURCE_DIR}/validation/input_file.cpp
  ${PROJECT_SOURCE_DIR}/dae/options.cpp
  ${PROJECT_SOURCE_DIR}/ode/options.cpp)
target_include_directories(fivebar_scenario_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(fivebar_scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
target_link_options(fivebar_scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
target_link_libraries(fivebar_scenario_fuzz PRIVATE fivebar_model fivebar_controller yaml-cpp nlohmann_json::nlohmann_json)
