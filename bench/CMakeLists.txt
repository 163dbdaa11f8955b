find_package(benchmark REQUIRED)

add_executable(fivebar_bench model_bench.cpp)
target_link_libraries(fivebar_bench PRIVATE fivebar_model benchmark::benchmark_main fivebar_flags)
