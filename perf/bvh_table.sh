#!/bin/sh
# The issue-5 BVH table: agglo_bench_bvh over the standard real scenes (CGAL meshes, OpenArena
# levels) and one 3.3-million-triangle scaling scene, with the machine and its load recorded.
# Needs `agglo scenes fetch` once (the cache) and a Release build of agglo_bench_bvh.
#
# Usage: perf/bvh_table.sh [build-dir] [output-dir]      (defaults: build-bvh, build-dir/bvh_table)
# Takes roughly 15-25 minutes on 2 shared cores, most of it heap and the parallel builders on
# subdivide:3:armadillo. Environment: REPS (default 5), BIG_REPS (default 3), SCENES_DIR.
set -eu
build=${1:-build-bvh}
out=${2:-$build/bvh_table}
reps=${REPS:-5}
big_reps=${BIG_REPS:-3}
cache=${SCENES_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/agglo/scenes}
bench="$build/perf/agglo_bench_bvh"
mesh="$cache/cgal/data/meshes"
pk3="$cache/openarena/pak6-patch088.pk3"
mkdir -p "$out"

set --
for m in bunny00 armadillo refined_elephant ChineseDragon-10kv diplodocus; do set -- "$@" "$mesh/$m.off"; done
for m in oa_thor am_underworks2 czest2ctf czest3ctf oa_minia pul1duel-oa; do set -- "$@" "$pk3:maps/$m.bsp"; done

echo "## agglo_bench_bvh run, $(date -u '+%Y-%m-%d %H:%M UTC')"
echo
echo "- nproc: $(nproc); $(lscpu | grep 'Model name' | sed 's/  */ /g'); memory: $(free -g | awk '/^Mem:/ {print $2}') GiB"
echo "- load before: $(uptime)"
echo "- git: $(git -C "$(dirname "$0")/.." describe --always --dirty 2>/dev/null || echo unknown)"
echo
echo '```sh'
echo "$bench --reps $reps --json $out/standard.json $*"
echo "$bench --reps $big_reps --json $out/big.json subdivide:3:$mesh/armadillo.off"
echo '```'
start=$(date +%s)
"$bench" --reps "$reps" --json "$out/standard.json" "$@" 2>"$out/standard.log"
echo
echo "- load between: $(uptime)"
# 3.3M triangles: fewer repetitions (one heap build is about 30 s).
"$bench" --reps "$big_reps" --json "$out/big.json" "subdivide:3:$mesh/armadillo.off" 2>"$out/big.log"
echo
echo "- load after: $(uptime)"
echo "- wall time: $(( $(date +%s) - start )) s; JSON lines in $out/standard.json and $out/big.json"
