#!/usr/bin/env bash
# Issue 23 section 4: `volio info` of TIFF stacks of many pages against
# libtiff's own directory walk (tiffinfo), process start to exit, and the read
# of a 10,000-page stack of 256^2 (validate decodes every page) against cat (the page-cache read floor).
#   cmake --build build --target volio-cli tiff_pages_gen && bench/tiff_pages.sh build [RUNS]
# Prints a Markdown table: median wall seconds and median CPU seconds of RUNS runs (default 5).
set -euo pipefail
B=${1:-build}
RUNS=${2:-5}
VOLIO=${VOLIO:-$B/converters/volio}
GEN=$B/bench/tiff_pages_gen
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT

# "wall cpu" medians of N runs of a command, seconds
med() {
  local n=$1; shift
  local t
  t=$(for _ in $(seq "$n"); do
        /usr/bin/time -f '%e %U %S' "$@" 2>&1 >/dev/null | tail -1
      done)
  local mid=$(( (n + 1) / 2 ))
  printf '%s %s\n' "$(awk '{print $1}' <<<"$t" | sort -g | sed -n "${mid}p")" \
                 "$(awk '{printf "%.2f\n", $2 + $3}' <<<"$t" | sort -g | sed -n "${mid}p")"
}

printf '| file | command | wall s | CPU s |\n|---|---|---:|---:|\n'
for spec in 100000:1 10000:256; do
  n=${spec%%:*}; side=${spec##*:}
  f="$W/p${n}_${side}.tif"
  "$GEN" "$f" "$n" "$side"
  cat "$f" > /dev/null
  read -r w c < <(med "$RUNS" "$VOLIO" info "$f"); printf '| %s pages of %s² | volio info | %s | %s |\n' "$n" "$side" "$w" "$c"
  read -r w c < <(med "$RUNS" tiffinfo "$f"); printf '| %s pages of %s² | tiffinfo | %s | %s |\n' "$n" "$side" "$w" "$c"
  if [ "$side" -gt 1 ]; then
    read -r w c < <(med "$RUNS" cat "$f"); printf '| %s pages of %s² | cat > /dev/null (floor) | %s | %s |\n' "$n" "$side" "$w" "$c"
    read -r w c < <(med "$RUNS" "$VOLIO" validate "$f"); printf '| %s pages of %s² | volio validate (decodes every page) | %s | %s |\n' "$n" "$side" "$w" "$c"
  fi
  rm -f "$f"
done
