# The work-precision study: a library (the smoke test in tests/ links it)
# and, with the tools, its command.
add_library(fivebar_work_precision work_precision.cpp)
target_link_libraries(fivebar_work_precision PUBLIC fivebar_validation PRIVATE fivebar_model fivebar_flags)
if(FIVEBAR_BUILD_TOOLS)
  add_executable(fivebar-work-precision work_precision_main.cpp)
  target_link_libraries(fivebar-work-precision PRIVATE fivebar_work_precision fivebar_report fivebar_validation CLI11::CLI11 fivebar_flags)
  set_target_properties(fivebar-work-precision PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  # RODAS against RODAS5 on the paper's move (docs/benchmarks.md)
  add_executable(fivebar-rosenbrock-study rosenbrock_study.cpp)
  target_link_libraries(fivebar-rosenbrock-study PRIVATE fivebar_ode fivebar_controller fivebar_model CLI11::CLI11 fivebar_flags)
  set_target_properties(fivebar-rosenbrock-study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  if(FIVEBAR_BUILD_TESTS)
    # the study's RODAS loop must take the ODE plant's own steps, or its
    # comparison with RODAS5 says nothing about the plant
    add_test(NAME bench.rosenbrock_study_loop_is_odeints COMMAND fivebar-rosenbrock-study --check --rtols 1e-6,1e-8 --L 800)
    add_test(NAME bench.rosenbrock_study_loop_is_odeints_L20 COMMAND fivebar-rosenbrock-study --check --rtols 1e-8 --L 20)
  endif()
endif()

# The Google Benchmark micro-benchmarks.
if(FIVEBAR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(fivebar_bench model_bench.cpp system_bench.cpp dae_bench.cpp ode_bench.cpp mechanism_bench.cpp)
  target_link_libraries(fivebar_bench PRIVATE fivebar_model fivebar_controller fivebar_dae fivebar_ode benchmark::benchmark_main fivebar_flags)
endif()
