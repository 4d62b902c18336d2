#!/usr/bin/env bash
# perf/report.sh: runs the measurements behind every table of perf/RESULTS.md (and the
# measurement tables of DESIGN.md), one group of
# tables per subcommand, through the perf/ programs and scripts; see usage below.
set -euo pipefail

usage() {
    cat <<'EOF'
Usage: perf/report.sh [--quick] [--build DIR] [--out DIR] GROUP...

Regenerates the tables of perf/RESULTS.md and the measurement tables of DESIGN.md: the line
above each table names its GROUP.
Prints the machine (nproc, CPU model, memory, load, git describe) once, then each group's
tables as the perf/ programs print them; every raw output (JSON, CSV, logs) goes to OUT/GROUP/.

Groups, with the expected wall time on an otherwise idle 2-core VM (full; --quick):
  bvh         agglo_bench_bvh, the default room and four real scenes, 5 repetitions:
              build time and SAH against Embree 3, ray time, the passes, leaf collapse,
              PLOC and AAC against Embree MEDIUM                                     6 min; 5 s
  recipe      agglo build: every start (greedy, binned SAH, hybrid S) + reinsertion and
              treelets; SAH over Embree MEDIUM's, read from bvh's output           2 min; 2 s
  approx      agglo time --sweep: every PLOC radius and AAC setting, 1 and 2 threads,
              the error-against-time plots of perf/images                         2 min; 2 s
  flann       perf/make_points.py sets, agglo time --sweep with the FLANN chain
              (no table of its own)                                                4 min; 8 s
  builders    perf/run_builders.sh: heap against locally-ordered, growth in N
              (no table of its own)                                                1 min; 5 s
  parallel    agglo_bench_parallel with perf/parallel_ratios.py, one build per
              process, agglo_peak_memory                                           3 min; 12 s
  time        agglo time on the default scene (README's first command)            10 s; 1 s
  single      agglo_single_linkage: Boruvka against Prim                           7 min; 2 s
  python      perf/python_linkage.py: agglo.linkage against fastcluster and SciPy at
              10^3, 10^4 (medians of REPEAT=3; the report's table is medians of 5),
              10^5 and 10^6 points, and peak memory                               20 min; 7 s
  crossover   perf/linkage_choice.py: the centroid scans against the matrix in 16 to
              128 coordinates                                                      6 min; 5 s
  choice      perf/linkage_choice.py: the automatic builder from 3 to 16 coordinates 8 min; 5 s
  lightcuts   perf/lightcuts_study.py: threshold sweeps over three light sets on
              three scenes (equal-error ratios), 200,000 lights, the light count,
              the scene constant c, tree build times, the plots                   13 min; 5 s
  all         every group above, in this order                                    55 min; 1 min
Not in all:
  scenes      perf/bvh_table.sh at one repetition: eleven real scenes and 3.3 million
              triangles; the passes at 3.3 million triangles                      25 min; -
  python-big  10^5 points in 32 and 128 dimensions, 2 x 10^4 in 128              4 hours; -
  grid        perf/python_linkage.py on three kinds of data, every method: every D
              from 1 to 20, then 24 to 256, at 10^3 (with scikit-learn) and at
              10^4 (no SciPy; the point methods one call each, the others medians
              of 3)                                                              75 min; 8 min
Without the real scenes, bvh, recipe and approx run on the default room alone, lightcuts on
the default room, and scenes is skipped: each says so.

Options:
  --quick      a subset of each group (the default room only, smaller sizes, fewer repetitions)
  --build DIR  use the binaries already in DIR (DIR/apps/agglo, DIR/perf/*, DIR/apps/python) and
               build nothing (also BUILD=DIR). Default: configure and build build-perf
               (cmake -S . -B build-perf -G Ninja -DAGGLO_BUILD_TESTS=OFF, Release)
  --out DIR    where the raw output goes (default build-perf/report; also OUT=DIR)
Environment: SCENES_DIR (the cache of 'agglo scenes fetch'; default $XDG_CACHE_HOME/agglo/scenes
or ~/.cache/agglo/scenes), PYTHON (default /usr/bin/python3: NumPy, SciPy, fastcluster and
matplotlib for the plots), JOBS (parallel compile jobs, default 2).
Real scenes: 'agglo scenes fetch' once (apt-get download of libcgal-demo and openarena-088-data).
EOF
}

root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD:-}
out=${OUT:-}
quick=0
groups=()
while (($#)); do
    case $1 in
    --quick) quick=1 ;;
    --build) build=${2:?--build needs a directory}; shift ;;
    --build=*) build=${1#--build=} ;;
    --out) out=${2:?--out needs a directory}; shift ;;
    --out=*) out=${1#--out=} ;;
    -h | --help) usage; exit 0 ;;
    -*) echo "perf/report.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) groups+=("$1") ;;
    esac
    shift
done
((${#groups[@]})) || { usage >&2; exit 2; }
all_groups=(bvh recipe approx flann builders parallel time single python crossover choice lightcuts)
expanded=()
for g in "${groups[@]}"; do
    case $g in
    all) expanded+=("${all_groups[@]}") ;;
    bvh | recipe | approx | flann | builders | parallel | time | single | python | crossover | choice | lightcuts | scenes | \
        python-big | grid)
        expanded+=("$g") ;;
    *) echo "perf/report.sh: unknown group '$g'" >&2; usage >&2; exit 2 ;;
    esac
done

own_build=0
if [[ -z $build ]]; then
    build=$root/build-perf
    own_build=1
fi
build=$(cd "$build" 2>/dev/null && pwd || echo "$build")
out=${out:-$root/build-perf/report}
mkdir -p "$out"
out=$(cd "$out" && pwd)
PY=${PYTHON:-/usr/bin/python3}
[[ -x $PY ]] || PY=python3
jobs=${JOBS:-2}
cache=${SCENES_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/agglo/scenes}
mesh=$cache/cgal/data/meshes
pk3=$cache/openarena/pak6-patch088.pk3
agglo=$build/apps/agglo
export PYTHONPATH=$build/apps/python${PYTHONPATH:+:$PYTHONPATH}

note() { printf '\n> %s\n' "$*"; }
# Prints the command (on fd 3, the report, whatever the command's output is redirected to), then
# runs it.
show() {
    printf '\n+ %s\n' "$*" >&3
    "$@"
}

# ---- build: only what the groups ask for, only in our own build dir -----------------------------
targets=()
for g in "${expanded[@]}"; do
    case $g in
    bvh) targets+=(agglo_bench_bvh) ;;
    scenes) targets+=(agglo agglo_bench_bvh) ;;
    recipe | approx | flann | time | lightcuts) targets+=(agglo) ;;
    builders) targets+=(agglo_bench_builders) ;;
    parallel) targets+=(agglo agglo_bench_parallel agglo_peak_memory) ;;
    single) targets+=(agglo_single_linkage) ;;
    python | python-big | crossover | choice | grid) targets+=(agglo_python) ;;
    esac
done
if ((own_build)); then
    [[ -f $build/build.ninja ]] || cmake -S "$root" -B "$build" -G Ninja -DAGGLO_BUILD_TESTS=OFF
    wanted=()
    for t in $(printf '%s\n' "${targets[@]}" | sort -u); do
        # agglo_bench_bvh exists only where CMake found Embree 3 (Debian: libembree-dev).
        if [[ $t == agglo_bench_bvh ]] && ! grep -q 'agglo_bench_bvh' "$build/build.ninja"; then
            echo "perf/report.sh: agglo_bench_bvh is not configured (it needs Embree 3: libembree-dev)" >&2
            continue
        fi
        wanted+=("$t")
    done
    ((${#wanted[@]})) && cmake --build "$build" -j "$jobs" --target "${wanted[@]}"
fi

# ---- the machine, once ------------------------------------------------------------------------
{
    echo "# perf/report.sh ${expanded[*]}$( ((quick)) && echo ' --quick')"
    echo
    echo "- started: $(date -u '+%Y-%m-%d %H:%M UTC'); git: $(git -C "$root" describe --always --dirty 2>/dev/null || echo unknown)"
    echo "- nproc: $(nproc); $(lscpu | sed -n 's/^Model name: *//p' | head -1); memory: $(free -g | awk '/^Mem:/ {print $2}') GiB"
    echo "- load: $(cut -d' ' -f1-3 /proc/loadavg) (1, 5, 15 minutes)"
    echo "- compiler: $(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt" 2>/dev/null | head -1) ($(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt" 2>/dev/null))"
    echo "- build: $build; output: $out; scenes: $cache"
} | tee "$out/report.md"

# ---- helpers ----------------------------------------------------------------------------------
have_scenes() { [[ -f $mesh/armadillo.off && -f $mesh/bunny00.off && -f $pk3 ]]; }
scenes_missing() {
    note "real scenes not found in $cache: run '$agglo scenes fetch${SCENES_DIR:+ --cache $cache}' once" \
        "(apt-get download of libcgal-demo and openarena-088-data), then rerun; $*"
}
# The five scenes of the BVH tables, or the default room alone (quick, or no cache).
five_scenes() {
    if ((quick)); then
        scenes=(default)
    elif have_scenes; then
        scenes=(default "$mesh/armadillo.off" "$mesh/bunny00.off" "$pk3:maps/oa_thor.bsp" "$pk3:maps/am_underworks2.bsp")
    else
        scenes=(default)
        scenes_missing "the real scenes' rows are skipped, the default room runs alone"
    fi
}
need() { # FILE WHAT
    [[ -x $1 ]] && return 0
    note "$1 is missing ($2): skipping"
    return 1
}
need_python() {
    "$PY" -c 'import numpy, scipy, fastcluster, agglo' 2>/dev/null && return 0
    note "$PY cannot import numpy, scipy, fastcluster and agglo (PYTHONPATH=$build/apps/python; Debian: python3-scipy, pip install fastcluster): skipping $1"
    return 1
}
have_matplotlib() {
    "$PY" -c 'import matplotlib' 2>/dev/null && return 0
    note "$PY has no matplotlib (Debian: python3-matplotlib): no plots"
    return 1
}
section() { printf '\n## %s\n' "$1"; mkdir -p "$out/$2"; }

# ---- the groups -------------------------------------------------------------------------------
g_bvh() {
    section "bvh: BVH build time, SAH cost, ray time, passes, leaf collapse, approximate builders" bvh
    need "$build/perf/agglo_bench_bvh" "it needs Embree 3: libembree-dev" || return 0
    local scenes
    five_scenes
    local args=(--reps 5)
    ((quick)) && args=(--reps 1 --width 64 --height 48 --spp 1)
    show "$build/perf/agglo_bench_bvh" "${scenes[@]}" "${args[@]}" --json "$out/bvh/bvh.jsonl" \
        2>"$out/bvh/bvh.log" | tee "$out/bvh/bvh.md"
}

g_recipe() {
    section "recipe: every start, reinsertion and treelets" recipe
    local scenes
    five_scenes
    local variants=("greedy|" "treelets only|--treelets 3" "greedy + pass|--optimize 8 --treelets 3"
        "binned SAH + pass|--builder binned-sah --optimize 8 --treelets 3")
    local s
    for s in 256 32 8 4 1; do variants+=("hybrid S=$s + pass|--hybrid $s --optimize 8 --treelets 3"); done
    ((quick)) && variants=("greedy|" "greedy + pass|--optimize 8 --treelets 3" "hybrid S=8 + pass|--hybrid 8 --optimize 8 --treelets 3")
    : >"$out/recipe/recipe.tsv"
    local scene v label options
    for scene in "${scenes[@]}"; do
        for v in "${variants[@]}"; do
            label=${v%%|*} options=${v#*|}
            # shellcheck disable=SC2086 # the options are words
            printf '%s\t%s\t%s\n' "$scene" "$label" "$("$agglo" build "$scene" $options --threads 2 --json)" >>"$out/recipe/recipe.tsv"
        done
    done
    echo "(agglo build SCENE OPTIONS --threads 2 --json, one line per run in $out/recipe/recipe.tsv)"
    "$PY" - "$out/recipe/recipe.tsv" "$out/bvh/bvh.jsonl" <<'EOF'
import json, os, sys
medium = {}
if os.path.exists(sys.argv[2]):
    for line in open(sys.argv[2]):
        row = json.loads(line)
        medium[row["scene"]] = row["sah"].get("embree_medium_2t")
runs, scenes, labels = {}, [], []
for line in open(sys.argv[1]):
    scene, label, text = line.rstrip("\n").split("\t", 2)
    runs[scene, label] = json.loads(text)
    scenes += [scene] if scene not in scenes else []
    labels += [label] if label not in labels else []
over = all(medium.get(s) for s in scenes)
print("\nSAH cost" + (" over Embree MEDIUM's (from bvh's output)" if over else " (run bvh first for the ratios to Embree MEDIUM)")
      + "; below it, the passes' seconds\n")
print("| scene | " + " | ".join(labels) + " |")
print("|---|" + "---:|" * len(labels))
for s in scenes:
    cells = []
    for label in labels:
        r = runs[s, label]
        cells.append("%.3f" % (r["sah_cost"] / medium[s]) if over else "%.3f" % r["sah_cost"])
    print("| %s | %s |" % (os.path.basename(s.split(":maps/")[-1]), " | ".join(cells)))
print()
for s in scenes:
    r = runs.get((s, "greedy + pass"))
    if r:
        print("- %s greedy + pass: reinsertion %.3f s, treelets %.3f s (2 threads)"
              % (os.path.basename(s), r.get("optimize_seconds", 0), r.get("treelet_seconds", 0)))
EOF
}

g_scenes() {
    section "scenes: eleven real scenes and 3.3 million triangles" scenes
    if ((quick)); then note "scenes is not in --quick (about 25 minutes)"; return 0; fi
    have_scenes || { scenes_missing "skipping the eleven-scene and 3.3-million-triangle tables"; return 0; }
    need "$build/perf/agglo_bench_bvh" "it needs Embree 3: libembree-dev" || return 0
    REPS=1 BIG_REPS=1 SCENES_DIR=$cache show sh "$root/perf/bvh_table.sh" "$build" "$out/scenes" | tee "$out/scenes/bvh_table.md"
    local big=subdivide:3:$mesh/armadillo.off
    show "$agglo" build "$big" --hybrid 8 --optimize 8 --treelets 3 --threads 2 --json | tee "$out/scenes/big_recipe.json"
    show "$agglo" build "$big" --treelets 3 --threads 1 --json | tee "$out/scenes/big_treelets_1t.json"
    show "$agglo" build "$big" --treelets 3 --threads 2 --json | tee "$out/scenes/big_treelets_2t.json"
}

g_approx() {
    section "approx: error against build time, every PLOC radius and AAC setting" approx
    local scenes
    five_scenes
    local args=(--threads "1,2" --repeat 3)
    ((quick)) && args=(--threads 1 --repeat 1)
    show "$agglo" time "${scenes[@]}" --builders local,ploc,aac,binned-sah,median --sweep "${args[@]}" \
        --json "$out/approx/sweep.json" --csv "$out/approx/sweep.csv" | tee "$out/approx/sweep.txt"
    if have_matplotlib; then
        "$PY" "$root/perf/plot_time.py" "$out/approx/sweep.json" --threads 1 --out "$out/approx"
        ((quick)) || "$PY" "$root/perf/plot_time.py" "$out/approx/sweep.json" --threads 2 --out "$out/approx"
    fi
}

g_flann() {
    section "flann: the FLANN chain on point sets, error against time" flann
    local d=$out/flann
    "$PY" "$root/perf/make_points.py" 20000 3 50 1 "$d/blobs_20k_3d.csv"
    if ((quick)); then
        show "$agglo" time "$d/blobs_20k_3d.csv" --builders local,flann --sweep --threads 1 --repeat 1 \
            --csv "$d/quick.csv" --json "$d/quick.json" | tee "$d/quick.txt"
        return 0
    fi
    "$PY" "$root/perf/make_points.py" 20000 8 50 3 "$d/blobs_20k_8d.csv"
    "$PY" "$root/perf/make_points.py" 10000 16 50 2 "$d/blobs_10k_16d.csv"
    "$PY" "$root/perf/make_points.py" 10000 16 1 4 "$d/gauss_10k_16d.csv"
    show "$agglo" time "$d/blobs_20k_3d.csv" "$d/blobs_20k_8d.csv" "$d/blobs_10k_16d.csv" \
        --builders local,parallel,flann --sweep --threads 1,2 --repeat 3 --csv "$d/blobs.csv" --json "$d/blobs.json" |
        tee "$d/blobs.txt"
    show "$agglo" time "$d/gauss_10k_16d.csv" --builders local,parallel,flann --sweep --threads 1 --repeat 3 \
        --csv "$d/gauss.csv" --json "$d/gauss.json" | tee "$d/gauss.txt"
    have_matplotlib && "$PY" "$root/perf/plot_time.py" "$d/blobs.json" "$d/gauss.json" --threads 1 --out "$d"
    return 0
}

g_builders() {
    section "builders: heap against locally-ordered, growth in N" builders
    need "$build/perf/agglo_bench_builders" "Google Benchmark: libbenchmark-dev" || return 0
    if ((quick)); then
        show "$build/perf/agglo_bench_builders" --benchmark_filter='^bm_(heap|lo)_(random/(10000|100000)/|scene)' \
            --benchmark_enable_random_interleaving=true --benchmark_format=json \
            --benchmark_out="$out/builders/bench_builders.json" --benchmark_out_format=json >/dev/null
        "$PY" "$root/perf/fit_exponent.py" "$out/builders/bench_builders.json" | tee "$out/builders/builders.md"
    else
        show sh "$root/perf/run_builders.sh" "$build" "$out/builders/bench_builders.json" | tee "$out/builders/builders.md"
    fi
}

g_parallel() {
    section "parallel: the parallel builder's scaling and peak memory" parallel
    need "$build/perf/agglo_bench_parallel" "Google Benchmark: libbenchmark-dev" || return 0
    local d=$out/parallel n=1000000 rounds=7 filter=.
    ((quick)) && n=100000 rounds=3 filter='^bm_(sequential|parallel)/N:100000/'
    show "$build/perf/agglo_bench_parallel" --benchmark_filter="$filter" --benchmark_enable_random_interleaving=true \
        --benchmark_format=json --benchmark_out="$d/bench_parallel.json" --benchmark_out_format=json >/dev/null
    "$PY" "$root/perf/parallel_ratios.py" "$d/bench_parallel.json" | tee "$d/parallel_ratios.md"
    echo
    echo "One build per process: $agglo build random:$n:1 --builder parallel --threads T --json, $rounds rounds"
    : >"$d/one_build.tsv"
    local r t
    for ((r = 0; r < rounds; ++r)); do
        for t in 2 1; do
            printf '%s\t%s\n' "$t" "$("$agglo" build "random:$n:1" --builder parallel --threads "$t" --json)" >>"$d/one_build.tsv"
        done
    done
    "$PY" - "$d/one_build.tsv" <<'EOF'
import json, statistics, sys
times = {}
for line in open(sys.argv[1]):
    t, text = line.rstrip("\n").split("\t", 1)
    times.setdefault(int(t), []).append(json.loads(text)["build_seconds"])
print("\n| threads | seconds | median | 2T / 1T |\n|---:|---|---:|---:|")
for t in sorted(times, reverse=True):
    s = sorted(times[t])
    ratio = "%.2f" % (statistics.median(times[1]) / statistics.median(s)) if t == 2 and 1 in times else ""
    print("| %d | %s | %.3f | %s |" % (t, ", ".join("%.3f" % v for v in s), statistics.median(s), ratio))
EOF
    need "$build/perf/agglo_peak_memory" "perf/peak_memory.cpp" || return 0
    echo
    show "$build/perf/agglo_peak_memory" "$n" 2 | tee "$d/peak_memory.jsonl"
    show "$build/perf/agglo_peak_memory" "$n" 1 | tee -a "$d/peak_memory.jsonl"
    show "$build/perf/agglo_peak_memory" "$n" 1 sequential | tee -a "$d/peak_memory.jsonl"
}

g_time() {
    section "time: agglo time on the default scene" time
    if ((quick)); then
        show "$agglo" time --threads 1,2 --repeat 1 --json "$out/time/time.json" | tee "$out/time/time.txt"
    else
        show "$agglo" time --json "$out/time/time.json" | tee "$out/time/time.txt"
    fi
}

g_single() {
    section "single: Boruvka against Prim" single
    need "$build/perf/agglo_single_linkage" "perf/single_linkage.cpp" || return 0
    if ((quick)); then
        show "$build/perf/agglo_single_linkage" 10000 6 | tee "$out/single/single.txt"
    else
        show "$build/perf/agglo_single_linkage" 1000 12 | tee "$out/single/single.txt"
        show "$build/perf/agglo_single_linkage" 2048 12 | tee -a "$out/single/single.txt"
        show "$build/perf/agglo_single_linkage" 4096 12 | tee -a "$out/single/single.txt"
        show "$build/perf/agglo_single_linkage" 10000 16 | tee -a "$out/single/single.txt"
        show "$build/perf/agglo_single_linkage" 100000 14 | tee -a "$out/single/single.txt"
    fi
}

linkage() { show "$PY" "$root/perf/python_linkage.py" --threads 2 "$@"; }

g_python() {
    section "python: agglo.linkage against fastcluster and SciPy" python
    need_python python || return 0
    local d=$out/python
    if ((quick)); then
        linkage --sizes 1000 --dims 3,32 --repeat 1 | tee "$d/quick.md"
        linkage --sizes 10000 --dims 3 --methods ward,single --repeat 1 | tee -a "$d/quick.md"
        return 0
    fi
    linkage --sizes 10000 --dims 2,3,8,32,128 --repeat "${REPEAT:-3}" --csv "$d/n1e4.csv" | tee "$d/n1e4.md"
    linkage --sizes 100000 --dims 2,3,8 --methods ward,centroid,median,single --repeat 1 --csv "$d/n1e5.csv" | tee "$d/n1e5.md"
    linkage --sizes 1000000 --dims 3 --methods ward,centroid,median,single --repeat 1 --fastcluster-max 200000 \
        --csv "$d/n1e6.csv" | tee "$d/n1e6.md"
    linkage --sizes 1000 --dims 2,3,8,32,128 --repeat 5 --csv "$d/n1e3.csv" | tee "$d/n1e3.md"
    linkage --memory --sizes 10000 --dims 3 | tee "$d/memory.md"
    linkage --memory --sizes 100000 --dims 3 --methods ward,centroid,median,single | tee -a "$d/memory.md"
}

g_python_big() {
    section "python-big: many coordinates" python-big
    if ((quick)); then note "python-big is not in --quick (about 4 hours)"; return 0; fi
    need_python python-big || return 0
    local d=$out/python-big
    linkage --sizes 20000 --dims 128 --methods ward,centroid,median --repeat 1 | tee "$d/n2e4_d128.md"
    linkage --memory --sizes 20000 --dims 128 --methods ward,centroid,median | tee "$d/memory.md"
    linkage --sizes 100000 --dims 32 --methods ward,centroid,median,single --repeat 1 | tee "$d/n1e5_d32.md"
    local m
    for m in single median centroid ward; do
        linkage --sizes 100000 --dims 128 --methods "$m" --repeat 1 | tee -a "$d/n1e5_d128.md"
    done
}

g_grid() {
    section "grid: agglo.linkage against fastcluster, SciPy and scikit-learn in every dimension" grid
    need_python grid || return 0
    local d=$out/grid every=1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,24,32,48,64,128,256
    if ((quick)); then
        linkage --sizes 1000 --dims 1,8,16,64 --kinds normal,blobs,curve --repeat 1 --sklearn | tee "$d/quick.md"
        return 0
    fi
    linkage --sizes 1000 --dims "$every" --kinds normal,blobs,curve --repeat 5 --sklearn --csv "$d/n1e3.csv" |
        tee "$d/n1e3.md"
    linkage --sizes 10000 --dims "$every" --kinds normal,blobs,curve --repeat 1 --scipy-max 0 \
        --methods ward,centroid,median --csv "$d/n1e4.csv" | tee "$d/n1e4.md"
    linkage --sizes 10000 --dims "$every" --kinds normal,blobs,curve --repeat 5 --scipy-max 0 \
        --methods single --csv "$d/n1e4_single.csv" | tee "$d/n1e4_single.md"
    linkage --sizes 10000 --dims "$every" --kinds normal,blobs,curve --repeat 3 --scipy-max 0 \
        --methods complete,average,weighted --csv "$d/n1e4_matrix.csv" | tee "$d/n1e4_matrix.md"
    linkage --memory --sizes 20000 --dims 3 | tee "$d/memory.md"
    linkage --memory --sizes 100000 --dims 3 --methods ward,centroid,median,single | tee -a "$d/memory.md"
}

g_crossover() {
    section "crossover: the centroid scans against the matrix by rows and coordinates" crossover
    need_python crossover || return 0
    local sizes=500,1000,2000,3000,5000,10000 dims=16,24,32,64,128
    ((quick)) && sizes=500,1000 dims=16,64
    "$PY" "$root/perf/linkage_choice.py" --kinds normal --sizes "$sizes" --dims "$dims" --repeat 3 --no-fastcluster |
        tee "$out/crossover/crossover.md"
}

g_choice() {
    section "choice: the automatic linkage builder from 3 to 16 coordinates" choice
    need_python choice || return 0
    local d=$out/choice
    if ((quick)); then
        "$PY" "$root/perf/linkage_choice.py" --sizes 1000 --dims 5,12 --repeat 1 | tee "$d/quick.md"
        return 0
    fi
    # The k-d tree against the scans on standard normal data: where they cross, by rows.
    "$PY" "$root/perf/linkage_choice.py" --kinds normal --sizes 500,1000,2000,4000,8192,20000 --dims 3,5,7,8,9,10,12 \
        --methods ward,centroid --repeat 3 --matrix-max 2000 --no-fastcluster | tee "$d/normal.md"
    # Every kind against fastcluster.
    "$PY" "$root/perf/linkage_choice.py" --sizes 1000,4000 --dims 5,8,12,16 | tee "$d/kinds.md"
}

# The rows of lightcuts_study.py CSVs at one threshold, in the columns of the report's scene table.
lc_table() { # THRESHOLD CSV...
    "$PY" - "$@" <<'EOF'
import csv, sys
threshold, rows = float(sys.argv[1]), []
for path in sys.argv[2:]:
    rows += [r for r in csv.DictReader(open(path)) if abs(float(r["threshold"]) - threshold) < 1e-6]
six = {(r["scene"], r["lights"]): float(r["avg_cut_size"]) for r in rows if r["tree"] == "divisive6d"}
print("\n| scene | lights | tree | tree build (s) | avg cut | cut / 6D | render (s) | error mean | error p99 | cuts at 1000 |")
print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")
for r in rows:
    cut, base = float(r["avg_cut_size"]), six.get((r["scene"], r["lights"]))
    print("| %s | %s | %s | %.3f | %.1f | %s | %.2f | %.2f%% | %.1f%% | %s |" % (
        r["scene"].split("/")[-1], r["lights"], r["tree"], float(r["tree_build_seconds"]), cut,
        "%.2f" % (cut / base) if base else "-", float(r["render_seconds"]), 100 * float(r["relative_error_mean"]),
        100 * float(r["relative_error_p99"]), r["cuts_at_max"]))
EOF
}

g_lightcuts() {
    section "lightcuts: light trees for Lightcuts" lightcuts
    local d=$out/lightcuts study=$root/perf/lightcuts_study.py
    local common=(--width 160 --height 120 --threads 2)
    local scenes=(default) seeds=(1 2 3) thresholds=0.005,0.01,0.02,0.04,0.08 count=20000 ref=256
    if ((quick)); then
        common=(--width 80 --height 60 --threads 2) seeds=(1) thresholds=0.01,0.02,0.04 count=2000 ref=32
    elif have_scenes; then
        scenes+=("$pk3:maps/oa_thor.bsp" "$pk3:maps/am_underworks2.bsp")
    else
        scenes_missing "the levels' light-tree rows are skipped, the default room runs alone"
    fi
    local scene name seed
    for scene in "${scenes[@]}"; do
        name=$(basename "${scene##*:maps/}" .bsp)
        for seed in "${seeds[@]}"; do
            show "$PY" "$study" threshold "$scene" --agglo "$agglo" --thresholds "$thresholds" \
                --csv "$d/threshold_${name}_seed$seed.csv" -- "${common[@]}" --lights "$count" --reference-pixels "$ref" --seed "$seed" 2>>"$d/runs.log"
        done
        echo
        echo "Equal error, $name, seeds ${seeds[*]} averaged:"
        "$PY" "$study" equal-error "$d/threshold_${name}"_seed*.csv | tee "$d/equal_error_$name.md"
        if ((${#seeds[@]} > 1)); then
            echo
            echo "Equal error, $name, seed 1 alone:"
            "$PY" "$study" equal-error "$d/threshold_${name}_seed1.csv" | tee "$d/equal_error_${name}_seed1.md"
        fi
    done
    # The scene table at 2%: the seed-1 sweeps' 2% rows.
    lc_table 0.02 "$d"/threshold_*_seed1.csv | tee "$d/trees.md"
    if have_matplotlib; then
        local plotted=default
        ((${#scenes[@]} > 1)) && plotted=oa_thor
        "$PY" "$study" plot "$d/threshold_${plotted}_seed1.csv" --out "$d/threshold_$plotted.png"
    fi
    if ((quick)); then return 0; fi
    echo
    echo "Light-tree build time alone, medians of 3 (each over divisive 6D's at the same threads):"
    "$PY" "$study" build "${scenes[@]}" --agglo "$agglo" --csv "$d/build.csv" --counts 20000,200000 --threads 1,2 \
        --repeat 3 2>>"$d/runs.log" | tee "$d/build.md"
    show "$PY" "$study" trees default --agglo "$agglo" --csv "$d/trees_200k.csv" -- "${common[@]}" --lights 200000 \
        --reference-pixels 64 2>>"$d/runs.log"
    lc_table 0.02 "$d/trees_200k.csv" | tee -a "$d/trees.md"
    show "$PY" "$study" lights default --agglo "$agglo" --csv "$d/lights.csv" -- "${common[@]}" --reference-pixels 32 \
        2>>"$d/runs.log"
    lc_table 0.02 "$d/lights.csv" | tee "$d/lights.md"
    have_matplotlib && "$PY" "$study" plot "$d/lights.csv" --out "$d/lights.png"
    echo
    echo "The scene constant c (default room, 20,000 lights, agglomerative, 256 reference pixels):"
    local c
    : >"$d/c.jsonl"
    for c in 0.25 0.5 1 2 4; do
        "$agglo" lightcuts default --c "$c" "${common[@]}" --reference-pixels 256 --json >>"$d/c.jsonl"
    done
    "$PY" - "$d/c.jsonl" <<'EOF'
import json, sys
print("\n| c | avg cut | error mean | tree build (s) |\n|---:|---:|---:|---:|")
for line in open(sys.argv[1]):
    r = json.loads(line)
    print("| %g | %.1f | %.2f%% | %.3f |" % (r["c"], r["avg_cut_size"], 100 * r["relative_error_mean"], r["tree_build_seconds"]))
EOF
    echo
    echo "Tree builds alone (--width 16 --height 12 --reference-pixels 0), three rounds:"
    local tiny=(--width 16 --height 12 --reference-pixels 0 --json)
    : >"$d/build_times.jsonl"
    for _ in 1 2 3; do
        for scene in "${scenes[@]}"; do
            {
                "$agglo" lightcuts "$scene" --tree agglomerative --builder local --threads 1 "${tiny[@]}"
                "$agglo" lightcuts "$scene" --tree agglomerative --builder parallel --threads 2 "${tiny[@]}"
                "$agglo" lightcuts "$scene" --tree divisive3d "${tiny[@]}"
                "$agglo" lightcuts "$scene" --tree divisive6d "${tiny[@]}"
            } >>"$d/build_times.jsonl"
        done
    done
    "$PY" - "$d/build_times.jsonl" <<'EOF'
import json, statistics, sys
times = {}
for line in open(sys.argv[1]):
    r = json.loads(line)
    tree = r["tree"] + (", %s, %d threads" % (r["builder"], r["threads"]) if r["tree"] == "agglomerative" else "")
    times.setdefault((r["scene"].split("/")[-1], tree), []).append(r["tree_build_seconds"])
print("\n| scene | tree | median s (min-max) |\n|---|---|---|")
for (scene, tree), t in times.items():
    print("| %s | %s | %.3f (%.3f-%.3f) |" % (scene, tree, statistics.median(t), min(t), max(t)))
EOF
}

: >"$out/failed"
for g in "${expanded[@]}"; do
    start=$SECONDS
    # In the background, so that set -e still holds inside the group (a subshell whose status is
    # tested would ignore it); a group that fails is reported, and the next one runs.
    ("g_${g//-/_}") 3>&1 2>&1 &
    status=0
    wait $! || status=$?
    ((status == 0)) || { note "$g FAILED (exit code $status)"; echo "$g" >>"$out/failed"; }
    printf '\n(%s: %d s)\n' "$g" $((SECONDS - start))
done | tee -a "$out/report.md"
echo
echo "Raw output: $out; the tables above: $out/report.md"
if [[ -s $out/failed ]]; then
    echo "perf/report.sh: failed: $(tr '\n' ' ' <"$out/failed")" >&2
    exit 1
fi
