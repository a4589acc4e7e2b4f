#!/usr/bin/env bash
# Long libFuzzer runs (not part of ./test.sh, which replays the corpora only).
#   scripts/fuzz.sh [SECONDS]   (default 600 per target)
# New inputs go to /tmp/volio-fuzz-new/TARGET; copy the interesting ones into
# tests/fuzz/corpus* by hand.
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-600}
./scripts/install-deps.sh
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DVOLIO_BUILD_FUZZ=ON -DVOLIO_BUILD_TESTS=OFF -DVOLIO_BUILD_BENCH=OFF >/dev/null
targets=$(sed -n 's/^foreach(target \(.*\))$/\1/p' tests/fuzz/CMakeLists.txt)
cmake --build build-fuzz --target $targets
for t in $targets; do
  corpus=tests/fuzz/corpus
  [ "$t" = fuzz_codecs ] && corpus=tests/fuzz/corpus_codecs
  [ "$t" = fuzz_dicom ] && corpus=tests/fuzz/corpus/dicom
  mkdir -p "/tmp/volio-fuzz-new/$t"
  "build-fuzz/tests/fuzz/$t" -max_total_time="$T" "/tmp/volio-fuzz-new/$t" "$corpus" samples
done
