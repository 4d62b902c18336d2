#!/bin/bash
# Usage: perf/ab_compile.sh SOURCE OUT REV...: compiles the header-only benchmark SOURCE once per
# commit REV against that commit's engine/include, to OUT/REV/bench, for the A/B scripts under
# perf/data/ that run the builds alternately (same flags as the engine: -O3, no FMA contraction).
set -euo pipefail
source=$1 out=$2
shift 2
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
for rev in "$@"; do
    mkdir -p "$out/$rev" && git -C "$root" archive "$rev" engine/include | tar -x -C "$out/$rev"
    g++ -std=c++20 -O3 -DNDEBUG -ffp-contract=off -I "$out/$rev/engine/include" "$source" -o "$out/$rev/bench" -ltbb
done
