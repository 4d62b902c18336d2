# Google Benchmark programs. They use only the library's public headers (agglo::engine).
find_package(benchmark REQUIRED)

add_executable(agglo_bench_builders bench_builders.cpp)
target_link_libraries(agglo_bench_builders PRIVATE agglo::engine benchmark::benchmark agglo_warnings)
