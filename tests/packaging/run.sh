#!/usr/bin/env bash
# The packages a user installs, checked as a user installs them (README, "Install"):
#   1. the engine alone: a fresh configure with -DAGGLO_ENGINE_ONLY=ON must look up no package
#      but oneTBB and GLM; the engine builds, installs into a prefix, and examples/ builds
#      against that install and passes its ctest;
#   2. the Python package: `pip install --no-build-isolation .` into a fresh venv made with
#      `python3 -m venv --system-site-packages` (Debian's NumPy, SciPy and pytest serve it), then
#      the Python tests against the installed package, and agglo.__version__ equal to
#      `agglo --version`; `pip wheel` gives a wheel holding the module;
#   3. the agglo program of the main build (AGGLO_BINARY) installs with `cmake --install`.
# pip builds in the engine-only folder of step 1 (AGGLO_CMAKE_BUILD_DIR, setup.py), so the
# engine compiles once for both; the module is configured on top of it.
#
# Usage: bash tests/packaging/run.sh [AGGLO_BINARY]   (AGGLO_BINARY: an `agglo` program whose
# --version to compare, default build/apps/agglo when it exists). Work goes to build-packaging/.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
work=$root/build-packaging
agglo_binary=${1:-$root/build/apps/agglo}
python=${AGGLO_PACKAGING_PYTHON:-/usr/bin/python3}
rm -rf "$work"
mkdir -p "$work"
step() { printf '\n== packaging: %s\n' "$*"; }

step "engine-only configure (oneTBB and GLM alone)"
build=$work/engine
cmake -S . -B "$build" -G Ninja -DAGGLO_ENGINE_ONLY=ON -DAGGLO_WERROR=ON
# Every find_package that ran leaves <Package>_DIR in the cache: only these may be there.
found=$(sed -n 's/^\([A-Za-z0-9_]*\)_DIR:PATH=.*/\1/p' "$build/CMakeCache.txt" | sort -u | tr '\n' ' ')
for package in $found; do
  case $package in
    TBB | glm) ;;
    *) echo "packaging: the engine-only configure looked up $package (found: $found)" >&2; exit 1 ;;
  esac
done
echo "packages looked up: $found"

step "engine-only build and install"
cmake --build "$build" -j"$(nproc)"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix"
for f in include/agglo/config.hpp lib/cmake/agglo/aggloConfigVersion.cmake share/doc/agglo/LICENSE; do
  [[ -f $prefix/$f ]] || { echo "packaging: $prefix/$f was not installed" >&2; exit 1; }
done
grep -q '#define AGGLO_HAS_FLANN 0' "$prefix/include/agglo/config.hpp" ||
  { echo "packaging: the engine-only install says it holds FLANN" >&2; exit 1; }
[[ ! -e $prefix/include/agglo/scene_files/bsp.hpp ]] ||
  { echo "packaging: the engine-only install has the scene-file headers" >&2; exit 1; }

for project in tests/consumer/project examples; do
  step "$project against the engine-only install"
  cmake -DAGGLO_PREFIX="$prefix" -DAGGLO_BUILD_DIR="$build" -DAGGLO_OUTSIDE_SOURCE="$root/$project" \
    -DAGGLO_OUTSIDE_WORK="$work/$(basename "$project")" -DAGGLO_GENERATOR=Ninja -P tests/consumer/outside_project.cmake
done

if [[ -x $agglo_binary ]]; then
  step "the agglo program installs with cmake --install"
  cmake --install "$(dirname "$(dirname "$agglo_binary")")" --component apps --prefix "$work/apps-prefix"
  "$work/apps-prefix/bin/agglo" --version
fi

step "pip install into a fresh venv"
venv=$work/venv
"$python" -m venv --system-site-packages "$venv"
AGGLO_CMAKE_BUILD_DIR=$build "$venv/bin/pip" install --no-build-isolation -q .
version=$(cd "$work" && "$venv/bin/python" -c "import agglo, sys; assert agglo.__file__.startswith(sys.prefix), agglo.__file__; print(agglo.__version__)")
echo "agglo.__version__: $version"
if [[ -x $agglo_binary ]]; then
  cli_version=$("$agglo_binary" --version)
  [[ $cli_version == "agglo $version" ]] ||
    { echo "packaging: agglo --version says '$cli_version', agglo.__version__ '$version'" >&2; exit 1; }
  echo "agglo --version: $cli_version"
fi

step "Python tests against the installed package"
# From outside the source tree, so that `import agglo` can only find the installed package.
(cd "$work" && "$venv/bin/python" -m pytest -q -p no:cacheprovider "$root/tests/python")

step "pip wheel"
AGGLO_CMAKE_BUILD_DIR=$build "$venv/bin/pip" wheel --no-build-isolation --no-deps -q -w "$work/dist" .
wheel=$(ls "$work"/dist/agglo-"$version"-*.whl)
"$venv/bin/python" -c "import sys, zipfile; names = zipfile.ZipFile(sys.argv[1]).namelist(); assert any(n.startswith('agglo/_core') for n in names), names; print(sys.argv[1], len(names), 'files')" "$wheel"
echo "packaging: passed"
