#!/usr/bin/env bash
# Builds the libFuzzer targets with clang-14 (-fsanitize=fuzzer,address,undefined) into
# build-fuzz/ and runs each for SECONDS seconds (default 30), as many at once as there are
# cores. Every run starts by executing its seed corpus, which holds the regression inputs, so
# the replays run under the sanitizers here. Findings (crash-*, leak-*, timeout-*, oom-* files) land in build-fuzz/findings/<target>/; copy each into
# tests/fuzz/regressions/<target>/ once fixed, where ctest replays it (fuzz.regressions.*).
# Prints, per target, libFuzzer's final line (executions, exec/s, corpus) and the findings, and
# exits with 1 when a target found something new (CI runs every target briefly: .ci/run).
# AGGLO_FUZZ_SEED=N passes -seed=N to libFuzzer (default: libFuzzer picks one and prints it).
# Usage: bash tests/fuzz/run.sh [SECONDS] [TARGET...]     (targets: csv engine bsp scene_file)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-30}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(csv engine bsp scene_file)

mkdir -p build-fuzz
compile_flags="-std=c++20 -g -O1 -ffp-contract=off -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all \
  -DAGGLO_NO_PRECOMPILED -Wall -Wextra -Wpedantic -Werror -I$PWD/engine/include -I$PWD/tests"
link_flags="-fsanitize=fuzzer,address,undefined"
# Each target compiles the engine sources it needs with the same sanitizers; the builders are
# header code, instantiated by the harness itself (AGGLO_NO_PRECOMPILED: coverage must see them).
declare -A sources=([csv]="engine/src/io/csv_points.cpp engine/src/core/cluster_tree.cpp"
                    [engine]="engine/src/core/cluster_tree.cpp engine/src/dissimilarity/convex_hull.cpp"
                    [bsp]="$(echo engine/src/scene_files/*.cpp engine/src/scene/*.cpp)"
                    [scene_file]="$(echo engine/src/scene_files/*.cpp engine/src/scene/*.cpp)")
# The scene loaders link assimp and libzip (uninstrumented: assimp leaks on malformed ASCII STL,
# its own bug, suppressed below).
declare -A libraries=([csv]="-ltbb" [engine]="-ltbb" [bsp]="-lassimp -lzip -ltbb" [scene_file]="-lassimp -lzip -ltbb")
# Built by ninja from a generated build-fuzz/build.ninja: one object per source, shared between
# targets, compiled as many at once as there are cores, rebuilt when a header it includes
# changes (clang's depfiles).
{
  echo "rule cxx"
  echo "  command = clang++-14 $compile_flags -MD -MF \$out.d -c \$in -o \$out"
  echo "  depfile = \$out.d"
  echo "  deps = gcc"
  echo "  description = clang++-14 -fsanitize=fuzzer-no-link,address,undefined \$in"
  echo "rule link"
  echo "  command = clang++-14 $link_flags \$in \$libraries -o \$out"
  echo "  description = link \$out"
  declare -A seen=()
  for target in "${targets[@]}"; do
    objects=""
    for source in tests/fuzz/fuzz_$target.cpp ${sources[$target]}; do
      object=obj/${source%.cpp}.o
      objects+=" $object"
      if [ -z "${seen[$object]:-}" ]; then
        seen[$object]=1
        echo "build $object: cxx $PWD/$source"
      fi
    done
    echo "build fuzz_$target: link$objects"
    echo "  libraries = ${libraries[$target]}"
  done
} > build-fuzz/build.ninja
ninja -C build-fuzz $(printf 'fuzz_%s ' "${targets[@]}")

printf 'leak:libassimp.so\n' > build-fuzz/lsan.supp
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/build-fuzz/lsan.supp
# The targets run at once, as many as there are cores; each prints its summary when done.
fuzz_target() {
  local target=$1 corpus=build-fuzz/corpus/$1 findings=build-fuzz/findings/$1 known rc
  mkdir -p "$corpus" "$findings"
  # Seeds: the regression inputs (and the CLI test files for the CSV reader).
  cp -n tests/fuzz/regressions/$target/* "$corpus"/ 2>/dev/null || true
  [ "$target" = csv ] && cp -n tests/cli/data/*.csv "$corpus"/ 2>/dev/null || true
  known=$(ls "$findings" | wc -l)
  set +e
  build-fuzz/fuzz_$target "$corpus" ${AGGLO_FUZZ_SEED:+-seed=$AGGLO_FUZZ_SEED} -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -max_len=4096 -timeout=20 -artifact_prefix="$findings/" -print_final_stats=1 \
    >build-fuzz/fuzz_$target.log 2>&1
  rc=$?
  set -e
  {
    echo "+ fuzz_$target for ${seconds} s"
    grep -E "^INFO: Seed:|^#[0-9]+.*DONE|^stat::number_of_executed_units|^stat::average_exec_per_sec|^Done [0-9]+ runs" build-fuzz/fuzz_$target.log || true
    echo "fuzz_$target: exit code $rc, findings: $(ls "$findings" | wc -l) ($(ls "$findings" | tr '\n' ' '))"
    if [ $rc -ne 0 ] || [ "$(ls "$findings" | wc -l)" -ne "$known" ]; then
      tail -40 build-fuzz/fuzz_$target.log
      return 1
    fi
  } >build-fuzz/fuzz_$target.summary
}
pids=()
for target in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$(nproc)" ]; do sleep 1; done
  fuzz_target "$target" &
  pids+=($!)
done
for i in "${!targets[@]}"; do
  wait "${pids[$i]}" || failed=1
  cat build-fuzz/fuzz_${targets[$i]}.summary
done
exit ${failed:-0}
