# The `agglo` command-line tool (build/apps/agglo): builds BVHs over scenes, renders them and
# writes SciPy-style linkage matrices of CSV point files, using only the public headers of
# agglo::engine and agglo::scene_files. The commands are a static library (agglo_app) so that
# the unit tests can reach their helpers (camera parsing); main.cpp only dispatches.
find_package(nlohmann_json 3 REQUIRED)
add_library(agglo_app STATIC
  agglo/cli.cpp
  agglo/argument_file.cpp
  agglo/camera_argument.cpp
  agglo/light_argument.cpp
  agglo/option_groups.cpp
  agglo/build_command.cpp
  agglo/cluster_command.cpp
  agglo/lightcuts_command.cpp
  agglo/progress.cpp
  agglo/recipe_options.cpp
  agglo/render_command.cpp
  agglo/scene_bvh.cpp
  agglo/scenes_command.cpp
  agglo/time_command.cpp
  agglo/timing.cpp
  agglo/timing_writers.cpp
  agglo/commands.cpp)
target_include_directories(agglo_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(agglo_app PUBLIC agglo::engine agglo::scene_files PRIVATE nlohmann_json::nlohmann_json agglo_warnings)
# Embree 3, the peer: agglo time's Embree rows and agglo_bench_bvh's columns, where it is found.
if(AGGLO_WITH_EMBREE)
  find_package(embree 3 QUIET)
endif()
if(embree_FOUND)
  add_library(agglo_embree_peer STATIC peers/embree_bvh.cpp)
  target_include_directories(agglo_embree_peer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(agglo_embree_peer PUBLIC agglo::engine embree TBB::tbb PRIVATE agglo_warnings)
  target_link_libraries(agglo_app PRIVATE agglo_embree_peer)
  target_compile_definitions(agglo_app PRIVATE AGGLO_HAS_EMBREE=1)
else()
  target_compile_definitions(agglo_app PRIVATE AGGLO_HAS_EMBREE=0)
  message(STATUS "agglo time without Embree rows: Embree 3 (libembree-dev) not found or AGGLO_WITH_EMBREE off")
endif()
# allocation_hooks.cpp replaces operator new and delete (agglo time's peak memory): the
# executable's own, so the unit tests that link agglo_app keep the standard ones.
add_executable(agglo agglo/main.cpp agglo/allocation_hooks.cpp)
target_link_libraries(agglo PRIVATE agglo_app agglo_warnings)
include(GNUInstallDirs)
install(TARGETS agglo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT apps)
