#!/bin/bash
# Usage: perf/data/serial_allocs/cold.sh BEFORE AFTER [ROUNDS] [SPEC]: the parallel builder at 2
# and 1 threads, one build per process (what a program that builds once pays, page faults of
# fresh memory included), ab_bench.cpp compiled against each commit's engine/include, the two
# run alternately for ROUNDS rounds (default 7) on the triangle boxes of SPEC (default
# random:1000000:1, written once by dump_boxes.cpp); prints every run, then per commit and
# thread count the sorted times and their median. The tree hashes must match.
set -euo pipefail
before=$1 after=$2 rounds=${3:-7} spec=${4:-random:1000000:1}
here=$(cd "$(dirname "$0")" && pwd) root=$(git -C "$here" rev-parse --show-toplevel)
work=$(mktemp -d)
"$root/perf/data/kd_hot_path/prepare.sh" "$work" "$before" "$after" "$spec"
for ((i = 0; i < rounds; ++i)); do
    for rev in "$before" "$after"; do
        for t in 2 1; do echo "$rev T=$t $(T=$t ONLY=parallel$t REPS=1 "$work/$rev/bench" "$work"/*.boxes | sed "s|^$work/||")"; done
    done
done | tee "$work/rounds.txt"
for rev in "$before" "$after"; do
    for t in 2 1; do
        grep "^$rev T=$t " "$work/rounds.txt" | awk '{ print $5 }' | sort -g |
            awk -v k="$rev T=$t" '{ v[NR] = $1 } END { s = ""; for (i = 1; i <= NR; ++i) s = s " " v[i];
                printf "%s:%s median %s\n", k, s, (NR % 2 ? v[(NR+1)/2] : (v[NR/2] + v[NR/2+1]) / 2) }'
    done
done
rm -rf "$work"
