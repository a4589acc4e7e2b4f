#!/usr/bin/env bash
# The `volio` CLI rendering CT-like 8-bit volumes of 64^3 .. 1024^3 as a user
# would (whole processes, page cache warm): decode alone (`validate`), the first
# `render` frame, the median frame of a 90-view turntable, `thumb`, and peak RSS
# over the volume's bytes (bench/RESULTS.md "Big volumes").
#   cmake --build build --target volio-cli ct_volume && bench/big_render.sh build [SIZES...]
# With VOLIO=path/to/other/volio the same for another build (before/after).
set -euo pipefail
B=${1:-build}
shift || true
SIZES=${*:-64 128 256 512 1024}
VOLIO=${VOLIO:-$B/converters/volio}
W=${W:-$(mktemp -d)}
RUNS=${RUNS:-3}
printf '| N | volume MiB | validate s | first frame ms | turntable median ms | thumb s | peak/volume one view | peak/volume turntable |\n'
printf '|---|---:|---:|---:|---:|---:|---:|---:|\n'
for n in $SIZES; do
  f=$W/ct$n.rvf
  [ -f "$f" ] || "$B/bench/ct_volume" "$n" "$f"
  cat "$f" > /dev/null
  vol=$(( n * n * n ))
  # median of RUNS values printed by "$@" (one number per run)
  med() { for _ in $(seq "$RUNS"); do "$@"; done | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
  wall() { local s=${EPOCHREALTIME/./}; "$@" >/dev/null 2>&1; local e=${EPOCHREALTIME/./}; awk -v d=$(( e - s )) 'BEGIN {printf "%.3f\n", d / 1e6}'; }
  first() { "$VOLIO" render "$f" --json --size 512 | sed 's/.*"frames":\[{[^}]*"ms":\([0-9.e+-]*\).*/\1/'; }
  turn() { "$VOLIO" render "$f" --json --size 512 --turntable 90 | sed 's/.*"median_ms":\([0-9.e+-]*\).*/\1/'; }
  peak() { /usr/bin/time -f '%M' "$@" 2>&1 >/dev/null | tail -1; }
  ratio() { awk -v k="$1" -v v="$vol" 'BEGIN {printf "%.2f", k * 1024 / v}'; }
  tt=$( [ "$n" -le 512 ] && med turn || turn )
  printf '| %s | %s | %s | %s | %s | %s | %s | %s |\n' "$n" $(( vol >> 20 )) \
    "$(med wall "$VOLIO" validate "$f")" "$(med first)" "$tt" \
    "$(med wall "$VOLIO" thumb "$f" -o "$W/t$n.png")" \
    "$(ratio "$(peak "$VOLIO" render "$f" --json --size 512)")" \
    "$(ratio "$(peak "$VOLIO" render "$f" --json --size 512 --turntable 90)")"
done
