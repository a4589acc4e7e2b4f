#!/usr/bin/env bash
# Issue 16 item 4: `volio info` and `volio convert DIR out.xvf` on series of
# many small files against dcm2niix's whole conversion (`dcm2niix -z n -b n`),
# process start to exit. Series of 10 to 2000 files of 64^2 to 512^2 are made
# by bench/dicom_series_gen (scanner-like headers, shuffled names).
#   cmake --build build --target volio-cli dicom_series_gen && bench/dicom_series.sh build [RUNS]
# Prints a Markdown table: median wall seconds of RUNS runs (default 7), page cache warm.
set -euo pipefail
B=${1:-build}
RUNS=${2:-7}
VOLIO=${VOLIO:-$B/converters/volio}  # VOLIO=other/volio: another build (before/after)
GEN=$B/bench/dicom_series_gen
command -v dcm2niix >/dev/null || { echo "dcm2niix not installed" >&2; exit 1; }
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT

# median wall seconds of N runs of a command (each run starts with an empty output folder)
med() {
  local n=$1; shift
  local t=()
  for _ in $(seq "$n"); do
    rm -rf "$W/out"; mkdir "$W/out"
    local s=${EPOCHREALTIME/./}; "$@" >/dev/null 2>&1; local e=${EPOCHREALTIME/./}
    t+=($(( e - s )))
  done
  printf '%s\n' "${t[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%.4f", a[int((NR+1)/2)]/1e6}'
}

printf '| files | image | dcm2niix s | volio info s | volio convert s | convert / dcm2niix |\n'
printf '|---:|---:|---:|---:|---:|---:|\n'
for spec in 10:64 36:64 160:80 300:128 1000:64 2000:64 14:512 100:256 300:512; do
  n=${spec%%:*}; side=${spec##*:}
  d="$W/s${n}_${side}"
  "$GEN" "$d" "$n" "$side"
  cat "$d"/* > /dev/null
  # Both must succeed once before they are timed.
  rm -rf "$W/out"; mkdir "$W/out"
  dcm2niix -z n -b n -o "$W/out" "$d" >/dev/null
  "$VOLIO" convert "$d" "$W/out/x.xvf" >/dev/null
  t_ref=$(med "$RUNS" dcm2niix -z n -b n -o "$W/out" "$d")
  t_info=$(med "$RUNS" "$VOLIO" info "$d")
  t_conv=$(med "$RUNS" "$VOLIO" convert "$d" "$W/out/x.xvf")
  printf '| %s | %s² | %s | %s | %s | %.2f |\n' "$n" "$side" "$t_ref" "$t_info" "$t_conv" \
    "$(awk -v a="$t_conv" -v b="$t_ref" 'BEGIN {print a / b}')"
  rm -rf "$d"
done
