#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan+UBSan) and runs them.
#   scripts/fuzz.sh [SECONDS] [TARGET...]    default 600 s each, every target
# TARGET is a row of tests/fuzz/targets.cmake (nrrd, dicom, inflate, ...).
# Targets run side by side, one per core. Each starts from its seeds
# (tests/fuzz/corpus/TARGET) with its dictionary; the inputs it finds go to
# $VOLIO_FUZZ_WORK/TARGET/new (default /tmp/volio-fuzz), outside the tree.
# A crash, leak, timeout or out-of-memory input is minimised and added to the
# target's corpus as regress-KIND-HASH, which fuzz_replay_TARGET (./test.sh)
# then replays forever after; the script exits 1 when it found any.
# Ends with a table: executions, exec/s, executions per CPU second (what
# exec/s would be on an idle core), coverage (edges, features), peak RSS, findings.
set -euo pipefail
cd "$(dirname "$0")/.."
T=600
if [ $# -gt 0 ] && [[ $1 =~ ^[0-9]+$ ]]; then T=$1; shift; fi
WORK=${VOLIO_FUZZ_WORK:-/tmp/volio-fuzz}
BUILD=${VOLIO_FUZZ_BUILD:-build-fuzz}
JOBS=$(nproc)

./scripts/install-deps.sh test
./scripts/configure.sh fuzz "$BUILD"
manifest=$BUILD/fuzz_targets.txt
all=$(cut -d' ' -f1 "$manifest" | sed 's/^fuzz_//')
want=${*:-$all}
for t in $want; do
  grep -q "^fuzz_$t " "$manifest" || { echo "fuzz.sh: no target '$t' (targets: $(echo $all))" >&2; exit 2; }
done
# shellcheck disable=SC2046
cmake --build "$BUILD" -j "$JOBS" --target $(printf 'fuzz_%s ' $want)

run_one() {  # TARGET: one run, its log and findings under $WORK/TARGET
  local t=$1 exe corpus dict seeds w
  read -r exe corpus dict seeds < <(grep "^fuzz_$t " "$manifest")
  w=$WORK/$t
  rm -rf "$w/artifacts"
  mkdir -p "$w/new" "$w/artifacts"
  local dictarg=()
  [ "$dict" != "-" ] && dictarg=(-dict="$dict")
  # The CPU seconds it used: executions per CPU second do not depend on what
  # else the machine runs, as exec/s does.
  local TIMEFORMAT='%U %S'
  # shellcheck disable=SC2086
  { time "$BUILD/tests/fuzz/$exe" "${dictarg[@]}" -max_total_time="$T" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$w/artifacts/" "$w/new" $seeds >"$w/log" 2>&1 || true; } 2>"$w/cpu"
}
export -f run_one
export BUILD WORK T manifest
# The leaks of dependencies that test.sh's sanitizer pass suppresses too.
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
printf '%s\n' $want | xargs -P "$JOBS" -I{} bash -c 'run_one {}'

found=0
printf '%-11s %10s %8s %9s %8s %8s %7s  %s\n' TARGET EXECS EXEC/S EXEC/CPUS COV FEATURES RSS_MB FINDINGS
for t in $want; do
  w=$WORK/$t
  read -r exe corpus dict seeds < <(grep "^fuzz_$t " "$manifest")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$w/log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$w/log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$w/log" | tail -1)
  percpu=$(awk -v n="${execs:-0}" '{c = $1 + $2; if (c > 0) printf "%d", n / c; else print "-"}' "$w/cpu")
  cov=$( (grep -oE 'cov: [0-9]+ ft: [0-9]+' "$w/log" || true) | tail -1 | awk '{print $2, $4}')
  findings=""
  for a in "$w"/artifacts/*; do
    [ -e "$a" ] || continue
    kind=$(basename "$a" | cut -d- -f1)
    small=$w/artifacts/min-$(basename "$a")
    "$BUILD/tests/fuzz/$exe" -minimize_crash=1 -runs=20000 -max_total_time=120 -exact_artifact_path="$small" "$a" \
        >"$w/minimize.log" 2>&1 || true
    [ -s "$small" ] || small=$a
    dest=$corpus/regress-$kind-$(sha1sum "$small" | cut -c1-12)
    cp "$small" "$dest"
    findings+="$kind -> ${dest#"$PWD"/} "
    found=1
  done
  [ -n "$execs" ] || { findings+="did not run to its end: see $w/log "; found=1; }
  printf '%-11s %10s %8s %9s %8s %8s %7s  %s\n' "$t" "${execs:--}" "${speed:--}" "$percpu" \
      "$(echo "${cov:--}" | cut -d' ' -f1)" "$(echo "${cov:--}" | cut -s -d' ' -f2)" "${rss:--}" "${findings:-none}"
done
exit $found
