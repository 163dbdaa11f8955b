# The work-precision study: a library (the smoke test in tests/ links it)
# and, with the tools, its command.
add_library(fivebar_work_precision work_precision.cpp)
target_link_libraries(fivebar_work_precision PUBLIC fivebar_validation PRIVATE fivebar_model fivebar_flags)
if(FIVEBAR_BUILD_TOOLS)
  add_executable(fivebar-work-precision work_precision_main.cpp)
  target_link_libraries(fivebar-work-precision PRIVATE fivebar_work_precision fivebar_report fivebar_validation CLI11::CLI11 fivebar_flags)
  set_target_properties(fivebar-work-precision PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

# The Google Benchmark micro-benchmarks.
if(FIVEBAR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(fivebar_bench model_bench.cpp system_bench.cpp dae_bench.cpp ode_bench.cpp mechanism_bench.cpp)
  target_link_libraries(fivebar_bench PRIVATE fivebar_model fivebar_controller fivebar_dae fivebar_ode benchmark::benchmark_main fivebar_flags)
endif()
