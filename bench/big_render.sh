#!/usr/bin/env bash
# The `volio` CLI rendering CT-like 8-bit volumes of 64^3 .. 1024^3 as a user
# would (whole processes, page cache warm, 512^2 images, the automatic TF):
# decode alone (`validate`), the first `render` frame, the median frame of a
# turntable (VIEWS views 2 degrees apart from az 0: the z stack, then x's from
# az 46), `thumb`, and peak RSS over the volume's bytes (bench/RESULTS.md "Big volumes").
#   cmake --build build --target volio-cli ct_volume && bench/big_render.sh build [SIZES...]
# VOLIO=path/to/other/volio: the same for another build (before/after);
# RUNS (default 3): runs per median; VIEWS (default 90).
set -euo pipefail
B=${1:-build}
shift || true
SIZES=${*:-64 128 256 512 1024}
VOLIO=${VOLIO:-$B/converters/volio}
W=${W:-$(mktemp -d)}
RUNS=${RUNS:-3}
VIEWS=${VIEWS:-90}
# the process alone (static libstdc++, no image written): subtracted from the peaks
base=$(/usr/bin/time -f '%M' "$VOLIO" --version 2>&1 >/dev/null | tail -1)
echo "\`volio --version\` alone: $(( base / 1024 )) MiB peak RSS; peak = MiB, (peak - that) / volume"
printf '| N | volume MiB | validate s | first frame ms | peak one view | turntable median ms | peak turntable | thumb s |\n'
printf '|---|---:|---:|---:|---:|---:|---:|---:|\n'
json() { python3 -c "import json, sys; j = json.load(sys.stdin); print($1)"; }
for n in $SIZES; do
  f=$W/ct$n.rvf
  [ -f "$f" ] || "$B/bench/ct_volume" "$n" "$f"
  cat "$f" > /dev/null
  vol=$(( n * n * n ))
  # median of RUNS values printed by "$@" (one number per run)
  med() { for _ in $(seq "$RUNS"); do "$@"; done | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
  wall() { local s=${EPOCHREALTIME/./}; "$@" >/dev/null 2>&1; local e=${EPOCHREALTIME/./}; awk -v d=$(( e - s )) 'BEGIN {printf "%.3f\n", d / 1e6}'; }
  # render with /usr/bin/time: prints "<json expression> <peak RSS over the volume>"
  timed() {
    local expr=$1; shift
    /usr/bin/time -f '%M' -o "$W/rss" "$VOLIO" render "$f" --json --size 512 "$@" > "$W/out.json"
    printf '%s %s\n' "$(json "$expr" < "$W/out.json")" \
      "$(awk -v k="$(tail -1 "$W/rss")" -v b="$base" -v v="$vol" 'BEGIN {printf "%d_(%.2f×)", k / 1024, (k - b) * 1024 / v}')"
  }
  one=$(for _ in $(seq "$RUNS"); do timed 'round(j["frames"][0]["ms"], 1)'; done | sort -g | awk '{a[NR]=$0} END {print a[int((NR+1)/2)]}')
  turn=$(timed 'round(j["median_ms"], 1)' --turntable "$VIEWS")
  printf '| %s | %s | %s | %s | %s | %s | %s | %s |\n' "$n" $(( vol >> 20 )) \
    "$(med wall "$VOLIO" validate "$f")" ${one% *} "$(echo ${one#* } | tr _ " ")" ${turn% *} "$(echo ${turn#* } | tr _ " ")" \
    "$(med wall "$VOLIO" thumb "$f" -o "$W/t$n.png")"
done
