#!/usr/bin/env bash
# vvt-server benchmark (not in CI). Needs a Release build and Debian's wrk (apt-get install -y wrk).
#   bash tests/bench/server_bench.sh [BUILD_DIR]        (default build/release)
# Measures on loopback: GET of a model (wrk: requests/s, p99), CSV import of the example experiment
# (16,382 rows; median of 20 imports), and 50 identify jobs (VVT_BENCH_JOBS) submitted at once while wrk measures the
# GET latency meanwhile. Prints the figures; record them in tests/bench/RESULTS.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/release}
jobs=${VVT_BENCH_JOBS:-50}  # identify jobs submitted at once
server_bin=$build/server/vvt-server
csv=tests/data/example-prbs-1500rpm.csv
command -v wrk >/dev/null || { echo "wrk missing: apt-get install -y wrk" >&2; exit 2; }
[[ -x $server_bin ]] || { echo "no $server_bin: cmake --preset release && cmake --build --preset release --target vvt-server" >&2; exit 2; }
[[ -f $csv ]] || { echo "missing $csv" >&2; exit 2; }

work=$(mktemp -d)
token=bench-admin-token-0123456789
"$server_bin" --bind 127.0.0.1 --port 0 --db "$work/bench.db" --admin-token "$token" \
  --web-root web --workers 2 --io-threads 2 >"$work/out" 2>"$work/err" &
pid=$!
trap 'kill $pid 2>/dev/null || true; wait $pid 2>/dev/null || true; rm -rf "$work"' EXIT
for _ in $(seq 600); do grep -q listening "$work/out" 2>/dev/null && break; sleep 0.1; done
port=$(sed -n 's/.*listening on 127.0.0.1:\([0-9]*\).*/\1/p' "$work/out")
base=http://127.0.0.1:$port
auth="Authorization: Bearer $token"
echo "server on $base; $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores"

rows=$(grep -vc '^#' "$csv"); rows=$((rows - 1))
echo "== CSV import ($rows rows), 20 times"
times=()
for _ in $(seq 20); do
  times+=("$(curl -s -o /dev/null -w '%{time_total}' -H "$auth" -H 'Content-Type: text/csv' \
    --data-binary @"$csv" "$base/api/v1/experiments")")
done
printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {printf "import: median %.1f ms, min %.1f ms, max %.1f ms (curl time_total)\n", a[int((NR+1)/2)]*1000, a[1]*1000, a[NR]*1000}'

echo "== identify one job to get a model"
job=$(curl -s -H "$auth" -H 'Content-Type: application/json' \
  -d '{"kind":"identify","experiment_id":1,"params":{}}' "$base/api/v1/jobs" | sed -n 's/.*"id":\([0-9]*\).*/\1/p' | head -1)
for _ in $(seq 6000); do
  s=$(curl -s -H "$auth" "$base/api/v1/jobs/$job")
  [[ $s == *'"status":"succeeded"'* || $s == *'"status":"failed"'* ]] && break
  sleep 0.05
done
echo "$s" | head -c 300; echo
model=$(echo "$s" | sed -n 's/.*"model_id":\([0-9]*\).*/\1/p')
if [[ -z $model ]]; then  # fall back to a model entered by hand
  model=$(curl -s -H "$auth" -H 'Content-Type: application/json' \
    -d '{"model":{"domain":"discrete","ts":0.005,"a":[[0.9,0.1],[0,0.8]],"b":[[1],[0.5]],"c":[[1,0]],"d":[[0]]}}' \
    "$base/api/v1/models" | sed -n 's/.*"id":\([0-9]*\).*/\1/p' | head -1)
fi
echo "model $model: $(curl -s -H "$auth" "$base/api/v1/models/$model" | wc -c) bytes"

echo "== wrk GET /api/v1/models/$model (1 thread, 8 connections, 15 s)"
wrk -t1 -c8 -d15s --latency -H "$auth" "$base/api/v1/models/$model" | tee "$work/wrk1"

echo "== $jobs identify jobs at once, wrk GET meanwhile"
wrk -t1 -c8 -d"${VVT_BENCH_WRK_S:-4}s" --latency -H "$auth" "$base/api/v1/models/$model" >"$work/wrk2" &
wrk_pid=$!
start=$(date +%s.%N)
first=""
for _ in $(seq "$jobs"); do
  id=$(curl -s -H "$auth" -H 'Content-Type: application/json' \
    -d '{"kind":"identify","experiment_id":1,"params":{}}' "$base/api/v1/jobs" | sed -n 's/.*"id":\([0-9]*\).*/\1/p' | head -1)
  [[ -z $first ]] && first=$id
done
last=$id
for _ in $(seq 12000); do
  left=$(curl -s -H "$auth" "$base/api/v1/jobs?status=queued&limit=1" | sed -n 's/.*"total":\([0-9]*\).*/\1/p')
  running=$(curl -s -H "$auth" "$base/api/v1/jobs?status=running&limit=1" | sed -n 's/.*"total":\([0-9]*\).*/\1/p')
  [[ $left == 0 && $running == 0 ]] && break
  sleep 0.1
done
end=$(date +%s.%N)
ok=$(curl -s -H "$auth" "$base/api/v1/jobs?status=succeeded&limit=1" | sed -n 's/.*"total":\([0-9]*\).*/\1/p')
failed=$(curl -s -H "$auth" "$base/api/v1/jobs?status=failed&limit=1" | sed -n 's/.*"total":\([0-9]*\).*/\1/p')
echo "jobs $first..$last: all finished after $(echo "$end - $start" | bc) s; succeeded (incl. the first) $ok, failed $failed"
wait $wrk_pid || true
cat "$work/wrk2"
echo "(wrk ran ${VVT_BENCH_WRK_S:-4} s from the first submission; compare with the time the jobs took)"
