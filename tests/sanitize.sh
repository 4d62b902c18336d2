#!/usr/bin/env bash
# Builds the library and its unit tests with AddressSanitizer and UndefinedBehaviorSanitizer in
# build-asan/ and runs them; any report fails the run (-fno-sanitize-recover=all). The 10^5 and
# 10^6-element cases and the golden hashes are left out, and the seeded small-case loops run a
# quarter of their cases (AGGLO_TEST_QUICK): the same code paths run, 10-20x slower here.
#
# Compiler and flags: clang++ at -O1 with line tables only. The sanitizers need no more for
# exact reports (file:line stacks), and the template-heavy test files compile about 3x faster
# than with g++ -O2 -g (the whole build: about 9 minutes instead of 26 on 2 cores), which keeps
# CI under 30 minutes. It is also a second compiler over the whole code with -Werror, as the
# race check (tests/race/run.sh) and the fuzz targets are. AGGLO_ASAN_CXX=g++ uses GCC instead.
# Usage: [AGGLO_TEST_QUICK=0] bash tests/sanitize.sh [ctest -R regex]
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup
cxx=${AGGLO_ASAN_CXX:-clang++}
case $cxx in clang++*) cc=${cxx/clang++/clang} ;; g++*) cc=${cxx/g++/gcc} ;; *) cc=cc ;; esac
flags="-O1 -gline-tables-only -DNDEBUG"
[[ $cxx == clang++* ]] || flags="-O1 -g1 -DNDEBUG"
cmake -S . -B build-asan -G Ninja -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" \
  -DAGGLO_SANITIZE=address,undefined -DAGGLO_BUILD_PERF=OFF -DAGGLO_BUILD_PYTHON=OFF -DAGGLO_WERROR=ON -DAGGLO_GOLDEN_TESTS=OFF
# What the other CI steps cover is not built again here: the fuzz regression replays (the
# libFuzzer targets run them under ASan and UBSan first thing, tests/fuzz/run.sh) and the
# stability table tool (no test runs it).
cmake --build build-asan -j"$(nproc)" --target agglo_tests agglo_scalar_lanes_tests agglo agglo_soak
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# A quarter of the seeded small cases (tests/builders.hpp, quick_run): every builder, policy and
# set kind still runs. AGGLO_TEST_QUICK=0 bash tests/sanitize.sh runs them all.
export AGGLO_TEST_QUICK=${AGGLO_TEST_QUICK:-1}
# The golden hashes are left out too: they check the output's bits, which the README's test step
# does; here they would re-run every builder on the 53k-triangle default scene (4 of the step's
# 8 minutes of test time) for no memory or UB check the other cases lack; AGGLO_GOLDEN_TESTS=OFF
# leaves their source out of the build as well.
# The outside projects (label consumer: the consumer project, examples/) are left out: they link
# the installed library without the sanitizers' runtime, as a user's project would.
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" ${1:+-R "$1"} -LE consumer -E "10\^[56]|fuzz\.regressions|^golden:"
