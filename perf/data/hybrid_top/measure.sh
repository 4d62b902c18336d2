#!/usr/bin/env bash
# The hybrid top's measurement of perf/RESULTS.md, section 0n: `agglo build --json` at 1 thread
# on the default scene and four cached real scenes, for the greedy tree and binned SAH (each
# also with 8 rounds of reinsertion after it), and the hybrid top over the greedy tree at each S:
# the default (full sweep, unit weights), with 8 rounds after it, the other two weights, and the
# binned top with each weight. One line per run on stdout: its arguments, a tab, the JSON.
#   bash perf/data/hybrid_top/measure.sh build/apps/agglo > OUT.jsonl
set -euo pipefail
AGGLO=${1:?usage: measure.sh AGGLO}
CACHE=${XDG_CACHE_HOME:-$HOME/.cache}/agglo/scenes
MESHES=$CACHE/cgal/data/meshes
PK3=$CACHE/openarena/pak6-patch088.pk3
SCENES=(default "$MESHES/armadillo.off" "$MESHES/bunny00.off" "$PK3:maps/oa_thor.bsp" "$PK3:maps/am_underworks2.bsp")
run() {
    printf '%s\t' "$*" | sed "s|$CACHE/|CACHE/|g"
    "$AGGLO" build "$@" --json
}
for scene in "${SCENES[@]}"; do
    run "$scene"
    run "$scene" --optimize 8
    run "$scene" --builder binned-sah
    run "$scene" --builder binned-sah --optimize 8
    for s in 8 32 128 512 2048; do
        run "$scene" --hybrid "$s"
        run "$scene" --hybrid "$s" --optimize 8
        for weight in cost elements; do run "$scene" --hybrid "$s" --hybrid-weight "$weight"; done
        run "$scene" --hybrid "$s" --hybrid-binned
        for weight in cost elements; do run "$scene" --hybrid "$s" --hybrid-binned --hybrid-weight "$weight"; done
    done
done
