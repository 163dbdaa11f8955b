find_package(benchmark REQUIRED)

add_executable(fivebar_bench model_bench.cpp dae_bench.cpp ode_bench.cpp)
target_link_libraries(fivebar_bench PRIVATE fivebar_model fivebar_controller fivebar_dae fivebar_ode benchmark::benchmark_main fivebar_flags)
