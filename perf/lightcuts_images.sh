#!/bin/sh
# The Lightcuts images of perf/images/: for two scenes, the Lightcuts image from the
# agglomerative light tree next to the reference that sums every light at every pixel (so the
# images stay small: 128 x 96, 5000 lights; the reference costs pixels x lights shadow rays).
# Both use the Lightcuts image's exposure. Needs `agglo scenes fetch` once for the level.
# Usage: perf/lightcuts_images.sh [build-dir] [output-dir]   (defaults: build, perf/images)
set -eu
build=${1:-build}
out=${2:-$(dirname "$0")/images}
cache=${SCENES_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/agglo/scenes}
pk3="$cache/openarena/pak6-patch088.pk3"
mkdir -p "$out"
pair() { # NAME SCENE
    "$build/apps/agglo" lightcuts "$2" --lights 5000 --direct 512 --width 128 --height 96 --threads 2 \
        --reference-pixels 0 --out "$out/lightcuts_$1.png" --reference-out "$out/lightcuts_$1_reference.png" --json
}
pair default default
pair oa_thor "$pk3:maps/oa_thor.bsp"
