#!/usr/bin/env bash
# Builds the library and its unit tests with AddressSanitizer and UndefinedBehaviorSanitizer in
# build-asan/ and runs them; any report fails the run (-fno-sanitize-recover=all). The 10^5 and
# 10^6-element cases are left out: the same code paths run in the smaller cases, 20x slower here.
# Usage: bash tests/sanitize.sh [ctest -R regex]
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAGGLO_SANITIZE=address,undefined \
  -DAGGLO_BUILD_PERF=OFF -DAGGLO_WERROR=ON
cmake --build build-asan -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" ${1:+-R "$1"} -E "consumer_project|10\^[56]"
