# The scenario-parser fuzz target: only with clang (libFuzzer), in its own
# build tree (preset `fuzz`), linking the parser library (fivebar::scenario,
# which needs neither SUNDIALS nor Boost).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FIVEBAR_FUZZ needs clang (libFuzzer); use the fuzz preset")
endif()
add_executable(fivebar_scenario_fuzz scenario_fuzz.cpp)
target_compile_options(fivebar_scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
target_link_options(fivebar_scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
target_link_libraries(fivebar_scenario_fuzz PRIVATE fivebar_scenario)
