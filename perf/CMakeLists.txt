# Google Benchmark programs. They use only the library's public headers (agglo::engine).
find_package(benchmark REQUIRED)

add_executable(agglo_bench_builders bench_builders.cpp)
target_link_libraries(agglo_bench_builders PRIVATE agglo::engine benchmark::benchmark agglo_warnings)

add_executable(agglo_bench_parallel bench_parallel.cpp)
target_link_libraries(agglo_bench_parallel PRIVATE agglo::engine benchmark::benchmark agglo_warnings)

add_executable(agglo_peak_memory peak_memory.cpp)
target_link_libraries(agglo_peak_memory PRIVATE agglo::engine agglo_warnings)
