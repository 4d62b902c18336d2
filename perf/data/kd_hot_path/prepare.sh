#!/bin/bash
# Usage: perf/data/kd_hot_path/prepare.sh WORK BEFORE AFTER SPEC...: what the A/B scripts share.
# Writes the triangle boxes of each scene SPEC to WORK/*.boxes (dump_boxes.cpp, built against
# build/engine) and compiles ab_bench.cpp against each commit's engine/include to WORK/REV/bench.
set -euo pipefail
work=$1 before=$2 after=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd) root=$(git -C "$here" rev-parse --show-toplevel)
g++ -std=c++20 -O2 -I "$root/engine/include" "$here/dump_boxes.cpp" -o "$work/dump" \
    "$root/build/engine/libagglo_scene_files.a" "$root/build/engine/libagglo.a" -lassimp -lzip -ltbb -llz4
"$work/dump" "$work" "$@" >/dev/null
"$root/perf/ab_compile.sh" "$here/ab_bench.cpp" "$work" "$before" "$after"
