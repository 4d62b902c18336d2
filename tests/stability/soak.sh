#!/usr/bin/env bash
# The long randomized stability run, and the 10^7-element run. Builds agglo_soak,
# agglo_stability_table and the agglo app in build-stab/ (Release, -Werror), then
#   1. agglo_soak --cases CASES --seed SEED: every builder on CASES seeded cases (tie-heavy
#      ones included), 0 wrong trees / hangs / crashes required; a failing case prints its
#      seed, replay it with build-stab/tests/stability/agglo_soak --replay CASE_SEED;
#   2. agglo build random:10000000 with the locally-ordered and the parallel builder, under
#      /usr/bin/time -v (wall time, peak memory).
# Usage: bash tests/stability/soak.sh [CASES] [SEED]     (default 100000 cases, seed 20261214)
set -euo pipefail
cd "$(dirname "$0")/../.."
cases=${1:-100000}
seed=${2:-20261214}
cmake -S . -B build-stab -G Ninja -DCMAKE_BUILD_TYPE=Release -DAGGLO_WERROR=ON -DAGGLO_BUILD_PERF=OFF \
  -DAGGLO_STABILITY_PROGRAMS=ON >/dev/null
cmake --build build-stab -j2 --target agglo_soak agglo
echo "+ agglo_soak --cases $cases --seed $seed"
/usr/bin/time -f "soak: %e s wall, %M KiB peak" build-stab/tests/stability/agglo_soak --cases "$cases" --seed "$seed"
if [ "${AGGLO_SOAK_SKIP_LARGE:-0}" != 1 ]; then
  for builder in local parallel; do
    echo "+ agglo build random:10000000 --builder $builder --json"
    /usr/bin/time -f "10^7 $builder: %e s wall, %M KiB peak" build-stab/apps/agglo build random:10000000 \
      --builder $builder --threads 2 --json
  done
fi
