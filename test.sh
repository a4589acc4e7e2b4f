#!/usr/bin/env bash
# Installs what is missing, builds volio with its tests, and runs the suite
# twice: the whole of it in a Release build (every fuzz target replays its
# seeds and reproducers there too, linked with a plain main()), then the
# library suites and the fuzz replays under ASan+UBSan at -O1. Last, the
# libFuzzer targets are built with clang and each fuzzes for a few seconds
# (scripts/fuzz.sh), so a target that stops building or crashes at once
# fails here. (The command-line tests run the same library code through
# the CLI, and the renderer's suites are numerics over volumes the tests make
# themselves: both are left out of the sanitizer pass to keep CI well inside
# its time; long libFuzzer runs are scripts/fuzz.sh.) Each tree is configured
# with every option it relies on (scripts/configure.sh), so whatever ./run.sh
# left in build/ does not change what is tested here; ctest fails when it finds
# no tests.
set -euo pipefail
cd "$(dirname "$0")"
JOBS=$(nproc)

./scripts/install-deps.sh test

echo "== Release build and tests"
./scripts/configure.sh test build
cmake --build build -j "$JOBS"
(cd build && ctest --output-on-failure --no-tests=error -j "$JOBS")

echo "== ASan+UBSan build and tests"
./scripts/configure.sh asan build-asan
cmake --build build-asan -j "$JOBS"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
   LSAN_OPTIONS="suppressions=$PWD/../tests/lsan.supp" \
   ctest --output-on-failure --no-tests=error -j "$JOBS")

echo "== libFuzzer targets: clang build, each target fuzzed for 5 s"
VOLIO_FUZZ_BUILD=build-fuzz VOLIO_FUZZ_WORK="$PWD/build-fuzz/smoke" ./scripts/fuzz.sh 5
