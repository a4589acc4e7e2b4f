#!/usr/bin/env bash
# Remote rendering's per-frame stages (bench/RESULTS.md "Remote rendering"):
# volio render --remote against volio-render-server on loopback, 1 and 2
# ranks x 1 and 2 threads, beside the local render of the same views.
#   bench/remote_bench.sh BUILD_DIR VOLUME [SIZE] [VIEWS] [MODE]
set -euo pipefail
build=$1 vol=$2 size=${3:-512} views=${4:-9} mode=${5:-shearwarp}
# yield_when_idle: a rank waiting in MPI_Bcast sleeps instead of spinning (2 cores)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_mpi_yield_when_idle=1
volio=$build/converters/volio server=$build/server/volio-render-server
median() { python3 -c 'import json,sys,statistics as s
j=json.load(sys.stdin); f=j["frames"][1:]
keys=["composite_ms","gather_ms","encode_ms","transfer_ms","decode_ms","warp_ms","frame_ms"]
if "remote" in f[0]:
  r=[x["remote"] for x in f]
  print(" | ".join("%.2f"%s.median([x[k] for x in r]) for k in keys), "|", r[0]["encoding"], "|", r[0]["encoded_bytes"], "|", r[0]["raw_bytes"])
else: print("local | %.2f"%s.median([x["ms"] for x in f]))'; }
for threads in 1 2; do
  echo "local, $threads thread(s): $($volio render "$vol" --mode $mode --size $size --turntable $views --threads $threads --json | median)"
done
for ranks in 1 2; do
  out=$(mktemp)
  mpirun --oversubscribe -np $ranks "$server" --listen 127.0.0.1:0 > "$out" &
  pid=$!
  for _ in $(seq 100); do grep -q listening "$out" && break; sleep 0.1; done
  port=$(sed -n 's/.*127.0.0.1:\([0-9]*\).*/\1/p' "$out")
  for threads in 1 2; do
    echo "$ranks rank(s) x $threads thread(s): $($volio render "$vol" --mode $mode --size $size --turntable $views --threads $threads --json --remote 127.0.0.1:$port | median)"
  done
  kill $pid; wait $pid 2>/dev/null || true; rm -f "$out"
done
