# The `agglo` command-line tool (build/apps/agglo): builds BVHs over scenes and SciPy-style
# linkage matrices over CSV point files, using only the public headers of agglo::engine.
add_executable(agglo
  agglo/main.cpp
  agglo/cli.cpp
  agglo/build_command.cpp
  agglo/cluster_command.cpp
  agglo/render_command.cpp)
target_link_libraries(agglo PRIVATE agglo::engine agglo_warnings)
# Scene files and real scenes (agglo build FILE, agglo scenes fetch|list).
target_sources(agglo PRIVATE agglo/scenes_command.cpp)
target_link_libraries(agglo PRIVATE agglo::scene_files)
