#!/bin/bash
# Usage: perf/data/kd_hot_path/ab.sh BEFORE AFTER [ROUNDS] [SCENE...]: ab_bench.cpp compiled
# against each commit's engine/include, run alternately on the triangle boxes of the scenes
# (dump_boxes.cpp, built against build/engine, writes them once); prints every round, then per
# scene and builder the median and minimum over rounds and the tree hashes, which must match.
# Default scenes: default, bunny00, armadillo, oa_thor, am_underworks2 (needs 'agglo scenes fetch').
set -euo pipefail
before=$1 after=$2 rounds=${3:-6}
shift $(($# < 3 ? $# : 3))
here=$(cd "$(dirname "$0")" && pwd)
cache=${SCENES_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/agglo/scenes}
[ $# -gt 0 ] || set -- default "$cache/cgal/data/meshes/bunny00.off" "$cache/cgal/data/meshes/armadillo.off" \
    "$cache/openarena/pak6-patch088.pk3:maps/oa_thor.bsp" "$cache/openarena/pak6-patch088.pk3:maps/am_underworks2.bsp"
work=$(mktemp -d)
"$here/prepare.sh" "$work" "$before" "$after" "$@"
for ((i = 0; i < rounds; ++i)); do
    for rev in "$before" "$after"; do "$work/$rev/bench" "$work"/*.boxes | sed "s|^$work/|$rev |"; done
done | tee "$work/rounds.txt"
echo "per scene and builder over $rounds rounds: median, minimum, tree hash"
awk '{ for (j = 3; j < NF; j += 3) print $2, $j, $1, $(j+1), $(j+2) }' "$work/rounds.txt" | sort -k1,3 -k4g |
    awk '{ k = $1 " " $2 " " $3; if (k != key) { if (key != "") report(); key = k; n = 0 } v[++n] = $4; h = $5 }
         function report() { printf "%s median %.4f min %.4f hash %s\n", key, (n % 2 ? v[(n+1)/2] : (v[n/2] + v[n/2+1]) / 2), v[1], h }
         END { report() }'
rm -rf "$work"
