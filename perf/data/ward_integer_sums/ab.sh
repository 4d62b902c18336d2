#!/bin/bash
# Usage: perf/data/ward_integer_sums/ab.sh BEFORE AFTER [ROUNDS]: ab_bench.cpp against each
# commit's engine/include and build/engine/libagglo.a (only precompiled builders, unused here),
# run alternately; prints every round and the per-column minimum over rounds.
set -euo pipefail
before=$1 after=$2 rounds=${3:-6}
here=$(cd "$(dirname "$0")" && pwd) root=$(git -C "$here" rev-parse --show-toplevel)
work=$(mktemp -d)
"$root/perf/ab_compile.sh" "$here/ab_bench.cpp" "$work" "$before" "$after"
for ((i = 0; i < rounds; ++i)); do
    for rev in "$before" "$after"; do echo "$rev $("$work/$rev/bench")"; done
done | tee "$work/rounds.txt"
echo "minimum over $rounds rounds:"
awk '{for (j = 2; j < NF; j += 2) { k = $1 " " $j; if (!(k in m) || $(j+1) < m[k]) m[k] = $(j+1) } }
     END { for (k in m) print k, m[k] }' "$work/rounds.txt" | sort
rm -rf "$work"
