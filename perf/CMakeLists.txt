# Google Benchmark programs. They use only the library's public headers (agglo::engine).
find_package(benchmark REQUIRED)

add_executable(agglo_bench_builders bench_builders.cpp)
target_link_libraries(agglo_bench_builders PRIVATE agglo::engine benchmark::benchmark agglo_warnings)

add_executable(agglo_bench_parallel bench_parallel.cpp)
target_link_libraries(agglo_bench_parallel PRIVATE agglo::engine benchmark::benchmark agglo_warnings)

add_executable(agglo_peak_memory peak_memory.cpp)
target_link_libraries(agglo_peak_memory PRIVATE agglo::engine agglo_warnings)

add_executable(agglo_single_linkage single_linkage.cpp)
target_link_libraries(agglo_single_linkage PRIVATE agglo::engine agglo_warnings)

# Side-by-side BVH table: Embree 3 is the peer (apps/peers, agglo_embree_peer), so this one
# program is built only where it is installed (Debian: libembree-dev) and the apps are built.
if(TARGET agglo_embree_peer AND TARGET agglo::scene_files)
  add_executable(agglo_bench_bvh bench_bvh.cpp bench_bvh_harness.cpp bench_bvh_tables.cpp)
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(agglo_bench_bvh PRIVATE agglo::engine agglo::scene_files agglo_embree_peer TBB::tbb
    nlohmann_json::nlohmann_json agglo_warnings)
else()
  message(STATUS "agglo_bench_bvh not built: it needs Embree 3 (libembree-dev), the apps and agglo::scene_files")
endif()
