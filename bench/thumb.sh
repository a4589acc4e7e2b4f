#!/usr/bin/env bash
# Issue 21 item 1: `volio thumb`, whole process, against `volio info` of the
# same file (64^3: goal <= 3x, <= 40 MiB peak RSS) and against `volio convert`
# of a 512x512x300 DICOM series to raw (goal <= 1.2x); the shared libraries a
# thumbnail loads; and the error of the strided read against --full-res.
#   cmake --build build --target volio-cli ct_volume dicom_series_gen && bench/thumb.sh build [RUNS]
# Prints Markdown tables: median wall seconds of RUNS runs (default 7), page cache warm.
set -euo pipefail
B=${1:-build}
RUNS=${2:-7}
VOLIO=${VOLIO:-$B/converters/volio}  # VOLIO=other/volio: another build (before/after)
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT

# median wall seconds of N runs of a command
med() {
  local n=$1; shift
  local t=()
  for _ in $(seq "$n"); do
    local s=${EPOCHREALTIME/./}; "$@" >/dev/null 2>&1; local e=${EPOCHREALTIME/./}
    t+=($(( e - s )))
  done
  printf '%s\n' "${t[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%.4f", a[int((NR+1)/2)]/1e6}'
}
# peak RSS in MiB (/usr/bin/time -v's "Maximum resident set size")
peak() { /usr/bin/time -v "$@" 2>&1 >/dev/null | awk -F: '/Maximum resident/ {printf "%.1f", $2 / 1024}'; }
# shared objects the dynamic loader maps for a command
libs() { LD_DEBUG=files "$@" 2>&1 >/dev/null | grep -c 'file=.*\[0\];  generating link map' || true; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }

"$B/bench/ct_volume" 30 "$W/ct30.rvf" >/dev/null
"$B/bench/ct_volume" 64 "$W/ct64.rvf" >/dev/null
"$B/bench/ct_volume" 256 "$W/ct256.rvf" >/dev/null
"$B/bench/dicom_series_gen" "$W/ct300" 300 512 >/dev/null
cat "$W"/*.rvf "$W"/ct300/* > /dev/null

echo "### Small volumes: thumb against info (median of $RUNS, peak RSS of one run)"
echo
printf '| input | volio info s | volio thumb s | thumb / info | info MiB | thumb MiB | libraries info / thumb |\n'
printf '|---|---:|---:|---:|---:|---:|---:|\n'
for n in 30 64; do
  f="$W/ct$n.rvf"
  thumb=("$VOLIO" thumb "$f" -o "$W/t$n.png")
  ti=$(med "$RUNS" "$VOLIO" info "$f")
  tt=$(med "$RUNS" "${thumb[@]}")
  printf '| ct%s.rvf (%s³ uint8) | %s | %s | %s | %s | %s | %s / %s |\n' "$n" "$n" "$ti" "$tt" "$(ratio "$tt" "$ti")" \
    "$(peak "$VOLIO" info "$f")" "$(peak "${thumb[@]}")" "$(libs "$VOLIO" info "$f")" "$(libs "${thumb[@]}")"
done
echo
echo "### A 512x512x300 DICOM series (16-bit, 300 files): thumb against convert to raw"
echo
d="$W/ct300"
printf '| command | median s | peak MiB |\n|---|---:|---:|\n'
tc=$(med "$RUNS" "$VOLIO" convert "$d" "$W/ct300.raw")
printf '| volio convert ct300/ ct300.raw | %s | %s |\n' "$tc" "$(peak "$VOLIO" convert "$d" "$W/ct300.raw")"
rm -f "$W/ct300.raw"
for extra in "" "--full-res"; do
  # shellcheck disable=SC2086
  tt=$(med "$RUNS" "$VOLIO" thumb "$d" -o "$W/d.png" $extra)
  # shellcheck disable=SC2086
  printf '| volio thumb ct300/ -o t.png %s | %s (%s× convert) | %s |\n' "$extra" "$tt" "$(ratio "$tt" "$tc")" \
    "$(peak "$VOLIO" thumb "$d" -o "$W/d.png" $extra)"
done
echo
echo "### Strided read against --full-res (8-bit RGB PNGs, volio compare)"
echo
printf '| input | --size | read step | max abs (of 255) | RMSE (of 255) |\n|---|---:|---|---:|---:|\n'
for c in "ct256.rvf:64" "ct256.rvf:128" "ct300:128" "ct300:256"; do
  in="$W/${c%%:*}"; size=${c##*:}
  step=$("$VOLIO" thumb "$in" -o "$W/s.png" --size "$size" --json | grep -o '"read_step": *\[[0-9, ]*\]' | head -1)
  "$VOLIO" thumb "$in" -o "$W/f.png" --size "$size" --full-res
  cmp=$("$VOLIO" compare "$W/f.png" "$W/s.png" --json || true)  # exit 1: they differ
  # compare's errors are in the PNG's mapped units (0..1); times 255: levels of 8 bits
  num() { grep -o "\"$1\": *[0-9.e+-]*" <<<"$cmp" | head -1 | awk -F: '{printf "%.1f", $2 * 255}'; }
  printf '| %s | %s | %s | %s | %s |\n' "${c%%:*}" "$size" "${step#*:}" "$(num max_abs_error)" "$(num rmse)"
done
