#!/usr/bin/env bash
# The main job: installs what is missing, builds volio, and runs it on the
# bundled samples — converts a real MR series (DICOM, samples/SOURCES.md) to
# XVF, Nrrd and TIFF, inspects each sample, converts RVF <-> AVF and to XVF,
# checks that the voxels come back (`validate --against`), draws a contact sheet
# of thumbnails of every sample, and validates everything it wrote. It prints a
# short account; the details and the pictures are in out/.
set -euo pipefail
cd "$(dirname "$0")"

./scripts/install-deps.sh run
./scripts/configure.sh run build
cmake --build build --target volio-cli > out.build.log 2>&1 || { cat out.build.log >&2; exit 1; }
rm -f out.build.log
VOLIO=build/converters/volio

rm -rf out && mkdir -p out
samples=(samples/*.rvf samples/*.avf)
dicom=samples/dicom/mr_sag_t1
log=out/details.txt
: > "$log"

# The mission first: a scanner's series to the formats people convert it to,
# each checked voxel for voxel against the DICOM files it came from.
"$VOLIO" info "$dicom" > out/mr_sag_t1.info.txt
converted=()
for ext in xvf nrrd tiff; do
  "$VOLIO" convert "$dicom" "out/mr_sag_t1.$ext" 2>>"$log"
  "$VOLIO" validate --against "$dicom" "out/mr_sag_t1.$ext" >> "$log" 2>&1 \
    || { echo "out/mr_sag_t1.$ext is not a faithful conversion of $dicom (out/details.txt)" >&2; exit 1; }
  converted+=("out/mr_sag_t1.$ext")
done
echo "converted the MR series $dicom ($(ls "$dicom" | wc -l) DICOM files) to ${converted[*]}: every voxel equal"

"$VOLIO" info "${samples[@]}" > out/info.txt
"$VOLIO" info --json "${samples[@]}" > out/info.json
echo "read     ${#samples[@]} samples (headers only): out/info.txt, out/info.json"

rvf_ok=0
for f in samples/*.rvf; do
  b=$(basename "$f" .rvf)
  "$VOLIO" convert "$f" "out/$b.avf" 2>>"$log"
  "$VOLIO" convert "out/$b.avf" "out/$b.roundtrip.rvf" 2>>"$log"
  cmp -s "$f" "out/$b.roundtrip.rvf" || { echo "$f -> AVF -> RVF: the bytes differ" >&2; exit 1; }
  echo "$f -> out/$b.avf -> out/$b.roundtrip.rvf: identical" >> "$log"
  rvf_ok=$((rvf_ok + 1))
done
echo "wrote    $rvf_ok RVF -> AVF -> RVF round trips, byte-identical to the samples"

avf=0
for f in samples/*.avf; do
  b=$(basename "$f" .avf)
  # RVF holds one uint8 channel and one time step: the rest is mapped
  # explicitly, and the warning naming what RVF cannot keep goes to the log.
  "$VOLIO" convert "$f" "out/$b.rvf" --frame 0 --channel 0 --type uint8 2>>"$log"
  echo "$f -> out/$b.rvf (frame 0, channel 0, uint8)" >> "$log"
  avf=$((avf + 1))
done
echo "wrote    $avf AVF -> RVF conversions (frame 0, channel 0, uint8)"

xvf=0
for f in "${samples[@]}"; do
  b=$(basename "$f"); b=${b%.*}
  # XVF (binary, the default flavour) holds everything the model has: the
  # voxels that come back are the sample's, byte for byte.
  "$VOLIO" convert "$f" "out/$b.xvf" --icon 32 2>>"$log"
  "$VOLIO" convert "$f" "out/$b.raw" --quiet
  "$VOLIO" convert "out/$b.xvf" "out/$b.from-xvf.raw" --quiet
  cmp -s "out/$b.raw" "out/$b.from-xvf.raw" || { echo "$f -> XVF: the voxels differ" >&2; exit 1; }
  rm -f "out/$b.raw" "out/$b.from-xvf.raw"
  echo "$f -> out/$b.xvf: same voxels" >> "$log"
  xvf=$((xvf + 1))
done
echo "wrote    $xvf XVF files with a 32-pixel icon; every voxel read back equals the sample's"

"$VOLIO" thumb "$dicom" "${samples[@]}" --sheet -o out/thumbnails.png 2>>"$log"
"$VOLIO" thumb "$dicom" -o out/mr_sag_t1.png 2>>"$log"
echo "rendered a contact sheet of $(( ${#samples[@]} + 1 )) thumbnails: out/thumbnails.png"

# Each conversion against its sample: exact where the format keeps the type and
# values, within one quantisation step where --type uint8 changed them
# (spec/compare.md). AVF -> RVF of a multi-frame or multi-channel sample keeps
# one frame and channel on purpose, so only the others are compared.
pairs=0
for f in "${samples[@]}"; do
  b=$(basename "$f"); b=${b%.*}
  for c in "out/$b.xvf" "out/$b.avf" "out/$b.rvf"; do
    [ -e "$c" ] && [ "$c" != "$f" ] || continue
    frames=$("$VOLIO" info --json "$f" | sed -n 's/.*"frames": *\([0-9]*\).*/\1/p' | head -1)
    channels=$("$VOLIO" info --json "$f" | sed -n 's/.*"channels": *\([0-9]*\).*/\1/p' | head -1)
    case "$c" in *.rvf) [ "$frames" = 1 ] && [ "$channels" = 1 ] || continue ;; esac
    "$VOLIO" validate --against "$f" "$c" >> "$log" 2>&1 || { echo "$c is not a faithful conversion of $f (out/details.txt)" >&2; exit 1; }
    pairs=$((pairs + 1))
  done
done
echo "checked  $pairs conversions against their samples (volio validate --against): all faithful"

written=(out/*.rvf out/*.avf out/*.xvf out/*.nrrd out/*.tiff)
if "$VOLIO" validate "${written[@]}" >> "$log"; then
  echo "checked  ${#written[@]} written files with volio validate: all ok"
else
  echo "checked  ${#written[@]} written files with volio validate: FAILED (out/details.txt)" >&2; exit 1
fi
echo "pictures: out/thumbnails.png (every sample), out/mr_sag_t1.png (the MR series)"
echo "details: $log"
