# Command-line tests of the `agglo` app: exit codes, error messages, JSON fields, and that the
# builders and recipes agree through the app, and that every name a --help offers works. Each
# test runs check_agglo.cmake (one run, its expectations), same_output.cmake (one command, several
# variants, the same values), render_png.cmake (the PNG written) or help_names.cmake (one list of
# names of a --help).

set(AGGLO_CLI_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(AGGLO_CLI_OUT ${CMAKE_CURRENT_BINARY_DIR})

# agglo_cli_test(NAME ARGS "words" [RC code] [STDOUT regex] [STDERR regex] [JSON_FIELDS a,b]
#                [OUTPUT_FILE path] [OUTPUT_LINES n] [OUTPUT_REGEX regex])
function(agglo_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "ARGS;RC;STDOUT;STDERR;JSON_FIELDS;OUTPUT_FILE;OUTPUT_LINES;OUTPUT_REGEX" "")
  set(defines -DAGGLO=$<TARGET_FILE:agglo> "-DARGS=${T_ARGS}")
  foreach(option IN ITEMS RC STDOUT STDERR JSON_FIELDS OUTPUT_FILE OUTPUT_LINES OUTPUT_REGEX)
    if(DEFINED T_${option})
      set(variable ${option})
      if(option STREQUAL "RC")
        set(variable EXPECT_RC)
      elseif(option MATCHES "^(STDOUT|STDERR)$")
        set(variable ${option}_REGEX)
      endif()
      list(APPEND defines "-D${variable}=${T_${option}}")
    endif()
  endforeach()
  add_test(NAME cli.${name} COMMAND ${CMAKE_COMMAND} ${defines} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_agglo.cmake)
endfunction()

# agglo_cli_time_csv(NAME "words" STDOUT "regex" LINES n [REGEX "regex"]): `agglo time words`
# writing its rows as CSV to NAME.csv, which must hold n lines (and match REGEX).
function(agglo_cli_time_csv name words)
  cmake_parse_arguments(PARSE_ARGV 2 T "" "STDOUT;LINES;REGEX" "")
  set(csv ${AGGLO_CLI_OUT}/${name}.csv)
  set(expected STDOUT "${T_STDOUT}" OUTPUT_FILE ${csv} OUTPUT_LINES ${T_LINES})
  if(DEFINED T_REGEX)
    list(APPEND expected OUTPUT_REGEX "${T_REGEX}")
  endif()
  agglo_cli_test(${name} ARGS "time ${words} --csv '${csv}'" ${expected})
endfunction()

# agglo_cli_error(NAME "words" "regex the message must match"): exit code 2, one error line.
function(agglo_cli_error name args message_regex)
  agglo_cli_test(error.${name} ARGS "${args}" RC 2 STDERR "${message_regex}")
endfunction()

# agglo_cli_same(NAME ARGS "words" VARIANTS "a|b|..." KEYS k1,k2,...): every variant, run as ARGS
# followed by it, reports the same values of the JSON keys KEYS (same_output.cmake).
function(agglo_cli_same name)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "ARGS;VARIANTS;KEYS" "")
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} -DAGGLO=$<TARGET_FILE:agglo> "-DARGS=${T_ARGS}" "-DVARIANTS=${T_VARIANTS}"
            -DKEYS=${T_KEYS} -P ${CMAKE_CURRENT_SOURCE_DIR}/same_output.cmake)
endfunction()

# agglo_cli_same_tree(NAME SCENE BUILDERS [METRIC]): the builders (comma-separated) report one
# tree: the same tree_hash, element count and SAH cost.
function(agglo_cli_same_tree name scene builders)
  set(metric area)
  if(ARGC GREATER 3)
    set(metric ${ARGV3})
  endif()
  string(REPLACE "," "|--builder " variants "--builder ${builders}")
  agglo_cli_same(same_tree.${name} ARGS "build ${scene} --metric ${metric} --json" VARIANTS "${variants}"
    KEYS tree_hash,elements,sah_cost)
endfunction()

# agglo_cli_png(NAME "words" PNG WIDTH HEIGHT): the run writes PNG, a WIDTH x HEIGHT image.
function(agglo_cli_png name args png width height)
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} -DAGGLO=$<TARGET_FILE:agglo> "-DARGS=${args}" -DPNG=${png} -DWIDTH=${width}
            -DHEIGHT=${height} -P ${CMAKE_CURRENT_SOURCE_DIR}/render_png.cmake)
endfunction()

# agglo_cli_names(ID HELP "words" LIST "regex" NAMES a b ... ARGS "words" EXPECT "regex"
#                 [ALT_NAMES a,b ALT_ARGS "words"]): the names LIST's first group finds in the output
# of `agglo HELP` ('|'-separated), each run as ARGS with @NAME@ replaced by it (ALT_ARGS for the
# names of ALT_NAMES). One test per name of NAMES, cli.names.ID.NAME: the help offers it, and
# the run exits 0 with stdout matching EXPECT (@NAME@ replaced too); cli.names.ID.others runs
# the same for every name the help offers beyond NAMES, so that a name added to the help fails
# until it works; cli.names.ID.unknown: a name not in the list exits 2 with one error line that
# lists every offered name.
function(agglo_cli_names id)
  cmake_parse_arguments(PARSE_ARGV 1 T "" "HELP;LIST;ARGS;EXPECT;ALT_NAMES;ALT_ARGS" "NAMES")
  set(run ${CMAKE_COMMAND} -DAGGLO=$<TARGET_FILE:agglo> "-DHELP=${T_HELP}" "-DLIST_REGEX=${T_LIST}"
      "-DARGS=${T_ARGS}" "-DEXPECT=${T_EXPECT}" "-DALT_NAMES=${T_ALT_NAMES}" "-DALT_ARGS=${T_ALT_ARGS}")
  set(script ${CMAKE_CURRENT_SOURCE_DIR}/help_names.cmake)
  foreach(name IN LISTS T_NAMES)
    add_test(NAME cli.names.${id}.${name} COMMAND ${run} -DMODE=name -DNAME=${name} -P ${script})
  endforeach()
  string(REPLACE ";" "," tested "${T_NAMES}")
  add_test(NAME cli.names.${id}.others COMMAND ${run} -DMODE=rest -DTESTED=${tested} -P ${script})
  add_test(NAME cli.names.${id}.unknown COMMAND ${run} -DMODE=unknown -P ${script})
endfunction()

# --- help ---
agglo_cli_test(help ARGS "--help" STDOUT "^Usage: agglo COMMAND.*build SCENE .*cluster POINTS.csv .*render SCENE .*lightcuts SCENE .*scenes fetch.list .*time \\[SCENE...\\] ")
# The version is the project's, as the CMake package and agglo.__version__ give it.
agglo_cli_test(version ARGS "--version" STDOUT "^agglo ${PROJECT_VERSION}[^ -~]$") # then the newline alone
agglo_cli_test(build_help ARGS "build --help" STDOUT "^Usage: agglo build SCENE .*--builder.*--metric.*--json")
agglo_cli_test(cluster_help ARGS "cluster -h" STDOUT "^Usage: agglo cluster POINTS.csv .*--linkage.*--out")
agglo_cli_test(help_wins ARGS "build --no-such-flag --help" STDOUT "^Usage: agglo build")

# --- build ---
agglo_cli_test(build_default_json ARGS "build default --json"
  JSON_FIELDS "scene,elements,builder,threads,metric,init_seconds,build_seconds,sah_cost,tree_hash,best_match_queries,nodes_visited,max_depth"
  STDOUT "\"scene\":\"default\",\"elements\":[1-9][0-9][0-9][0-9][0-9],\"builder\":\"local\",\"threads\":1,\"metric\":\"area\".*\"tree_hash\":\"[0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f]\"")
agglo_cli_test(build_summary ARGS "build grid:300 --builder heap --metric volume"
  STDOUT "^scene grid:300: 300 triangles\nbuilder heap, metric volume: .*SAH cost [0-9]")
agglo_cli_test(build_options_with_equals ARGS "build random:500:2 --builder=naive --metric=area --json"
  STDOUT "\"builder\":\"naive\"")

agglo_cli_test(build_ploc_json ARGS "build random:3000:4 --builder ploc --radius 8 --threads 2 --json"
  STDOUT "\"builder\":\"ploc\",\"radius\":8,\"threads\":2")
agglo_cli_test(build_ploc_summary ARGS "build grid:400 --builder ploc"
  STDOUT "builder ploc \\(r=16\\), metric area: built in")
agglo_cli_test(build_aac_json ARGS "build random:3000:4 --builder aac --delta 4 --epsilon 0.2 --threads 2 --json"
  STDOUT "\"builder\":\"aac\",\"delta\":4,\"epsilon\":0.2,\"threads\":2,.*\"merges\":2999,")
agglo_cli_test(build_aac_summary ARGS "build grid:400 --builder aac"
  STDOUT "builder aac \\(d=20 e=0.1\\), metric area: built in")
agglo_cli_test(build_optimize_summary ARGS "build random:3000:4 --builder median --optimize 4 --threads 2"
  STDOUT "builder median, metric area: built in [^\n]*\nreinsertion, 4 rounds \\([1-4] run, [1-9][0-9]* moves\\) in [0-9.]+ s: SAH cost [0-9.]+ -> [0-9.]+\n")
agglo_cli_test(build_optimize_json ARGS "build grid:400 --optimize 2 --json"
  STDOUT "\"builder\":\"local\",.*\"optimize_rounds\":2,\"optimize_seconds\":[0-9.e-]+,\"sah_cost_before_pass\":")
agglo_cli_error(optimize_zero "build default --optimize 0" "option --optimize")
agglo_cli_test(build_treelets_summary ARGS "build random:3000:4 --builder median --optimize 2 --treelets 3 --threads 2"
  STDOUT "\nreinsertion, 2 rounds \\([1-2] run, [0-9]+ moves\\) in [0-9.]+ s: SAH cost [0-9.]+ -> [0-9.]+\ntreelets of 7 leaves, 3 rounds \\([1-3] run, [0-9]+ rebuilt\\) in [0-9.]+ s: SAH cost [0-9.]+ -> [0-9.]+\n")
agglo_cli_test(build_treelets_json ARGS "build grid:400 --treelets 2 --treelet-leaves 5 --json"
  STDOUT "\"treelet_rounds\":2,\"treelet_leaves\":5,\"treelet_seconds\":[0-9.e-]+,\"sah_cost_before_treelets\":")
agglo_cli_error(treelet_leaves_alone "build default --treelet-leaves 5" "--treelet-leaves applies to --treelets R, which is not given")
agglo_cli_error(treelet_leaves_small "build default --treelets 1 --treelet-leaves 2" "option --treelet-leaves: 2 is below 3")
agglo_cli_error(treelet_leaves_large "build default --treelets 1 --treelet-leaves 11" "option --treelet-leaves")
agglo_cli_test(build_optimize_share_json ARGS "build grid:400 --optimize 2 --optimize-share 0.25 --json"
  STDOUT "\"optimize_rounds\":2,\"optimize_seconds\":.*,\"pass_moves_applied\":[0-9]+,\"optimize_share\":0.25[,}]")
agglo_cli_test(build_optimize_share_summary ARGS "build grid:400 --optimize 2 --optimize-share 0.25"
  STDOUT "\nreinsertion, 2 rounds over 0.25 of the nodes \\([1-2] run, [0-9]+ moves\\) in ")
agglo_cli_error(optimize_share_alone "build default --optimize-share 0.5" "--optimize-share applies to --optimize R, which is not given")
agglo_cli_error(optimize_share_zero "build default --optimize 1 --optimize-share 0" "--optimize-share: 0[.]?0* is not above 0 and at most 1")
agglo_cli_error(optimize_share_large "build default --optimize 1 --optimize-share 1.5" "option --optimize-share")
# The presets are the library's recipes (preset_recipe); the options after one replace its fields.
agglo_cli_test(build_preset_json ARGS "build grid:400 --preset quality --json"
  STDOUT "\"builder\":\"binned-sah\",.*\"preset\":\"quality\",.*\"optimize_rounds\":[1-9][0-9]*,.*\"optimize_share\":0[.][0-9]+,.*\"treelet_rounds\":[1-9]")
agglo_cli_test(build_preset_summary ARGS "build grid:400 --preset fast"
  STDOUT "preset fast, builder aac \\(d=[0-9]+ e=[0-9.]+\\), metric area")
agglo_cli_test(build_preset_knob ARGS "build grid:400 --preset fast --delta 6 --json" STDOUT "\"builder\":\"aac\",\"delta\":6,")
agglo_cli_test(build_preset_builder ARGS "build grid:400 --preset fast --builder local --json"
  STDOUT "\"builder\":\"local\",\"threads\":1,\"metric\":\"area\",\"preset\":\"fast\",")
agglo_cli_test(build_preset_stage ARGS "build grid:400 --preset quality --treelets 1 --json" STDOUT "\"treelet_rounds\":1,")
agglo_cli_same(build.preset_exact ARGS "build grid:400 --json" VARIANTS "--builder local|--preset exact" KEYS tree_hash,sah_cost)
agglo_cli_error(preset_unknown "build default --preset best" "option --preset: unknown preset 'best' \\(expected exact, fast or quality\\)")
agglo_cli_error(preset_knob_of_other_builder "build default --preset quality --delta 6"
  "--delta is the .* of --builder aac; the binned-sah builder has none")
agglo_cli_test(build_hybrid_summary ARGS "build random:3000:4 --hybrid 32 --optimize 2 --threads 2"
  STDOUT "builder local, metric area: built in [^\n]*\nhybrid top, S = 32 \\([1-9][0-9]* clusters, unit weights, full sweep\\) in [0-9.]+ s: SAH cost [0-9.]+ -> [0-9.]+\nreinsertion, 2 rounds \\([1-2] run, [0-9]+ moves\\) in [0-9.]+ s: SAH cost [0-9.]+ -> [0-9.]+\n")
agglo_cli_test(build_hybrid_json ARGS "build grid:400 --builder median --hybrid 8 --hybrid-weight elements --hybrid-binned --json"
  STDOUT "\"builder\":\"median\",.*\"hybrid_cluster_size\":8,\"hybrid_weight\":\"elements\",\"hybrid_binned\":true,\"hybrid_seconds\":[0-9.e-]+,\"hybrid_clusters\":[1-9][0-9]*,\"sah_cost_before_hybrid\":")
agglo_cli_test(build_leaves_summary ARGS "build grid:400 --leaves 4"
  STDOUT "SAH cost ([0-9.]+), max depth [0-9]+, tree hash [0-9a-f]+\nSAH leaf collapse, up to 4 per leaf, in [0-9.]+ s: [1-9][0-9]* leaves, SAH cost [0-9.]+\n")
agglo_cli_test(build_leaves_json ARGS "build random:3000:4 --builder binned-sah --leaves 8 --json"
  STDOUT "\"max_leaf_size\":8,\"leaves\":[1-9][0-9]*,\"sah_cost_with_leaves\":[0-9.e+-]+,\"collapse_seconds\":")
agglo_cli_error(leaves_zero "build default --leaves 0" "option --leaves: '0' is not an integer from 1 to")
agglo_cli_error(hybrid_zero "build default --hybrid 0" "option --hybrid: '0' is not an integer from 1 to")
agglo_cli_error(hybrid_weight_alone "build grid:100 --hybrid-weight elements" "--hybrid-weight applies to --hybrid S, which is not given")
agglo_cli_error(hybrid_weight_bad "build grid:100 --hybrid 4 --hybrid-weight area" "option --hybrid-weight: 'area' is not unit, cost or elements")
agglo_cli_error(delta_without_aac "build default --builder ploc --delta 4"
  "--delta is the subset size of --builder aac; the ploc builder has none")
agglo_cli_error(epsilon_without_aac "render default --epsilon 0.2"
  "--epsilon is the reduction exponent of --builder aac; the local builder has none")
agglo_cli_error(delta_one "build default --builder aac --delta 1" "option --delta: '1' is too small: AAC needs at least 2")
agglo_cli_error(epsilon_range "build default --builder aac --epsilon 0.7" "option --epsilon: '0.7' is not a number from 0 to 0.5")
agglo_cli_error(epsilon_text "build default --builder aac --epsilon high" "option --epsilon: 'high' is not a number from 0 to 0.5")
agglo_cli_error(radius_without_ploc "build default --radius 4"
  "--radius is the search radius of --builder ploc; the local builder has none")
agglo_cli_error(radius_zero "build default --builder ploc --radius 0" "option --radius: '0' is not an integer from 1 to")
agglo_cli_error(radius_text "render default --builder ploc --radius wide" "option --radius: 'wide' is not an integer from 1 to")
agglo_cli_error(cluster_ploc "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --builder ploc --out '${AGGLO_CLI_OUT}/z.csv'"
  "the ploc builder builds BVHs over boxes: cluster points with naive, heap, local, parallel or flann")
agglo_cli_error(checks_without_flann "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --checks 4 --out '${AGGLO_CLI_OUT}/z.csv'"
  "--checks is the search budget of --builder flann; the auto builder has none")
agglo_cli_error(checks_text "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --builder flann --checks many --out '${AGGLO_CLI_OUT}/z.csv'"
  "option --checks: 'many' is not an integer from 1 to")
agglo_cli_error(flann_centroid "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage centroid --builder flann --out '${AGGLO_CLI_OUT}/z.csv'"
  "centroid linkage is not reducible: use --builder naive or heap")
agglo_cli_error(build_flann "build default --builder flann" "the flann builder clusters points only: use it with agglo cluster")
agglo_cli_same_tree(random_2000_7 random:2000:7 heap,local,parallel)
agglo_cli_same_tree(grid_500 grid:500 naive,heap,local,parallel)
agglo_cli_same_tree(random_800_3_volume random:800:3 naive,heap,local volume)
agglo_cli_same_tree(grid_3000_volume grid:3000 heap,local,parallel volume)
agglo_cli_test(build.parallel_threads ARGS "build random:3000:2 --builder parallel --threads 3 --json"
  STDOUT "\"builder\":\"parallel\",\"threads\":3,.*\"phases\":[1-9][0-9]*}")
agglo_cli_test(build.parallel_phases ARGS "build random:20000:2 --builder parallel --threads 4 --json"
  STDOUT "\"builder\":\"parallel\",\"threads\":4,.*\"phases\":([2-9]|[1-9][0-9]+)}")
agglo_cli_error(bad_threads_zero "build default --builder parallel --threads 0" "option --threads: '0' is not an integer from 1 to 1024")
agglo_cli_error(bad_threads_text "build default --threads many" "option --threads: 'many' is not an integer from 1 to 1024")

# --- time --- (success also means an empty stderr: no progress bar when piped)
agglo_cli_test(time_help ARGS "time --help" STDOUT "^Usage: agglo time \\[SCENE...\\] .*--threads.*--sweep")
# Every builder, then Embree's LOW and MEDIUM where the app has the peer (apps/peers).
if(TARGET agglo_embree_peer)
  set(agglo_cli_default_rows 41)
  set(agglo_cli_peer_rows ".*\ngrid:300,300,3,embree-low,,,,,0,0,1,false,1,.*\ngrid:300,300,3,embree-medium,,,,,0,0,2,")
else()
  set(agglo_cli_default_rows 33)
  set(agglo_cli_peer_rows "")
endif()
agglo_cli_time_csv(time_csv "random:1500:2 grid:300 --threads 1,2 --repeat 1"
  STDOUT "^machine: [0-9]+ cores, .*scene random:1500:2: 1500 triangles.*parallel +2 .*scene grid:300:" LINES ${agglo_cli_default_rows}
  REGEX "^scene,elements,dimension,builder,radius,delta,epsilon,checks,pass_rounds,treelet_rounds,threads,oversubscribed,.*\nrandom:1500:2,1500,3,heap,,,,,0,0,1,false,1,.*\nrandom:1500:2,1500,3,aac,,4,0.2,,0,0,2,${agglo_cli_peer_rows}")
if(TARGET agglo_embree_peer)
  agglo_cli_time_csv(time_peers "grid:300 --builders local --peers embree-medium,embree-low --threads 1,2 --repeat 1"
    STDOUT "local +2 .*embree-medium +1 .*embree-medium +2 .*embree-low +2 " LINES 7
    REGEX "\ngrid:300,300,3,embree-medium,,,,,0,0,1,false,1,[^\n]*,sah,[0-9.]+,[0-9.]+,[0-9e.-]+,[0-9.]+,,,")
  agglo_cli_error(time_peers_twice "time --peers embree-low,embree-low" "option --peers: 'embree-low' is listed twice")
else()
  agglo_cli_error(time_peers_missing "time --peers embree-low" "option --peers: embree-low: this agglo was built without Embree 3")
endif()
agglo_cli_error(time_peers_unknown "time --peers embree-high"
  "option --peers: unknown peer 'embree-high' \\(expected embree-low or embree-medium\\)")
agglo_cli_time_csv(time_peers_none "grid:300 --peers none --threads 1 --repeat 1" STDOUT "median +1 " LINES 9)
agglo_cli_test(time_sweep_json ARGS "time grid:200 --threads 1,3 --repeat 2 --builders local,ploc,aac --sweep --rays --json '${AGGLO_CLI_OUT}/time.json'"
  STDOUT "ploc r=128 +3 .*aac d=80 e=0.05 +3 "
  OUTPUT_FILE ${AGGLO_CLI_OUT}/time.json OUTPUT_LINES 1
  OUTPUT_REGEX "^{\"machine\":{\"cores\":[0-9]+,.*\"rows\":\\[{\"scene\":\"grid:200\",\"elements\":200,\"dimension\":3,\"builder\":\"local\",\"radius\":null,\"delta\":null,\"epsilon\":null,\"checks\":null,\"pass_rounds\":0,\"treelet_rounds\":0,\"threads\":1,.*\"radius\":128,\"delta\":null,\"epsilon\":null,\"checks\":null,\"pass_rounds\":0,\"treelet_rounds\":0,\"threads\":3,.*\"builder\":\"aac\",\"radius\":null,\"delta\":80,\"epsilon\":0.05,\"checks\":null,\"pass_rounds\":0,\"treelet_rounds\":0,\"threads\":3,.*\"peak_bytes\":[0-9]+,\"ray_cost\":[0-9]")
agglo_cli_time_csv(time_points "'${AGGLO_CLI_DATA}/line4.csv' --builders local,flann,ploc --sweep --threads 1 --repeat 1"
  STDOUT "points .*line4.csv: 4 in 1 dimensions, Ward linkage, greedy height sum 15[.]24.*flann c=512 +1 .*flann c=0 +1 " LINES 10
  REGEX "^scene,.*\n[^\n]*line4.csv,4,1,local,,,,,0,0,1,false,1,[^\n]*,height_sum,15[.]24[0-9]*,15[.]24[0-9]*,0,0,.*line4.csv,4,1,flann,,,,0,0,0,1,")
agglo_cli_error(time_points_boxes_only "time '${AGGLO_CLI_DATA}/line4.csv' --builders ploc,median"
  "line4.csv: none of the builders asked for clusters points")
agglo_cli_error(time_threads_empty_item "time --threads 1,,2" "option --threads: '1,,2': '' is not an integer from 1 to 1024")
agglo_cli_error(time_threads_zero "time --threads 0" "option --threads: '0': '0' is not an integer from 1 to 1024")
agglo_cli_error(time_optimize_zero "time --optimize 2,0" "option --optimize: '2,0': '0' is not an integer from 1 to 1048576")
agglo_cli_time_csv(time_optimize "grid:300 --builders local,binned-sah --threads 1 --repeat 1 --optimize 4"
  STDOUT "local \\+ pass 4 .*binned-sah \\+ pass 4 " LINES 5)
agglo_cli_time_csv(time_hybrid "grid:300 --builders local,binned-sah --threads 1 --repeat 1 --hybrid 8 --optimize 2"
  STDOUT "local \\+ hybrid top S=8 .*local \\+ hybrid top S=8 \\+ pass 2 .*binned-sah \\+ hybrid top S=8 " LINES 9
  REGEX "\ngrid:300,300,3,local,,,,,2,0,1,false,1,[^,]*,[^,]*,[^,]*,[^,]*,8,[0-9.e-]+,")
agglo_cli_time_csv(time_treelets "grid:300 --builders local --threads 1 --repeat 1 --optimize 2 --treelets 3"
  STDOUT "local \\+ treelets 3 .*local \\+ pass 2 \\+ treelets 3 " LINES 5
  REGEX "\ngrid:300,300,3,local,,,,,2,3,1,false,1,")
agglo_cli_error(time_treelets_zero "time --treelets 0" "option --treelets")
agglo_cli_time_csv(time_preset "grid:300 --preset exact,fast,quality --threads 1 --repeat 1"
  STDOUT "preset exact: local +1 .*preset fast: aac d=[0-9]+ e=[0-9.]+ +1 .*preset quality: binned-sah \\+ pass [0-9]+ over [0-9.]+ \\+ treelets [0-9]+ +1 " LINES 4
  REGEX "\ngrid:300,300,3,local,[^\n]*,exact,[0-9]+,[^\n]*\ngrid:300,300,3,aac,[^\n]*,fast,[0-9]+,[^\n]*\ngrid:300,300,3,binned-sah,[^\n]*,quality,[0-9]+,")
agglo_cli_time_csv(time_preset_with_builders "grid:300 --builders local,aac --preset quality --threads 1 --repeat 1"
  STDOUT "local +1 .*aac d=4 e=0.2 +1 .*preset quality: " LINES 5)
agglo_cli_error(time_preset_twice "time --preset fast,fast" "option --preset: 'fast' is listed twice")
agglo_cli_error(time_preset_unknown "time --preset fast,best" "option --preset: unknown preset 'best'")
agglo_cli_error(time_preset_stages "time --preset fast --optimize 2" "option --preset: a preset is a whole recipe")
# Every recipe option of build: the lists as lists, the rest shared by every BVH row.
agglo_cli_time_csv(time_recipe "grid:300 --builder local --threads 1 --repeat 1 --metric volume --hybrid 8 --hybrid-weight cost --hybrid-binned --optimize 2 --treelets 1 --treelet-leaves 5 --leaves 4"
  STDOUT "every BVH row: metric volume, hybrid weights cost, hybrid top binned, treelets of 5 leaves, leaf collapse up to 4\n.* leaf cost .*local \\+ hybrid top S=8 \\+ pass 2 \\+ treelets 1 " LINES 9
  REGEX ",collapsed_cost,.*\ngrid:300,300,3,local,,,,,2,1,1,false,1,")
agglo_cli_time_csv(time_knobs "grid:300 --builders ploc,aac --radius 3 --delta 4 --threads 1 --repeat 1"
  STDOUT "ploc r=3 +1 .*aac d=4 e=0.1 +1 " LINES 3)
agglo_cli_error(time_knob_not_timed "time --builders local --radius 3" "option --radius: ploc only, and it is not timed")
agglo_cli_error(time_knob_sweep "time --builders ploc --radius 3 --sweep" "option --radius: --sweep runs every value of it")
agglo_cli_error(time_builder_and_list "time --builder local --builders heap" "options --builder and --builders: give one of them")
agglo_cli_error(time_weight_without_hybrid "time --hybrid-weight cost" "--hybrid-weight applies to --hybrid S, which is not given")
agglo_cli_error(time_hybrid_zero "time --hybrid 0" "option --hybrid: '0': '0' is not an integer from 1 to 1073741824")
agglo_cli_error(time_repeat_zero "time --repeat 0" "option --repeat: '0' is not an integer from 1 to 1000")
agglo_cli_error(time_unknown_builder "time --builders local,fast" "unknown builder 'fast'")
agglo_cli_error(time_builder_twice "time --builders local,heap,local" "option --builders: 'local' is listed twice")
agglo_cli_error(time_naive_too_large "time --builders naive" "naive builder is O\\(N\\^3\\) and refuses more than 5000")
agglo_cli_error(time_missing_file "time '${AGGLO_CLI_OUT}/no-such-scene.obj'" "no-such-scene.obj")
agglo_cli_error(time_unknown_flag "time --fast" "unknown option '--fast'.*agglo time --help")
agglo_cli_error(time_unwritable_csv "time grid:100 --csv '${AGGLO_CLI_OUT}/no-such-dir/t.csv'" "t.csv: cannot write")

# --- cluster ---
# x = 10, 0, 4, 1: Ward merges 1+3 at 1, 2+{1,3} at sqrt(49/3), 0+rest at sqrt(625/6).
agglo_cli_test(cluster_ward ARGS "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --out '${AGGLO_CLI_OUT}/line4_ward.csv'"
  STDOUT "^4 points in 1 dimensions: wrote 3 merges"
  OUTPUT_FILE ${AGGLO_CLI_OUT}/line4_ward.csv OUTPUT_LINES 3
  OUTPUT_REGEX "^1,3,1,2\n2,4,4[.]04145188432738[0-9]*,3\n0,5,10[.]206207261596[0-9]*,4\n$")
agglo_cli_test(cluster_ward_flann ARGS "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --builder flann --checks 0 --out '${AGGLO_CLI_OUT}/line4_flann.csv'"
  STDOUT "^4 points in 1 dimensions: wrote 3 merges .ward linkage, flann builder c=0."
  OUTPUT_FILE ${AGGLO_CLI_OUT}/line4_flann.csv OUTPUT_LINES 3
  OUTPUT_REGEX "^1,3,1,2\n2,4,4[.]04145188432738[0-9]*,3\n0,5,10[.]206207261596[0-9]*,4\n$")
agglo_cli_test(cluster_ward_naive ARGS "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --builder naive --out '${AGGLO_CLI_OUT}/line4_naive.csv'"
  OUTPUT_FILE ${AGGLO_CLI_OUT}/line4_naive.csv OUTPUT_LINES 3 OUTPUT_REGEX "^1,3,1,2\n2,4,")
# x = 10, 0, 4, 1 under the matrix methods: 1+3 at 1; then average: 2+{1,3} at (4+3)/2,
# 0+rest at (10+9+6)/3; complete: 4, 10; single: 3, 6.
agglo_cli_test(cluster_average ARGS "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage average --out '${AGGLO_CLI_OUT}/line4_average.csv'"
  STDOUT "wrote 3 merges .average linkage, auto builder."
  OUTPUT_FILE ${AGGLO_CLI_OUT}/line4_average.csv OUTPUT_LINES 3 OUTPUT_REGEX "^1,3,1,2\n2,4,3[.]5,3\n0,5,8[.]3333333333333339,4\n$")
agglo_cli_test(cluster_complete ARGS "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage complete --out '${AGGLO_CLI_OUT}/line4_complete.csv'"
  OUTPUT_FILE ${AGGLO_CLI_OUT}/line4_complete.csv OUTPUT_LINES 3 OUTPUT_REGEX "^1,3,1,2\n2,4,4,3\n0,5,10,4\n$")
agglo_cli_test(cluster_single ARGS "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage single --out '${AGGLO_CLI_OUT}/line4_single.csv'"
  OUTPUT_FILE ${AGGLO_CLI_OUT}/line4_single.csv OUTPUT_LINES 3 OUTPUT_REGEX "^1,3,1,2\n2,4,3,3\n0,5,6,4\n$")
agglo_cli_test(cluster_ward_matrix ARGS "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --builder matrix --out '${AGGLO_CLI_OUT}/line4_ward_matrix.csv'"
  OUTPUT_FILE ${AGGLO_CLI_OUT}/line4_ward_matrix.csv OUTPUT_LINES 3
  OUTPUT_REGEX "^1,3,1,2\n2,4,4[.]04145188432738[0-9]*,3\n0,5,10[.]206207261596[0-9]*,4\n$")
# Two points 100 coordinates apart by 1 each: distance 10, whatever the method (any dimension).
agglo_cli_test(cluster_wide ARGS "cluster '${AGGLO_CLI_DATA}/wide.csv' --linkage median --out '${AGGLO_CLI_OUT}/wide.csv'"
  STDOUT "^2 points in 100 dimensions: wrote 1 merges"
  OUTPUT_FILE ${AGGLO_CLI_OUT}/wide.csv OUTPUT_LINES 1 OUTPUT_REGEX "^0,1,10,2\n$")
agglo_cli_test(cluster_centroid_crlf ARGS "cluster '${AGGLO_CLI_DATA}/triangle_crlf.csv' --linkage centroid --out '${AGGLO_CLI_OUT}/triangle.csv'"
  OUTPUT_FILE ${AGGLO_CLI_OUT}/triangle.csv OUTPUT_LINES 2 OUTPUT_REGEX "^0,1,1,2\n2,3,3,3\n$")

# --- errors: exit code 2, one line naming the problem ---
agglo_cli_error(no_command "" "missing command")
agglo_cli_error(unknown_command "frobnicate" "unknown command 'frobnicate'")
agglo_cli_error(unknown_flag "build default --fast" "unknown option '--fast'.*agglo build --help")
agglo_cli_error(unknown_cluster_flag "cluster x.csv --linkage ward --out z.csv -v" "unknown option '-v'")
agglo_cli_error(repeated_flag "build default --json --json" "option '--json' given twice")
agglo_cli_error(missing_value "build default --builder" "option '--builder' needs a value")
agglo_cli_error(missing_value_before_flag "build default --metric --json" "option '--metric' needs a value")
agglo_cli_error(missing_out_value "cluster x.csv --linkage ward --out" "option '--out' needs a value")
agglo_cli_error(missing_scene "build" "missing argument SCENE")
agglo_cli_error(extra_argument "build default grid:5" "unexpected argument 'grid:5'")
agglo_cli_error(bad_scene_count "build random:abc" "scene 'random:abc': N 'abc' is not a positive integer")
agglo_cli_error(bad_scene_seed "build random:10:x" "scene 'random:10:x': SEED 'x' is not an unsigned")
agglo_cli_error(bad_scene_kind "build cornell" "scene 'cornell': unknown scene 'cornell'")
agglo_cli_error(bad_builder "build default --builder quick" "unknown builder 'quick' .expected naive, heap, local or parallel.")
agglo_cli_error(bad_metric "build default --metric sah" "unknown metric 'sah'")
agglo_cli_error(naive_too_large "build random:6000 --builder naive" "naive builder .* refuses more than 5000 elements, got 6000")
agglo_cli_error(missing_linkage "cluster '${AGGLO_CLI_DATA}/line4.csv' --out '${AGGLO_CLI_OUT}/z.csv'" "missing required option --linkage")
agglo_cli_error(missing_out "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward" "missing required option --out")
agglo_cli_error(bad_linkage "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage upgma --out '${AGGLO_CLI_OUT}/z.csv'"
  "unknown linkage 'upgma' .expected ward, centroid, single, complete, average, weighted or median.")
agglo_cli_error(single_heap "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage single --builder heap --out '${AGGLO_CLI_OUT}/z.csv'"
  "single linkage has no point builder")
agglo_cli_error(centroid_local "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage centroid --builder local --out '${AGGLO_CLI_OUT}/z.csv'"
  "centroid linkage is not reducible: use --builder naive or heap")
agglo_cli_error(unreadable_file "cluster '${AGGLO_CLI_OUT}/no-such-points.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "no-such-points.csv: cannot open: No such file or directory")
agglo_cli_error(directory_as_file "cluster '${AGGLO_CLI_DATA}' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'" "data: cannot read: is a directory")
agglo_cli_error(csv_bad_number "cluster '${AGGLO_CLI_DATA}/bad_number.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "bad_number.csv:3:2: 'abc' is not a number")
agglo_cli_error(csv_bad_columns "cluster '${AGGLO_CLI_DATA}/bad_columns.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "bad_columns.csv:4: expected 2 columns .as in the header., found 3")
agglo_cli_error(csv_nan "cluster '${AGGLO_CLI_DATA}/nan.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "nan.csv:2:1: 'nan' is NaN, coordinates must be finite")
agglo_cli_error(csv_empty "cluster '${AGGLO_CLI_DATA}/empty.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "empty.csv: empty file")
# The reader's limits and line-level errors, each naming the line. Files too large or too odd to
# keep in data/ are written here at configure time: a 70000-byte line (limit 65536) as line 2,
# and a NUL byte inside a field. The coordinate-count limit (2^28) needs a 2 GiB file, so it is
# tested through CsvLimits in tests/stability_csv_test.cpp instead.
string(REPEAT "1" 70000 agglo_cli_long_field)
file(WRITE ${AGGLO_CLI_OUT}/long_line.csv "1,2\n${agglo_cli_long_field},3\n")
file(WRITE ${AGGLO_CLI_OUT}/header_only.csv "x,y\n")
file(WRITE ${AGGLO_CLI_OUT}/blank_inside.csv "1,2\n\n3,4\n")
file(WRITE ${AGGLO_CLI_OUT}/short_row.csv "x,y,z\n1,2,3\n4,5\n")
file(WRITE ${AGGLO_CLI_OUT}/empty_field.csv "1,2\n3,\n")
agglo_cli_error(csv_line_too_long "cluster '${AGGLO_CLI_OUT}/long_line.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "long_line.csv:2: line longer than 65536 bytes .at most 65536 are supported.")
agglo_cli_error(csv_header_only "cluster '${AGGLO_CLI_OUT}/header_only.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "header_only.csv: no data rows after the header")
agglo_cli_error(csv_blank_line_inside "cluster '${AGGLO_CLI_OUT}/blank_inside.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "blank_inside.csv:2: blank line inside the data")
agglo_cli_error(csv_short_row "cluster '${AGGLO_CLI_OUT}/short_row.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "short_row.csv:3: expected 3 columns .as in the header., found 2")
agglo_cli_error(csv_empty_field "cluster '${AGGLO_CLI_OUT}/empty_field.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "empty_field.csv:2:2: empty field, expected a number")
file(WRITE ${AGGLO_CLI_OUT}/huge_coordinate.csv "0,0\n1e300,2\n")
agglo_cli_error(points_out_of_range "cluster '${AGGLO_CLI_OUT}/huge_coordinate.csv' --linkage ward --out '${AGGLO_CLI_OUT}/z.csv'"
  "element 1: coordinate 0 = 1e.300 is out of range for the ward metric")
agglo_cli_error(unwritable_output "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --out '${AGGLO_CLI_OUT}/no-such-dir/z.csv'"
  "no-such-dir/z.csv: cannot write: No such file or directory")

# --- divisive builders and the ray caster (render) ---
agglo_cli_test(build_binned_sah_json ARGS "build random:3000:4 --builder binned-sah --threads 2 --json"
  JSON_FIELDS "scene,elements,builder,threads,metric,build_seconds,sah_cost,tree_hash,max_depth,merges"
  STDOUT "\"builder\":\"binned-sah\",\"threads\":2,.*\"merges\":2999,")
agglo_cli_test(build_median_summary ARGS "build grid:500 --builder median"
  STDOUT "^scene grid:500: 500 triangles\nbuilder median, metric area: .*SAH cost [0-9].*max depth 9,")
agglo_cli_error(divisive_with_metric "build default --builder median --metric volume"
  "--metric applies to the agglomerative builders; the median builder splits by box centroids")
agglo_cli_error(bad_bvh_builder "build default --builder sweep"
  "unknown builder 'sweep' .expected naive, heap, local or parallel, an approximate one: ploc or aac, or a divisive baseline: binned-sah or median.")
agglo_cli_error(cluster_divisive "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --builder median --out '${AGGLO_CLI_OUT}/z.csv'"
  "the median builder builds BVHs over boxes: cluster points with naive, heap, local, parallel or flann")
agglo_cli_error(cluster_unknown_builder "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --builder fast --out '${AGGLO_CLI_OUT}/z.csv'"
  "unknown linkage builder 'fast' .expected auto, matrix, vector or a point builder: naive, heap, local, parallel, flann.")

agglo_cli_test(render_help ARGS "render --help" STDOUT "^Usage: agglo render SCENE .--preset exact.fast.quality.[\n ]+.--builder naive.heap.local.parallel.ploc.aac.binned-sah.median.[\n ].*--hybrid S .*--optimize R .*--treelets R .*--bvh B +the older name of --builder.*--spp.*--camera.*--out.*--json")
agglo_cli_test(render_json ARGS "render random:2000:3 --builder binned-sah --width 40 --height 30 --spp 2 --threads 2 --json"
  JSON_FIELDS "scene,elements,builder,threads,width,height,spp,build_seconds,sah_cost,render_seconds,eye_rays,shadow_rays,rays_per_second,nodes_per_ray,triangle_tests_per_ray,image_hash,out"
  STDOUT "\"builder\":\"binned-sah\",\"threads\":2,\"width\":40,\"height\":30,\"spp\":2,.*\"eye_rays\":2400,")
agglo_cli_test(render_summary ARGS "render grid:200 --bvh median --width 16 --height 12 --camera 5,5,30,5,5,0,60"
  STDOUT "^scene grid:200: 200 triangles, median BVH built in .*\n16 x 12: 192 eye \\+ [0-9]+ shadow rays in .*rays/s\nper ray: ")
agglo_cli_png(render.png_size "render random:500:2 --width 37 --height 21 --out '${AGGLO_CLI_OUT}/render_37x21.png'"
  ${AGGLO_CLI_OUT}/render_37x21.png 37 21)
agglo_cli_png(render.png_default_size "render random:300 --bvh heap --out '${AGGLO_CLI_OUT}/render_default.png'"
  ${AGGLO_CLI_OUT}/render_default.png 320 240)
set(agglo_cli_image image_hash,eye_rays,shadow_rays)
agglo_cli_same(render.same_image ARGS "render random:600:5 --json --width 48 --height 32 --spp 2 --threads 2"
  VARIANTS "--builder naive|--builder heap|--builder local|--builder parallel|--builder binned-sah|--builder median"
  KEYS ${agglo_cli_image})
agglo_cli_same(render.same_image_with_leaves ARGS "render random:600:5 --json --width 48 --height 32 --spp 2 --leaves 8"
  VARIANTS "--builder local|--builder binned-sah" KEYS ${agglo_cli_image})
# README's recommended recipe, over two builders: a different BVH, the same image.
agglo_cli_same(render.same_image_recipe ARGS "render random:600:5 --json --width 48 --height 32 --spp 2 --threads 2"
  VARIANTS "--builder local|--hybrid 1 --optimize 8 --treelets 3|--builder binned-sah --hybrid 1 --optimize 8 --treelets 3 --leaves 4"
  KEYS ${agglo_cli_image})
# README's recommended recipe reaches the traced BVH: the stages run, and the image is the same.
agglo_cli_test(render_recipe ARGS "render random:600:5 --hybrid 1 --optimize 8 --treelets 3 --width 16 --height 12 --json"
  STDOUT "\"builder\":\"local\",.*\"hybrid_cluster_size\":1,\"optimize_rounds\":8,\"treelet_rounds\":3,\"sah_cost_before_stages\":[0-9.e+-]+,\"sah_cost\":[0-9.e+-]+,.*\"eye_rays\":192,")
agglo_cli_error(render_treelet_leaves_alone "render random:100 --treelet-leaves 5"
  "--treelet-leaves applies to --treelets R, which is not given")
agglo_cli_test(render_leaves_json ARGS "render grid:400 --leaves 4 --width 8 --height 6 --json"
  STDOUT "\"max_leaf_size\":4,\"leaves\":[1-9][0-9]*,\"sah_cost_with_leaves\":")
agglo_cli_error(render_bad_width "render random:100 --width 0" "option --width: '0' is not an integer from 1 to 16384")
agglo_cli_error(render_bad_spp "render random:100 --spp lots" "option --spp: 'lots' is not an integer from 1 to 4096")
agglo_cli_error(render_bad_camera "render random:100 --camera 1,2,3" "camera '1,2,3': expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found 3")
agglo_cli_error(render_bad_bvh "render random:100 --bvh quick" "unknown builder 'quick'")
agglo_cli_test(render_bvh_alias ARGS "render random:300 --bvh median --width 8 --height 6 --json" STDOUT "\"builder\":\"median\"")
agglo_cli_error(render_builder_and_bvh "render random:100 --builder heap --bvh local" "--bvh is the older name of --builder: give one of them")
agglo_cli_error(render_naive_too_large "render random:6000 --bvh naive" "naive builder .* refuses more than 5000 elements")
agglo_cli_error(render_missing_scene "render --json" "missing argument SCENE")
agglo_cli_error(render_unwritable "render random:50 --width 4 --height 4 --out '${AGGLO_CLI_OUT}/no-such-dir/x.png'"
  "no-such-dir/x.png: cannot write: No such file or directory")

# --- Lightcuts (light sets, light trees, the renderer against the reference) ---
agglo_cli_test(lightcuts_help ARGS "lightcuts --help"
  STDOUT "^Usage: agglo lightcuts SCENE .*\\[--tree agglomerative.divisive3d.divisive6d.saoh\\].*\\[--builder naive.heap.local.parallel\\].*--threshold.*--json")
set(agglo_cli_lightcuts_fields "scene,triangles,lights,light_kind,area_lights,channels,summary,tree,builder,c,threads,width,height,spp,threshold,max_cut,min_distance,bvh_seconds,lights_seconds,tree_build_seconds,light_tree_seconds,tree_best_match_queries,tree_nodes_visited,tree_distance_evaluations,bytes_per_cluster,bytes_per_summary,tree_hash,avg_cut_size,cuts_at_max,shadow_rays,render_seconds,reference_pixels,relative_error_mean,relative_error_p99,reference_seconds,out")
agglo_cli_test(lightcuts_json ARGS "lightcuts default --lights 600 --direct 64 --width 24 --height 18 --reference-pixels 32 --threads 2 --json"
  JSON_FIELDS "${agglo_cli_lightcuts_fields}"
  STDOUT "\"lights\":600,\"light_kind\":\"vpl\",\"area_lights\":1,\"channels\":3,\"summary\":\"oriented\",\"tree\":\"agglomerative\",\"builder\":\"local\",.*\"reference_pixels\":[1-9]")
agglo_cli_test(lightcuts_summary ARGS "lightcuts random:500:2 --tree divisive6d --lights 300 --direct 300 --width 8 --height 6"
  STDOUT "^scene random:500:2: 500 triangles. 300 oriented .area light and VPL. lights placed in .*\nlight tree divisive6d: built in .*\n8 x 6 x 1 spp, threshold 0.02: average cut [0-9.]+ nodes")
# The SAOH light BVH reports what every other tree does, vpl and omni sets alike.
agglo_cli_test(lightcuts_saoh_json ARGS "lightcuts default --tree saoh --lights 600 --direct 64 --width 24 --height 18 --reference-pixels 32 --threads 2 --json"
  JSON_FIELDS "${agglo_cli_lightcuts_fields}"
  STDOUT "\"lights\":600,\"light_kind\":\"vpl\",\"area_lights\":1,\"channels\":3,\"summary\":\"oriented\",\"tree\":\"saoh\",\"builder\":null,.*\"reference_pixels\":[1-9]")
agglo_cli_test(lightcuts_saoh_omni_json ARGS "lightcuts random:500:2 --light-kind omni --tree saoh --lights 200 --width 8 --height 6 --reference-pixels 8 --json"
  JSON_FIELDS "${agglo_cli_lightcuts_fields}"
  STDOUT "\"lights\":200,\"light_kind\":\"omni\",\"area_lights\":0,.*\"tree\":\"saoh\",\"builder\":null,")
# Above the builder's grain of 4096 lights the top splits run in parallel: the same tree.
agglo_cli_same(lightcuts.saoh_threads
  ARGS "lightcuts random:800:4 --tree saoh --lights 9000 --direct 100 --width 8 --height 6 --reference-pixels 0 --json"
  VARIANTS "--threads 1|--threads 2|--threads 3" KEYS tree_hash,avg_cut_size)
agglo_cli_test(lightcuts_omni_mono ARGS "lightcuts random:500:2 --light-kind omni --mono --tree divisive3d --lights 200 --width 8 --height 6 --json"
  STDOUT "\"lights\":200,\"light_kind\":\"omni\",\"area_lights\":0,\"channels\":1,\"summary\":\"omni\",\"tree\":\"divisive3d\",\"builder\":null,")
agglo_cli_same(lightcuts.same_tree
  ARGS "lightcuts random:800:4 --lights 700 --direct 100 --width 8 --height 6 --reference-pixels 0 --threads 2 --json"
  VARIANTS "--builder naive|--builder heap|--builder local|--builder parallel" KEYS tree_hash,avg_cut_size)
# An omni set's compact summary (no direction box, 3-D key) gives the tree of the full one.
agglo_cli_same(lightcuts.omni_summaries
  ARGS "lightcuts random:800:4 --light-kind omni --lights 500 --width 8 --height 6 --reference-pixels 0 --json"
  VARIANTS "--mono|--mono --full-summary" KEYS tree_hash,avg_cut_size)
agglo_cli_png(lightcuts.png_size "lightcuts random:300:2 --lights 200 --width 19 --height 11 --out '${AGGLO_CLI_OUT}/lightcuts_19x11.png'"
  ${AGGLO_CLI_OUT}/lightcuts_19x11.png 19 11)
agglo_cli_error(lightcuts_bad_tree "lightcuts default --tree kd" "option --tree: unknown tree 'kd' .expected agglomerative, divisive3d, divisive6d or saoh.")
agglo_cli_error(lightcuts_omni_6d "lightcuts random:100 --light-kind omni --tree divisive6d --lights 50"
  "--tree divisive6d splits on directions too, and omni lights have none: use divisive3d")
agglo_cli_error(lightcuts_builder_divisive "lightcuts default --tree divisive3d --builder heap"
  "--builder picks the agglomerative builder. the divisive3d tree has none")
agglo_cli_error(lightcuts_approximate_builder "lightcuts default --builder ploc" "option --builder: 'ploc' is not one of naive, heap, local or parallel")
agglo_cli_error(lightcuts_naive_too_large "lightcuts default --builder naive --lights 6000" "naive builder .* refuses more than 5000 elements")
agglo_cli_error(lightcuts_bad_threshold "lightcuts default --threshold 2" "option --threshold: '2' is not a number from 0 to 1")
agglo_cli_error(lightcuts_direct_above_lights "lightcuts default --lights 100 --direct 200" "option --direct: 200 is more than the 100 lights")
agglo_cli_error(lightcuts_direct_omni "lightcuts default --light-kind omni --direct 20" "--direct is the area light's share of a vpl set. omni sets have none")
agglo_cli_test(lightcuts_open_scene ARGS "lightcuts random:200:3 --lights 600 --direct 64 --width 8 --height 6 --reference-pixels 0 --json"
  STDERR "warning: instant radiosity placed [0-9]+ of 536 VPLs: most light paths leave the scene")
agglo_cli_error(lightcuts_full_summary_vpl "lightcuts default --full-summary" "--full-summary compares the agglomerative tree of an omni set")
# Primary lights from a light file (tests/data/lights), and their errors.
set(AGGLO_CLI_LIGHTS ${CMAKE_CURRENT_SOURCE_DIR}/../data/lights)
agglo_cli_test(lightcuts_area_light_file
  ARGS "lightcuts random:800:4 --lights 700 --direct 100 --width 8 --height 6 --area-light @${AGGLO_CLI_LIGHTS}/two_squares.lights"
  STDOUT "^scene random:800:4: 800 triangles. 700 oriented .area light and VPL. lights placed in [0-9.]+ s from 2 area lights\n")
agglo_cli_error(lightcuts_area_light_omni "lightcuts default --light-kind omni --area-light 0,1,0,0,-1,0,1"
  "--area-light gives the primary lights of a vpl set. omni sets have none")
agglo_cli_error(lightcuts_area_light_bad "lightcuts default --area-light 0,1,0,0,-1,0"
  "area light '0,1,0,0,-1,0': expected 7, 8 or 10 numbers cx,cy,cz,nx,ny,nz,side.,power.,r,g,b., found 6")
agglo_cli_error(lightcuts_area_light_missing "lightcuts default --area-light @${AGGLO_CLI_LIGHTS}/none.lights"
  "none.lights: cannot open")
agglo_cli_error(lightcuts_area_light_direct "lightcuts default --direct 1 --area-light @${AGGLO_CLI_LIGHTS}/two_squares.lights"
  "option --direct: 1 samples cannot cover the 2 area lights .at least one each.")
agglo_cli_error(lightcuts_bad_kind "lightcuts default --light-kind laser" "option --light-kind: unknown kind 'laser' .expected vpl or omni.")

# --- scene files (fixtures in tests/data/scenes: tetra.off 4 triangles, quad.bsp a Quake III
# level with one quad polygon face, nan.off and truncated.bsp broken on purpose) ---
set(AGGLO_CLI_SCENES ${CMAKE_CURRENT_SOURCE_DIR}/../data/scenes)
agglo_cli_test(build_off_file ARGS "build '${AGGLO_CLI_SCENES}/tetra.off' --json" STDOUT "\"elements\":4,")
agglo_cli_test(build_bsp_file ARGS "build '${AGGLO_CLI_SCENES}/quad.bsp' --builder heap" STDOUT "quad.bsp: 2 triangles\n")
agglo_cli_test(build_subdivided_file ARGS "build 'subdivide:2:${AGGLO_CLI_SCENES}/tetra.off' --json"
  STDOUT "\"scene\":\"subdivide:2:[^\"]*tetra.off\",\"elements\":64,")
agglo_cli_test(render_bsp_file ARGS "render '${AGGLO_CLI_SCENES}/quad.bsp' --width 8 --height 6 --json"
  STDOUT "\"elements\":2,.*\"width\":8,\"height\":6,")
agglo_cli_error(render_scene_file_nan "render '${AGGLO_CLI_SCENES}/nan.off'" "nan.off:4: vertex 1: y is NaN")
agglo_cli_test(render_camera_file ARGS "render '${AGGLO_CLI_SCENES}/tetra.off' --camera '@${AGGLO_CLI_SCENES}/front.camera' --width 8 --height 6 --json"
  STDOUT "\"elements\":4,")
agglo_cli_error(render_camera_file_bad "render default --camera '@${AGGLO_CLI_SCENES}/short.camera'"
  "short.camera:2: camera '1,2,3,4,5,6': expected 7 numbers")
agglo_cli_error(render_camera_file_missing "render default --camera '@${AGGLO_CLI_OUT}/no.camera'" "no.camera: cannot open: No such file")
agglo_cli_test(scenes_help ARGS "scenes --help" STDOUT "^Usage: agglo scenes fetch[|]list .*--cache DIR")
agglo_cli_error(scene_file_missing "build '${AGGLO_CLI_OUT}/no-such.obj'" "no-such.obj: cannot open: No such file or directory")
agglo_cli_error(scene_file_nan "build '${AGGLO_CLI_SCENES}/nan.off'" "nan.off:4: vertex 1: y is NaN")
agglo_cli_error(scene_file_truncated_bsp "build '${AGGLO_CLI_SCENES}/truncated.bsp'" "truncated.bsp: truncated: 17 bytes, a header needs 144")
agglo_cli_error(scene_file_extension "build '${AGGLO_CLI_SCENES}/tetra.xyz'" "tetra.xyz: unknown scene file extension '.xyz'")
agglo_cli_error(scene_pk3_missing "build '${AGGLO_CLI_OUT}/no-such.pk3:maps/q.bsp'" "no-such.pk3: cannot open: No such file or directory")
agglo_cli_error(scene_subdivide_bad "build subdivide:x:default" "scene 'subdivide:x:default': K 'x' is not an integer")
agglo_cli_error(scenes_unknown_action "scenes frobnicate --cache '${AGGLO_CLI_OUT}'" "unknown action 'frobnicate' .expected fetch or list")
agglo_cli_error(scenes_list_empty "scenes list --cache '${AGGLO_CLI_SCENES}'" "scenes: no cached scenes .run 'agglo scenes fetch")

# --- every name a --help offers: one test per name, the names beyond those, an unknown name ---
set(agglo_cli_list "\\[--builder ([a-z0-9|-]+)\\]")
agglo_cli_names(build.builder HELP "build --help" LIST "${agglo_cli_list}"
  NAMES naive heap local parallel ploc aac binned-sah median
  ARGS "build grid:300 --builder @NAME@ --json" EXPECT "^{\"scene\":\"grid:300\",\"elements\":300,\"builder\":\"@NAME@\",")
agglo_cli_names(build.preset HELP "build --help" LIST "\\[--preset ([a-z0-9|-]+)\\]" NAMES exact fast quality
  ARGS "build grid:300 --preset @NAME@ --json" EXPECT "\"metric\":\"area\",\"preset\":\"@NAME@\",")
agglo_cli_names(build.metric HELP "build --help" LIST "\\[--metric ([a-z0-9|-]+)\\]" NAMES area volume
  ARGS "build grid:300 --metric @NAME@ --json" EXPECT "\"builder\":\"local\",\"threads\":1,\"metric\":\"@NAME@\",")
agglo_cli_names(build.hybrid_weight HELP "build --help" LIST "\\[--hybrid-weight ([a-z0-9|-]+)\\]" NAMES unit cost elements
  ARGS "build grid:300 --hybrid 8 --hybrid-weight @NAME@ --json" EXPECT "\"hybrid_cluster_size\":8,\"hybrid_weight\":\"@NAME@\",")
agglo_cli_names(render.builder HELP "render --help" LIST "${agglo_cli_list}"
  NAMES naive heap local parallel ploc aac binned-sah median
  ARGS "render random:300:2 --builder @NAME@ --width 8 --height 6 --json" EXPECT "\"builder\":\"@NAME@\",.*\"eye_rays\":48,")
agglo_cli_names(render.bvh HELP "render --help" LIST "${agglo_cli_list}" NAMES local median
  ARGS "render random:300:2 --bvh @NAME@ --width 8 --height 6 --json" EXPECT "\"builder\":\"@NAME@\",.*\"eye_rays\":48,")
agglo_cli_names(cluster.builder HELP "cluster --help" LIST "${agglo_cli_list}"
  NAMES auto matrix vector naive heap local parallel flann
  ARGS "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --builder @NAME@ --out '${AGGLO_CLI_OUT}/names_@NAME@.csv'"
  EXPECT "^4 points in 1 dimensions: wrote 3 merges .ward linkage, @NAME@ builder[ )]")
agglo_cli_names(cluster.linkage HELP "cluster --help" LIST "--linkage ([a-z|]+)"
  NAMES single complete average weighted centroid median ward
  ARGS "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage @NAME@ --out '${AGGLO_CLI_OUT}/names_linkage_@NAME@.csv'"
  EXPECT "^4 points in 1 dimensions: wrote 3 merges .@NAME@ linkage, auto builder.")
set(agglo_cli_lightcuts "lightcuts grid:300 --lights 200 --width 8 --height 6 --reference-pixels 48 --json")
set(agglo_cli_cut ".*\"avg_cut_size\":[1-9][0-9.]*,.*\"reference_pixels\":[1-9]")
agglo_cli_names(lightcuts.tree HELP "lightcuts --help" LIST "\\[--tree ([a-z0-9|-]+)\\]"
  NAMES agglomerative divisive3d divisive6d saoh
  ARGS "${agglo_cli_lightcuts} --tree @NAME@" EXPECT "\"tree\":\"@NAME@\",${agglo_cli_cut}")
agglo_cli_names(lightcuts.builder HELP "lightcuts --help" LIST "${agglo_cli_list}" NAMES naive heap local parallel
  ARGS "${agglo_cli_lightcuts} --builder @NAME@" EXPECT "\"tree\":\"agglomerative\",\"builder\":\"@NAME@\",${agglo_cli_cut}")
agglo_cli_names(lightcuts.light_kind HELP "lightcuts --help" LIST "\\[--light-kind ([a-z0-9|-]+)\\]" NAMES vpl omni
  ARGS "${agglo_cli_lightcuts} --light-kind @NAME@" EXPECT "\"lights\":200,\"light_kind\":\"@NAME@\",${agglo_cli_cut}")
# lightcuts --help points --bvh at render's --builder, so the names are render's.
agglo_cli_names(lightcuts.bvh HELP "render --help" LIST "${agglo_cli_list}"
  NAMES naive heap local parallel ploc aac binned-sah median
  ARGS "${agglo_cli_lightcuts} --bvh @NAME@" EXPECT "\"bvh\":\"@NAME@\",\"bvh_seconds\":${agglo_cli_cut}")
# A scene gets the builders that build BVHs; flann clusters points only, so it times a point file.
agglo_cli_names(time.builders HELP "time --help" LIST "among[^a-z]+([a-z0-9|-]+)"
  NAMES naive heap local parallel ploc aac flann binned-sah median
  ARGS "time grid:200 --builders @NAME@ --threads 1 --repeat 1" EXPECT "\n  @NAME@( [a-z]=[^ ]+)* +1 "
  ALT_NAMES flann ALT_ARGS "time '${AGGLO_CLI_DATA}/line4.csv' --builders @NAME@ --threads 1 --repeat 1")
# --builder vector: centroids in any dimension, for the methods with a point policy only.
agglo_cli_test(cluster_vector_wide ARGS "cluster '${AGGLO_CLI_DATA}/wide.csv' --linkage ward --builder vector --out '${AGGLO_CLI_OUT}/wide_vector.csv'"
  STDOUT "^2 points in 100 dimensions: wrote 1 merges .ward linkage, vector builder."
  OUTPUT_FILE ${AGGLO_CLI_OUT}/wide_vector.csv OUTPUT_LINES 1 OUTPUT_REGEX "^0,1,10,2\n$")
agglo_cli_test(cluster_vector_centroid ARGS "cluster '${AGGLO_CLI_DATA}/triangle_crlf.csv' --linkage centroid --builder vector --out '${AGGLO_CLI_OUT}/triangle_vector.csv'"
  OUTPUT_FILE ${AGGLO_CLI_OUT}/triangle_vector.csv OUTPUT_LINES 2 OUTPUT_REGEX "^0,1,1,2\n2,3,3,3\n$")
agglo_cli_error(cluster_vector_single "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage single --builder vector --out '${AGGLO_CLI_OUT}/z.csv'"
  "single linkage has no vector builder .it needs the distance matrix.: use --builder auto or matrix")
agglo_cli_error(cluster_checks_with_vector "cluster '${AGGLO_CLI_DATA}/line4.csv' --linkage ward --builder vector --checks 4 --out '${AGGLO_CLI_OUT}/z.csv'"
  "--checks is the search budget of --builder flann; the vector builder has none")
