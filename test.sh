#!/usr/bin/env bash
# Installs what is missing, builds volio with its tests, and runs the suite
# twice: the whole of it in a Release build (the fuzz targets replay their
# corpora there too), then the library suites and the fuzz replays under
# ASan+UBSan at -O1. (The command-line tests run the same library code through
# the CLI, and the renderer's suites are numerics over volumes the tests make
# themselves: both are left out of the sanitizer pass to keep CI well inside
# its time; long libFuzzer runs are scripts/fuzz.sh.)
set -euo pipefail
cd "$(dirname "$0")"
JOBS=$(nproc)

./scripts/install-deps.sh

echo "== Release build and tests"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$JOBS"
(cd build && ctest --output-on-failure -j "$JOBS")

echo "== ASan+UBSan build and tests"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
      -DVOLIO_SANITIZE=ON -DVOLIO_BUILD_BENCH=OFF -DVOLIO_BUILD_CLI_TESTS=OFF -DVOLIO_BUILD_RENDER_TESTS=OFF >/dev/null
cmake --build build-asan -j "$JOBS"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
   ctest --output-on-failure -j "$JOBS")
