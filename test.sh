#!/usr/bin/env bash
# Installs what is missing, builds volio with its tests, and runs the whole
# suite twice: a Release build, then (after a replay of the fuzz corpus through
# the libFuzzer build) the same suite under ASan+UBSan.
set -euo pipefail
cd "$(dirname "$0")"
JOBS=$(nproc)

./scripts/install-deps.sh

echo "== Release build and tests"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$JOBS"
(cd build && ctest --output-on-failure -j "$JOBS")

if [ -f tests/fuzz/CMakeLists.txt ]; then
  echo "== libFuzzer corpus replay"
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DVOLIO_BUILD_FUZZ=ON -DVOLIO_BUILD_TESTS=OFF -DVOLIO_BUILD_BENCH=OFF >/dev/null
  cmake --build build-fuzz -j "$JOBS" --target fuzz_readers fuzz_codecs
  build-fuzz/tests/fuzz/fuzz_readers -runs=0 tests/fuzz/corpus samples
  build-fuzz/tests/fuzz/fuzz_codecs -runs=0 tests/fuzz/corpus_codecs
fi

echo "== ASan+UBSan build and tests"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVOLIO_SANITIZE=ON \
      -DVOLIO_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j "$JOBS"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
   ctest --output-on-failure -j "$JOBS")
