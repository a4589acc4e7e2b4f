#!/usr/bin/env bash
# Configures a build tree the way one of the README's jobs needs it, stating
# every cache option that job relies on: CMake keeps cached values across
# reconfigures, so a tree first configured by another job (run.sh turns the
# tests off) must not decide what this one builds.
#   scripts/configure.sh run  DIR   the CLI and its plugins (./run.sh)
#   scripts/configure.sh test DIR   everything with every test suite (./test.sh)
#   scripts/configure.sh asan DIR   the library suites under ASan+UBSan (./test.sh)
#   scripts/configure.sh fuzz DIR   the libFuzzer targets, clang (scripts/fuzz.sh, ./test.sh)
# Extra arguments go to cmake (tests/setup/reconfigure.sh passes none).
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 run|test|asan|fuzz BUILD_DIR [CMAKE_ARGS...]" >&2; exit 2; }
job=$1 dir=$2
shift 2
src=$(cd "$(dirname "$0")/.." && pwd)
case "$job" in
  run)  opts=(-DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O3 -DNDEBUG"
              -DVOLIO_SANITIZE=OFF -DVOLIO_BUILD_TESTS=OFF -DVOLIO_BUILD_BENCH=OFF
              -DVOLIO_BUILD_FUZZ=OFF) ;;
  test) opts=(-DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O3 -DNDEBUG"
              -DVOLIO_SANITIZE=OFF -DVOLIO_BUILD_TESTS=ON -DVOLIO_BUILD_BENCH=ON
              -DVOLIO_BUILD_FUZZ=OFF -DVOLIO_BUILD_RENDER_TESTS=ON -DVOLIO_BUILD_CLI_TESTS=ON) ;;
  # -O1: the sanitizers' cost dominates; the renderer's and the CLI's suites are
  # left out of this pass (test.sh says why).
  asan) opts=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG"
              -DVOLIO_SANITIZE=ON -DVOLIO_BUILD_TESTS=ON -DVOLIO_BUILD_BENCH=OFF
              -DVOLIO_BUILD_FUZZ=OFF -DVOLIO_BUILD_RENDER_TESTS=OFF -DVOLIO_BUILD_CLI_TESTS=OFF) ;;
  # clang, as libFuzzer needs; -O1 as ASan advises; line tables are enough for
  # a symbolised crash and cost a fraction of full debug information to build.
  # Asserts stay on: a failed assert is a finding.
  fuzz) opts=(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
              -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only"
              -DVOLIO_SANITIZE=OFF -DVOLIO_BUILD_TESTS=OFF -DVOLIO_BUILD_BENCH=OFF
              -DVOLIO_BUILD_FUZZ=ON -DVOLIO_BUILD_RENDER_TESTS=OFF -DVOLIO_BUILD_CLI_TESTS=OFF) ;;
  *) echo "$0: unknown job '$job' (run, test, asan or fuzz)" >&2; exit 2 ;;
esac
cmake -S "$src" -B "$dir" -G Ninja "${opts[@]}" "$@" >/dev/null
