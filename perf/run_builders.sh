#!/bin/sh
# Runs the full builder benchmark (about 5 minutes on 2 shared cores) and summarises it.
# Usage: perf/run_builders.sh [build-dir] [output.json]
set -eu
build=${1:-build-perf}
out=${2:-$build/bench_builders.json}
echo "== machine"; nproc; lscpu | grep 'Model name'; free -g | head -2
echo "== load before"; uptime
"$build/perf/agglo_bench_builders" --benchmark_enable_random_interleaving=true \
    --benchmark_format=json --benchmark_out="$out" --benchmark_out_format=json >/dev/null
echo "== load after"; uptime
python3 "$(dirname "$0")/fit_exponent.py" "$out"
