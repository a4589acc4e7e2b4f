#!/usr/bin/env bash
# Times the `volio` CLI on a 256^3 8-bit CT-like volume (the XVF issue's
# comparison with Virvo's vconv: 0.18 s to write it as RLE XVF, 0.34 s to read
# it back, process start included) and reports peak memory.
#   cmake --build build --target volio-cli xvf_bench && bench/cli_bench.sh build
set -euo pipefail
B=${1:-build}
VOLIO=$B/converters/volio
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
"$B/bench/xvf_bench" --write-rvf "$W/ct256.rvf"
cat "$W/ct256.rvf" > /dev/null   # page cache warm

# median wall seconds of N runs of a command
med() {
  local n=$1; shift
  local t=()
  for _ in $(seq "$n"); do
    local s=${EPOCHREALTIME/./}; "$@" >/dev/null; local e=${EPOCHREALTIME/./}
    t+=($(( e - s )))   # microseconds, no process spawned for the clock
  done
  printf '%s\n' "${t[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%.4f", a[int((NR+1)/2)]/1e6}'
}
peak() { /usr/bin/time -f '%M' "$@" 2>&1 >/dev/null | tail -1; }

"$VOLIO" convert "$W/ct256.rvf" "$W/ct256.xvf"
base=$(peak "$VOLIO" --version)
printf '| step | command | median wall s (7 runs) | peak RSS MiB |\n|---|---|---:|---:|\n'
printf '| write RLE XVF | volio convert ct256.rvf ct256.xvf | %s | %s |\n' \
  "$(med 7 "$VOLIO" convert "$W/ct256.rvf" "$W/ct256.xvf")" \
  "$(( $(peak "$VOLIO" convert "$W/ct256.rvf" "$W/ct256.xvf") / 1024 ))"
printf '| read RLE XVF (decode all) | volio validate ct256.xvf | %s | %s |\n' \
  "$(med 7 "$VOLIO" validate "$W/ct256.xvf")" "$(( $(peak "$VOLIO" validate "$W/ct256.xvf") / 1024 ))"
printf '| read RLE XVF, write raw | volio convert ct256.xvf ct256.raw | %s | %s |\n' \
  "$(med 7 "$VOLIO" convert "$W/ct256.xvf" "$W/ct256.raw")" \
  "$(( $(peak "$VOLIO" convert "$W/ct256.xvf" "$W/ct256.raw") / 1024 ))"
printf '| header only | volio info ct256.xvf | %s | %s |\n' \
  "$(med 15 "$VOLIO" info "$W/ct256.xvf")" "$(( $(peak "$VOLIO" info "$W/ct256.xvf") / 1024 ))"
echo "volume: 16 MiB of voxels; XVF file: $(stat -c %s "$W/ct256.xvf") bytes; \`volio --version\` alone: $(( base / 1024 )) MiB peak RSS"
