#!/usr/bin/env bash
# Streaming benchmark: one vvt-server (release build) and N simulated benches in one vvt-agent
# process (--fleet-file, its benches on FLEET_THREADS loop threads, default one per core), in real
# time at 200 Hz, each running a PRBS experiment of DURATION seconds (started one after the other
# over one REST connection). Prints: experiments complete with the server's checksum check (zero
# loss means N of N; it waits for them up to 10 times their length), server and agent CPU % and the
# server's peak RSS over the run, REST p50/p99 (GET /api/v1/benches/1 over a new connection,
# sampled every 50 ms meanwhile), the benches' loop jitter as reported in their status (the
# lateness of each bench's own tick start: p99 median over the benches, worst p99, max) and
# overruns, the write-ahead log's peak size and the server's checkpoints, the experiments' wall time against their bench time (whether the fleet kept real time),
# and the load average before and after. FLEET_DB=postgresql runs the server on a private
# PostgreSQL 15 (initdb in the work folder, default settings, loopback, as the postgres user when
# root) instead of SQLite, and adds the PostgreSQL processes' CPU; FLEET_PG_OPTS adds server
# settings (e.g. "-c synchronous_commit=off").
# Usage: [FLEET_THREADS=K] [FLEET_DB=sqlite|postgresql] tests/bench/fleet_bench.sh [N=200]
#        [DURATION=60] [BUILD=build/release]
set -euo pipefail
cd "$(dirname "$0")/../.."
n=${1:-200}
duration=${2:-60}
build=${3:-build/release}
work=$(mktemp -d)
token=fleet-bench-admin-token-0123456789
# FLEET_KEEP=1 keeps the server's and agent's logs and the database (the folder is printed).
pgbin=/usr/lib/postgresql/15/bin
as_pg=()
if [ "$(id -u)" = 0 ]; then as_pg=(runuser -u postgres --); fi
stop_pg() { if [ -d "$work/pg" ]; then "${as_pg[@]}" "$pgbin/pg_ctl" -D "$work/pg" -m fast stop >/dev/null 2>&1 || true; fi; }
trap 'kill $(jobs -p) 2>/dev/null || true; stop_pg; if [ -n "${FLEET_KEEP:-}" ]; then echo "kept $work"; else rm -rf "$work"; fi' EXIT
load0=$(cut -d' ' -f1-3 /proc/loadavg)
fleet_threads=()
if [ -n "${FLEET_THREADS:-}" ]; then fleet_threads=(--fleet-threads "$FLEET_THREADS"); fi

db="$work/v.db"
if [ "${FLEET_DB:-sqlite}" = postgresql ]; then
  chmod 755 "$work"
  mkdir "$work/pg"
  if [ "$(id -u)" = 0 ]; then chown postgres "$work/pg"; fi
  "${as_pg[@]}" "$pgbin/initdb" -D "$work/pg" -A trust -U postgres >"$work/initdb.log"
  pgport=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  "${as_pg[@]}" "$pgbin/pg_ctl" -D "$work/pg" -l "$work/pg/log" -w \
    -o "-p $pgport -k $work/pg -c listen_addresses=127.0.0.1 ${FLEET_PG_OPTS:-}" start >/dev/null
  "${as_pg[@]}" "$pgbin/createdb" -h 127.0.0.1 -p "$pgport" -U postgres vvt
  db="postgresql://postgres@127.0.0.1:$pgport/vvt"
fi
pg_ticks() {  # CPU ticks of the PostgreSQL processes (0 on SQLite)
  local t=0
  for p in $(pgrep -u postgres 2>/dev/null || true); do
    t=$((t + $(awk '{print $14+$15}' "/proc/$p/stat" 2>/dev/null || echo 0)))
  done
  echo "$t"
}

# All benches connect from 127.0.0.1: the per-client cap (256) and, beyond ~1000 benches, the total
# cap (1024) of the default configuration would refuse them; the caps are raised to fit N.
"$build/server/vvt-server" --port 0 --db "$db" --admin-token "$token" \
  --max-connections $((n + 64)) --max-connections-per-client $((n + 64)) >"$work/server.log" 2>&1 &
server_pid=$!
for _ in $(seq 100); do grep -q listening "$work/server.log" && break; sleep 0.1; done
port=$(grep -o '127.0.0.1:[0-9]*' "$work/server.log" | head -1 | cut -d: -f2)
api="http://127.0.0.1:$port/api/v1"

# One keep-alive connection for the set-up calls (a process per call took minutes at 3200).
setup() {
  python3 - "$port" "$token" "$@" <<'PY'
import http.client, json, sys
port, token, what, n = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
c = http.client.HTTPConnection("127.0.0.1", int(port))
import time
retried = 0
def post(path, body):
    global retried
    # 409 "no agent connected": the bench's link dropped under load and the agent reconnects
    # (its samples are resent, so this is not loss); wait for it, at most 60 s.
    deadline = time.time() + 60
    while True:
        c.request("POST", "/api/v1" + path, json.dumps(body),
                  {"Authorization": "Bearer " + token, "Content-Type": "application/json"})
        r = c.getresponse(); data = r.read()
        if r.status == 201: return json.loads(data)
        if r.status != 409 or time.time() > deadline: sys.exit(f"POST {path}: HTTP {r.status} {data[:200]}")
        retried += 1
        time.sleep(0.5)
for i in range(1, n + 1):
    if what == "benches":
        b = post("/benches", {"name": f"fleet-{i}"})
        print(b["name"], b["agent_token"])
    else:  # experiments, on bench ids 1..n of this fresh database
        post(f"/benches/{i}/experiments", json.loads(sys.argv[5]))
if retried: print(f"experiment starts retried on 409 (bench link down): {retried}", file=sys.stderr)
PY
}
setup benches "$n" >"$work/fleet.txt"
"$build/agent/vvt-agent" --server "ws://127.0.0.1:$port" --fleet-file "$work/fleet.txt" \
  "${fleet_threads[@]}" --realtime >"$work/agent.log" 2>&1 &
agent_pid=$!
PYTHONPATH=tests/bench python3 - "$api" "$token" "$n" <<'PY'
import sys, time
from rest_client import Rest
api, token, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
rest = Rest(api, token)
get, get_all = rest.get, rest.get_all
deadline = time.time() + 120
while time.time() < deadline:
    live = get_all("/benches")
    if sum(b["live"]["connected"] for b in live) == n: break
    time.sleep(0.2)
else:
    sys.exit("not every bench connected")
PY
ticks0=$(awk '{print $14+$15}' "/proc/$server_pid/stat")
pg_ticks0=$(pg_ticks)
agent_ticks0=$(awk '{print $14+$15}' "/proc/$agent_pid/stat")
t0=$(date +%s.%N)
plan="{\"plan\":{\"kind\":\"prbs_id\",\"prbs_order\":13,\"settle_s\":0.5,\"duration_s\":$duration},\"seed\":1}"
setup experiments "$n" "$plan"
PYTHONPATH=tests/bench python3 - "$api" "$token" "$n" "$duration" "$server_pid" "$work/v.db-wal" <<'PY'
import os, sys, time, urllib.request
from rest_client import Rest
api, token, n, duration, pid, wal = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), sys.argv[5], sys.argv[6]
rest = Rest(api, token)
get, get_all = rest.get, rest.get_all
lat, rss, wal_peak = [], 0, 0
# Until every experiment has ended (a fleet that lags real time takes longer), at most 10 times
# its bench time.
end = time.time() + 10 * (duration + 0.5) + 30
done = 0
while time.time() < end:
    t = time.perf_counter(); get("/benches/1"); lat.append(time.perf_counter() - t)
    rss = max(rss, int(open(f"/proc/{pid}/status").read().split("VmRSS:")[1].split()[0]))
    wal_peak = max(wal_peak, os.path.getsize(wal) if os.path.exists(wal) else 0)
    if len(lat) % 40 == 0:
        exps = get_all("/experiments")
        done = sum(e["status"] != "running" for e in exps)
        if done == n: break
    time.sleep(0.05)
exps = get_all("/experiments")
complete = sum(e["status"] == "complete" for e in exps)
lat.sort()
benches = get_all("/benches")
loops = [b["live"]["status"]["loop"] for b in benches if b["live"]["status"]]
p99s = [l["jitter_p99_us"] for l in loops]
maxs = [l["jitter_max_us"] for l in loops]
running = sum(e["status"] == "running" for e in exps)
print(f"benches {n}, {duration:.0f} s each: complete {complete}/{n}, still running {running} "
      f"(others: {[(e['status'], e['error']) for e in exps if e['status'] not in ('complete', 'running')][:3]})")
print(f"REST GET /benches/1 during the run: {len(lat)} requests, p50 {1000*lat[len(lat)//2]:.2f} ms, "
      f"p99 {1000*lat[int(0.99*(len(lat)-1))]:.2f} ms")
print(f"server peak RSS {rss/1024:.0f} MiB, peak WAL {wal_peak/2**20:.1f} MiB")
r = urllib.request.Request(api.replace("/api/v1", "") + "/metrics", headers={"Authorization": "Bearer " + token})
metrics = urllib.request.urlopen(r).read().decode()
print("server checkpoints: " + ", ".join(l for l in metrics.splitlines() if l.startswith(("vvt_database_checkpoint", "vvt_database_size"))))
# Did the fleet keep real time? An experiment lasts settle + record = DURATION + 0.5 s of bench
# time; its wall time (started_at to finished_at, as the server stored them) is longer when the
# benches miss deadlines.
from datetime import datetime
def at(t): return datetime.fromisoformat(t.replace("Z", "+00:00")).timestamp()
walls = sorted(at(e["finished_at"]) - at(e["started_at"]) for e in exps
               if e["status"] == "complete" and e["started_at"] and e["finished_at"])
if walls:
    print(f"experiment wall time for {duration + 0.5:.1f} s of bench time: median {walls[len(walls)//2]:.1f} s, "
          f"max {walls[-1]:.1f} s")
print(f"agent loop jitter: p99 median over benches {sorted(p99s)[len(p99s)//2]:.0f} us, "
      f"worst p99 {max(p99s):.0f} us, max {max(maxs):.0f} us; overruns {sum(l['overruns'] for l in loops)} "
      f"in {sum(l['ticks'] for l in loops)} ticks; exec mean {sum(l['exec_mean_us'] for l in loops)/len(loops):.1f} us")
PY
if [ -e "$work/v.db" ]; then
  echo "server SQLite at the end: db $(du -h "$work/v.db" | cut -f1), WAL $(du -h "$work/v.db-wal" | cut -f1)"
fi
ticks1=$(awk '{print $14+$15}' "/proc/$server_pid/stat")
pg_ticks1=$(pg_ticks)
agent_ticks1=$(awk '{print $14+$15}' "/proc/$agent_pid/stat")
t1=$(date +%s.%N)
hz=$(getconf CLK_TCK)
echo "storage: ${FLEET_DB:-sqlite}"
python3 -c "print(f'server CPU {100*($ticks1-$ticks0)/$hz/($t1-$t0):.0f} %, PostgreSQL processes CPU {100*($pg_ticks1-$pg_ticks0)/$hz/($t1-$t0):.0f} %, agent CPU {100*($agent_ticks1-$agent_ticks0)/$hz/($t1-$t0):.0f} % of one core over {$t1-$t0:.0f} s')"
grep -o 'on [0-9]* loop thread(s)' "$work/agent.log" | head -1 | sed 's/^/agent: benches /'
echo "machine: $(nproc) cores, load average before $load0, after $(cut -d' ' -f1-3 /proc/loadavg)"
