#!/usr/bin/env bash
# Installs what is missing, builds volio, and runs the main job on the bundled
# samples: `volio info` of each, then RVF <-> AVF and XVF conversions into out/.
set -euo pipefail
cd "$(dirname "$0")"

./scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DVOLIO_BUILD_TESTS=OFF -DVOLIO_BUILD_BENCH=OFF >/dev/null
cmake --build build --target volio-cli
VOLIO=build/converters/volio

mkdir -p out
for f in samples/*.rvf samples/*.avf; do
  echo "== $f"
  "$VOLIO" info "$f"
done

echo "== converting into out/"
for f in samples/*.rvf; do
  b=$(basename "$f" .rvf)
  "$VOLIO" convert "$f" "out/$b.avf"
  "$VOLIO" convert "out/$b.avf" "out/$b.roundtrip.rvf"
  if cmp -s "$f" "out/$b.roundtrip.rvf"; then
    echo "$f -> out/$b.avf -> out/$b.roundtrip.rvf: identical"
  else
    echo "$f -> out/$b.avf -> out/$b.roundtrip.rvf: DIFFERS" >&2; exit 1
  fi
done
for f in samples/*.avf; do
  b=$(basename "$f" .avf)
  # RVF holds one uint8 channel and one time step: map the rest explicitly.
  "$VOLIO" convert "$f" "out/$b.rvf" --frame 0 --channel 0 --type uint8
  echo "$f -> out/$b.rvf (frame 0, channel 0, uint8)"
done
for f in samples/*.rvf samples/*.avf; do
  b=$(basename "$f")
  # XVF (binary, the default flavour) holds everything the model has: the
  # voxels that come back are the sample's, byte for byte.
  "$VOLIO" convert "$f" "out/${b%.*}.xvf" --icon 32
  "$VOLIO" convert "$f" "out/${b%.*}.raw" --quiet
  "$VOLIO" convert "out/${b%.*}.xvf" "out/${b%.*}.from-xvf.raw" --quiet
  if cmp -s "out/${b%.*}.raw" "out/${b%.*}.from-xvf.raw"; then
    echo "$f -> out/${b%.*}.xvf: same voxels"
  else
    echo "$f -> out/${b%.*}.xvf: VOXELS DIFFER" >&2; exit 1
  fi
done
"$VOLIO" validate out/*.rvf out/*.avf out/*.xvf
