#!/bin/sh
# The images of perf/images/: agglo render at 320x240, 4 eye rays per pixel, the
# default view (a level's player start; outside for an object), through the locally-ordered
# greedy BVH. Every BVH gives the same image; perf/RESULTS.md compares their cost.
# Needs `agglo scenes fetch` once for the real scenes.
# Usage: perf/render_images.sh [build-dir] [output-dir]   (defaults: build, perf/images)
set -eu
build=${1:-build}
out=${2:-$(dirname "$0")/images}
cache=${SCENES_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/agglo/scenes}
mesh="$cache/cgal/data/meshes"
pk3="$cache/openarena/pak6-patch088.pk3"
mkdir -p "$out"
render() { # NAME SCENE
    "$build/apps/agglo" render "$2" --builder local --width 320 --height 240 --spp 4 --threads 2 --out "$out/$1.png" --json
}
render default default
render bunny00 "$mesh/bunny00.off"
render armadillo "$mesh/armadillo.off"
render oa_thor "$pk3:maps/oa_thor.bsp"
render am_underworks2 "$pk3:maps/am_underworks2.bsp"
render czest2ctf "$pk3:maps/czest2ctf.bsp"
