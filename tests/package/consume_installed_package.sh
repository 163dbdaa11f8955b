#!/usr/bin/env bash
# Tests the package the way a user consumes it: installs this build tree
# into a fresh temporary prefix, configures examples/custom-controller (a
# project of its own, find_package(fivebar)) against that prefix only,
# builds it with warnings as errors, runs its GoogleTest and its program,
# which must write a complete run with report.html.
#   consume_installed_package.sh <build-dir> <source-dir>
set -euo pipefail
build=$1
source=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/fivebar-package.XXXXXX")
trap 'rm -rf "$work"' EXIT

cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
for f in lib/cmake/fivebar/fivebarConfig.cmake lib/cmake/fivebar/fivebarConfigVersion.cmake \
         include/fivebar/validation/runner.hpp include/fivebar/validation/testing/matchers.hpp bin/fivebar; do
  [ -e "$work/prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
# the MPI engine's header stays out: its library is not in the package
[ ! -e "$work/prefix/include/fivebar/validation/sweep_mpi.hpp" ] || { echo "installed: sweep_mpi.hpp, whose library is not"; exit 1; }
# nothing of the source or build tree may leak into the installed package
if grep -rl -e "$source" -e "$build" "$work/prefix/lib/cmake/fivebar"; then
  echo "the installed CMake package names the source or build tree"; exit 1
fi

cmake -S "$source/examples/custom-controller" -B "$work/example" -G Ninja \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="-Wall -Wextra -Wpedantic -Werror" >"$work/configure.log" \
  || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/example" -j 2
ctest --test-dir "$work/example" --output-on-failure
"$work/example/run_pid" "$work/run"
for f in summary.json dae.csv ode.csv report.html; do
  [ -s "$work/run/$f" ] || { echo "run_pid wrote no $f"; exit 1; }
done
grep -q '"name": "example_pid"' "$work/run/summary.json" || { echo "summary.json does not name the user's controller"; exit 1; }

# As a subproject (add_subdirectory) fivebar is a library only: its
# targets are there, its tests, benchmarks and tools are not (configure only).
mkdir -p "$work/sub"
cat >"$work/sub/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.25)
project(uses_fivebar_as_subproject LANGUAGES CXX)
add_subdirectory("$source" fivebar)
foreach(t fivebar::fivebar fivebar::model fivebar::dae fivebar::ode fivebar::controller fivebar::validation fivebar::report)
  if(NOT TARGET \${t})
    message(FATAL_ERROR "no target \${t}")
  endif()
endforeach()
CMAKE
cmake -S "$work/sub" -B "$work/sub/build" -G Ninja >"$work/sub.log" || { cat "$work/sub.log"; exit 1; }
targets=$(cmake --build "$work/sub/build" --target help)
for t in fivebar_tests fivebar_bench fivebar-work-precision fivebar-paper-page fivebar_scenario_fuzz; do
  if grep -q "^$t:" <<<"$targets"; then echo "as a subproject fivebar still builds $t"; exit 1; fi
done
echo "the installed package builds, tests and runs the example; as a subproject only the libraries build"
