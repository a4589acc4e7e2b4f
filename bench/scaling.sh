#!/usr/bin/env bash
# How volio's readers and writers scale with the volume, beside the peer tool
# that does the same job: whole processes (start to exit), CT-like N^3
# volumes for N = 64, 128, 256, 512, 768, 1024 up to --max. Prints per
# operation and size the median wall time of volio and of the peer, their
# ratio, peak RSS over the volume's bytes, and per operation the log-log slope
# of time over voxels (1.0 = linear) from 256^3 up (from the sizes run when
# fewer). volio and the peer run alternately, run by run, so load hits both.
#
#   cmake --build build --target volio-cli volio_plugins && bench/scaling.sh [options] [BUILD]
#     --max N        largest side (default 256; 1024 needs ~6 GiB of disk and a few minutes)
#     --runs K       runs per tool and size (default 5; the median is printed)
#     --type T       uint8 (default) or uint16
#     --ops A,B,...  only these operations (names as printed)
#     --sizes "N ..." only these sides (instead of 64 ... --max)
#
# After every run the script calls sync (untimed): a tool that leaves a GiB of
# dirty pages (tifffile, tiffcp, unu do not fsync; volio does, on commit)
# would otherwise make the next run's fsync wait for that writeback too.
# Requires, besides the build: python3 with numpy and tifffile (Debian:
# python3-tifffile; found as /usr/bin/python3 unless $PYTHON says otherwise),
# libtiff-tools (tiffcp), teem-apps (teem-unu) and GNU time (/usr/bin/time).
# Peers missing are skipped (a dash in their columns). XVF has no peer here
# (Virvo's vconv is not built on this machine).
set -euo pipefail
MAX=256 RUNS=5 TYPE=uint8 OPS="" SIZES="64 128 256 512 768 1024" B=build
while [ $# -gt 0 ]; do
  case "$1" in
    --max) MAX=$2; shift 2 ;;
    --runs) RUNS=$2; shift 2 ;;
    --type) TYPE=$2; shift 2 ;;
    --ops) OPS=",$2,"; shift 2 ;;
    --sizes) SIZES=$2; MAX=1000000; shift 2 ;;
    -h|--help) sed -n '2,26p' "$0"; exit 0 ;;
    *) B=$1; shift ;;
  esac
done
VOLIO=$(realpath "$B/converters/volio")
PYTHON=${PYTHON:-/usr/bin/python3}
W=$(mktemp -d "${TMPDIR:-/tmp}/volio-scaling.XXXXXX")
trap 'rm -rf "$W"' EXIT
case "$TYPE" in
  uint8) BYTES=1 NRRDT=uchar ;;
  uint16) BYTES=2 NRRDT=ushort ;;
  *) echo "--type is uint8 or uint16" >&2; exit 2 ;;
esac
have() { command -v "$1" >/dev/null 2>&1; }
HAVE_TIFFFILE=0; "$PYTHON" -c 'import numpy, tifffile' 2>/dev/null && HAVE_TIFFFILE=1

# A CT-like N^3 volume: a smooth body, a bright shell, air, a little noise.
make_ct() {
  "$PYTHON" - "$1" "$TYPE" "$2" <<'EOF'
import sys, numpy as np
n, dt, out = int(sys.argv[1]), np.dtype(sys.argv[2]), sys.argv[3]
y, x = np.mgrid[0:n, 0:n].astype(np.float32) / n - 0.5
rng = np.random.default_rng(1)
top = 255 if dt == np.uint8 else 4095
with open(out, 'wb') as f:
    for z in range(n):
        zz = z / n - 0.5
        r = np.sqrt(x * x + y * y + zz * zz)
        v = np.where(r < 0.40, 0.35 + 0.1 * np.sin(12 * x) * np.cos(9 * y), 0.0)
        v = np.where((r >= 0.40) & (r < 0.45), 0.95, v)
        v = v + np.where(r < 0.45, rng.normal(0, 0.01, (n, n)), 0)
        f.write((np.clip(v, 0, 1) * top).astype(dt).tobytes())
EOF
}

# The peers' Python: tifffile writing the pages volio writes (ImageJ
# hyperstack, one strip per page; Deflate: zlib level 6, horizontal predictor,
# 256 KiB strips) and reading every voxel.
cat > "$W/tf.py" <<'EOF'
import sys, numpy as np, tifffile
op, n, dt, src, out = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
if op == 'read':
    a = tifffile.imread(src)
    sys.exit(0 if a.size == n ** 3 else 1)
a = np.fromfile(src, dtype=dt).reshape(n, n, n)
kw = {}
if op == 'deflate':
    kw = dict(compression='zlib', predictor=True, rowsperstrip=max(1, (256 << 10) // (n * a.itemsize)))
tifffile.imwrite(out, a, imagej=True, metadata={'spacing': 1.0, 'unit': 'mm'}, **kw)
EOF

# One timed run: wall seconds (bash's clock, no process for it) and peak RSS in KB.
run1() {
  local s=${EPOCHREALTIME/./}
  /usr/bin/time -f '%M' -o "$W/mem" "$@" >/dev/null 2>&1 || { echo "failed: $*" >&2; exit 1; }
  local e=${EPOCHREALTIME/./}
  sync
  echo "$(( e - s )) $(tail -1 "$W/mem")"
}
median() { sort -n | awk '{a[NR]=$1} END {if (NR) printf "%.4f", a[int((NR+1)/2)]/1e6; else printf "-"}'; }
maxkb() { sort -n | tail -1; }

DATA="$W/results"
: > "$DATA"
# op N "volio command" "peer command" (peer "" = none); commands run through bash -c.
measure() {
  local op=$1 n=$2 vcmd=$3 pcmd=$4
  [ -n "$OPS" ] && [[ "$OPS" != *",$op,"* ]] && return 0
  local vt=() vm=() pt=() pm=()
  for _ in $(seq "$RUNS"); do
    read -r t m < <(run1 bash -c "$vcmd"); vt+=("$t"); vm+=("$m")
    if [ -n "$pcmd" ]; then read -r t m < <(run1 bash -c "$pcmd"); pt+=("$t"); pm+=("$m"); fi
  done
  local vs ps="-" vk pk="-"
  vs=$(printf '%s\n' "${vt[@]}" | median); vk=$(printf '%s\n' "${vm[@]}" | maxkb)
  if [ -n "$pcmd" ]; then ps=$(printf '%s\n' "${pt[@]}" | median); pk=$(printf '%s\n' "${pm[@]}" | maxkb); fi
  echo "$op $n $vs $ps $vk $pk" >> "$DATA"
}

for n in $SIZES; do
  [ "$n" -gt "$MAX" ] && break
  D=$W/$n; mkdir -p "$D"
  make_ct "$n" "$D/ct.raw"
  R="--raw ${n}x${n}x${n}:$TYPE"
  "$VOLIO" convert $R "$D/ct.raw" "$D/ct.tif" 2>/dev/null
  "$VOLIO" convert $R "$D/ct.raw" "$D/ct.xvf" 2>/dev/null
  "$VOLIO" convert $R "$D/ct.raw" "$D/ctgz.nrrd" --option encoding=gzip 2>/dev/null
  cat "$D"/* > /dev/null  # page cache warm
  TF=""; [ "$HAVE_TIFFFILE" = 1 ] && TF="$PYTHON $W/tf.py"
  measure tiff-write "$n" "'$VOLIO' convert $R '$D/ct.raw' '$D/o.tif'" \
    "${TF:+$TF write $n $TYPE '$D/ct.raw' '$D/p.tif'}"
  measure tiff-deflate-write "$n" "'$VOLIO' convert $R '$D/ct.raw' '$D/o.tif' --option compression=deflate" \
    "${TF:+$TF deflate $n $TYPE '$D/ct.raw' '$D/p.tif'}"
  measure tiff-read "$n" "'$VOLIO' validate '$D/ct.tif'" "${TF:+$TF read $n $TYPE '$D/ct.tif' -}"
  measure tiff-to-tiff "$n" "'$VOLIO' convert '$D/ct.tif' '$D/o.tif'" \
    "$(have tiffcp && echo "tiffcp '$D/ct.tif' '$D/p.tif'")"
  measure nrrd-gzip-write "$n" "'$VOLIO' convert $R '$D/ct.raw' '$D/o.nrrd' --option encoding=gzip" \
    "$(have teem-unu && echo "teem-unu make -i '$D/ct.raw' -t $NRRDT -s $n $n $n -e raw | teem-unu save -f nrrd -e gzip -o '$D/p.nrrd'")"
  measure nrrd-gzip-read "$n" "'$VOLIO' convert '$D/ctgz.nrrd' '$D/o.nrrd'" \
    "$(have teem-unu && echo "teem-unu save -i '$D/ctgz.nrrd' -f nrrd -e raw -o '$D/p.nrrd'")"
  measure xvf-write "$n" "'$VOLIO' convert $R '$D/ct.raw' '$D/o.xvf'" ""
  measure xvf-text-write "$n" "'$VOLIO' convert $R '$D/ct.raw' '$D/o.xvf' --xvf-flavor virvo" ""
  measure xvf-read "$n" "'$VOLIO' validate '$D/ct.xvf'" ""
  rm -f "$D"/o.* "$D"/p.*
done

echo "load before the table: $(uptime | sed 's/.*load average/load average/')"
printf '| operation | N^3 | volio s | peer s | volio/peer | volio peak/volume | peer peak/volume |\n'
printf '|---|---:|---:|---:|---:|---:|---:|\n'
awk -v b="$BYTES" '{
  vol = $2 * $2 * $2 * b
  ratio = ($4 == "-") ? "-" : sprintf("%.2f", $3 / $4)
  pm = ($6 == "-") ? "-" : sprintf("%.2f", $6 * 1024 / vol)
  printf "| %s | %d | %s | %s | %s | %.2f | %s |\n", $1, $2, $3, $4, ratio, $5 * 1024 / vol, pm
}' "$DATA"
echo
echo "log-log slope of time over voxels (least squares over the sizes from 256^3 up, or all when fewer than two):"
printf '| operation | volio slope | peer slope |\n|---|---:|---:|\n'
awk '
function slope(key,   i, k, sx, sy, sxx, sxy, m, x, y) {
  k = 0; sx = sy = sxx = sxy = 0
  for (i = 1; i <= cnt[key]; i++) { x = lx[key, i]; y = ly[key, i]; if (y == "") continue; sx += x; sy += y; sxx += x * x; sxy += x * y; k++ }
  if (k < 2 || k * sxx == sx * sx) return "-"
  return sprintf("%.2f", (k * sxy - sx * sy) / (k * sxx - sx * sx))
}
{ ops[$1] = 1; rows[$1, ++n[$1]] = $0; size[$1, n[$1]] = $2; vt[$1, n[$1]] = $3; pt[$1, n[$1]] = $4 }
END {
  for (op in ops) {
    big = 0; for (i = 1; i <= n[op]; i++) if (size[op, i] >= 256) big++
    for (w = 0; w < 2; w++) {
      key = op SUBSEP w; cnt[key] = 0
      for (i = 1; i <= n[op]; i++) {
        if (big >= 2 && size[op, i] < 256) continue
        t = (w == 0) ? vt[op, i] : pt[op, i]
        cnt[key]++; lx[key, cnt[key]] = log(size[op, i] ^ 3)
        ly[key, cnt[key]] = (t == "-" || t <= 0) ? "" : log(t)
      }
    }
    printf "| %s | %s | %s |\n", op, slope(op SUBSEP 0), slope(op SUBSEP 1)
  }
}' "$DATA" | sort
