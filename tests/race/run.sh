#!/usr/bin/env bash
# ThreadSanitizer race check of the parallel builder (see tests/race/README.md).
#
# 1. Compiles tests/race/planted_race.cpp and tests/race/race_check.cpp with
#    -fsanitize=thread -DAGGLO_PARALLEL_STD_THREADS (the std::thread backend of
#    engine/include/agglo/core/parallel.hpp, which TSan sees completely; no TBB is linked).
# 2. Runs every variant of the planted race and FAILS unless TSan reported a data race in each:
#    proof that this build of TSan catches races through our parallel patterns.
# 3. Runs race_check and FAILS if TSan reports anything or a parallel tree differs from the
#    sequential LocallyOrderedBuilder tree / across thread counts.
#
# Usage: bash tests/race/run.sh [--quick]     (from any directory; --quick: inputs <= 2000 only)
# Environment: AGGLO_RACE_CXX=compiler to force one; TSAN_OPTIONS is honoured (ours come last).
# Outputs and logs go to build-race/ in the repository root (git-ignored by /build*/).
#
# Compiler: clang++ is preferred (the builder Configs live at namespace scope so clang 14 accepts
# their `= {}` default arguments); the script probes it and falls back to g++ (GCC 12's libtsan
# works the same way) if it cannot compile the engine headers.
#
# ASLR: some kernels give TSan mappings it does not expect ("FATAL: ThreadSanitizer: unexpected
# memory mapping"); when a binary dies with that message it is rerun under
# `setarch "$(uname -m)" -R` (ASLR off for that process only), and the script says so.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
out=$root/build-race
mkdir -p "$out"
quick=()
if [[ ${1:-} == --quick ]]; then quick=(--quick); fi

flags=(-std=c++20 -fsanitize=thread -DAGGLO_PARALLEL_STD_THREADS -ffp-contract=off -O1 -g
       -Wall -Wextra -I"$root/engine/include")

# --- compiler -----------------------------------------------------------------------------
pick_compiler() {
    if [[ -n ${AGGLO_RACE_CXX:-} ]]; then echo "$AGGLO_RACE_CXX"; return; fi
    if command -v clang++ >/dev/null 2>&1; then
        if printf '#include <agglo/agglomerative/parallel_locally_ordered.hpp>\n#include <agglo/agglomerative/locally_ordered.hpp>\n' |
            clang++ "${flags[@]}" -fsyntax-only -x c++ - >"$out/clang_probe.log" 2>&1; then
            echo clang++; return
        fi
        echo "race check: clang++ cannot compile the engine headers (see $out/clang_probe.log); using g++" >&2
    fi
    if command -v g++ >/dev/null 2>&1; then echo g++; return; fi
    echo "race check: FAIL: neither a usable clang++ nor g++ found" >&2
    exit 1
}
cxx=$(pick_compiler)
echo "race check: compiling with $cxx ${flags[*]}"
"$cxx" "${flags[@]}" tests/race/planted_race.cpp -o "$out/planted_race" &
planted_pid=$!
"$cxx" "${flags[@]}" tests/race/race_check.cpp engine/src/core/cluster_tree.cpp engine/src/core/condensed_matrix.cpp \
    engine/src/core/memory.cpp engine/src/optimize/reinsertion.cpp engine/src/optimize/treelet.cpp -o "$out/race_check"
wait "$planted_pid"

# --- running under TSan -------------------------------------------------------------------
tsan_options="${TSAN_OPTIONS:-} halt_on_error=1 exitcode=66"
runner=()
# run_tsan LOG BINARY ARGS...: runs under TSan, output to LOG (and stdout for race_check);
# sets $rc. Reruns once with ASLR off if TSan cannot handle the memory layout.
run_tsan() {
    local log=$1
    shift
    set +e
    TSAN_OPTIONS=$tsan_options "${runner[@]}" "$@" >"$log" 2>&1
    rc=$?
    set -e
    if ((${#runner[@]} == 0)) && grep -q "ThreadSanitizer: unexpected memory mapping" "$log"; then
        echo "race check: TSan cannot run with this kernel's ASLR layout; rerunning under setarch $(uname -m) -R"
        runner=(setarch "$(uname -m)" -R)
        run_tsan "$log" "$@"
    fi
}

# --- 1. the planted races must be caught ----------------------------------------------------
for variant in counter slot publish; do
    log=$out/planted_race.$variant.log
    run_tsan "$log" "$out/planted_race" "$variant"
    if [[ $rc -ne 66 ]] || ! grep -q "WARNING: ThreadSanitizer: data race" "$log"; then
        tail -n 30 "$log" >&2
        echo "race check: FAIL: planted race '$variant' was NOT reported by ThreadSanitizer (exit $rc); the check proves nothing" >&2
        exit 1
    fi
    echo "race check: planted race '$variant' caught (exit $rc, $(grep -m1 -A2 'WARNING: ThreadSanitizer: data race' "$log" | tail -n1 | sed 's/^ *//'))"
done

# --- 2. the parallel builder must be clean --------------------------------------------------
log=$out/race_check.log
run_tsan "$log" "$out/race_check" "${quick[@]}"
cat "$log"
if [[ $rc -ne 0 ]] || grep -q "ThreadSanitizer" "$log"; then
    echo "race check: FAIL: race_check exited $rc$(grep -q 'ThreadSanitizer' "$log" && echo ', ThreadSanitizer reported a problem (see above)')" >&2
    exit 1
fi
runs=$(sed -n 's/^race_check: runs=//p' "$log")
echo "race check: planted race caught (3 variants); parallel builder clean ($runs runs)"
