#!/usr/bin/env bash
# Loop jitter of one real-time bench agent while a fleet loads the machine. Starts one vvt-server
# (release build), a FLEET-bench vvt-agent --fleet-file at normal priority (every bench streaming
# a PRBS experiment for the whole run), and one single-bench `vvt-agent --realtime` (sim driver,
# its loop thread SCHED_FIFO with mlockall where permitted) that runs a PRBS experiment too. After
# DURATION seconds it reads the real-time bench's `live.status.loop` from GET /api/v1/benches/{id}
# (the agent's own statistics since it started, at most ~1 s old) and prints: ticks, jitter p99 and
# max (lateness of the tick start against its deadline), overruns, execution mean and max, whether
# realtime_priority took effect, the loop thread's page faults during the run, and the load
# average before and after. Every 60 s it prints the figures so far with the load, so that a late
# maximum can be placed in time. Where cyclictest (rt-tests) is installed it runs alongside for the
# same time at the same priority (SCHED_FIFO 80, mlockall) and period (5 ms): the wake-up latency
# of a thread that does nothing else, the platform's floor under the same load, printed with the
# same p99/max. Targets: p99 < 200 us, max < 1 ms.
# At the end it prints the server's write-ahead log size and checkpoint counts (/metrics).
# Usage: tests/bench/jitter_bench.sh [DURATION=600] [FLEET=200] [BUILD=build/release]
set -euo pipefail
cd "$(dirname "$0")/../.."
duration=${1:-600}
fleet=${2:-200}
build=${3:-build/release}
work=$(mktemp -d)
token=jitter-bench-admin-token-0123456789
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT
load0=$(cut -d' ' -f1-3 /proc/loadavg)

"$build/server/vvt-server" --port 0 --db "$work/v.db" --admin-token "$token" \
  --max-connections-per-client 4096 >"$work/server.log" 2>&1 &
for _ in $(seq 100); do grep -q listening "$work/server.log" && break; sleep 0.1; done
port=$(grep -o '127.0.0.1:[0-9]*' "$work/server.log" | head -1 | cut -d: -f2)
api="http://127.0.0.1:$port/api/v1"
auth=(-H "Authorization: Bearer $token" -H "Content-Type: application/json")
create() {
  curl -sf "${auth[@]}" -d "{\"name\":\"$1\"}" "$api/benches" |
    python3 -c 'import json,sys; b=json.load(sys.stdin); print(b["id"], b["name"], b["agent_token"])'
}

for i in $(seq "$fleet"); do create "fleet-$i"; done | cut -d' ' -f2- >"$work/fleet.txt"
read -r rt_id rt_name rt_token < <(create realtime)
# --realtime is the speed (200 Hz); only a single-bench agent asks for SCHED_FIFO, never a fleet.
"$build/agent/vvt-agent" --server "ws://127.0.0.1:$port" --fleet-file "$work/fleet.txt" \
  --realtime >"$work/fleet.log" 2>&1 &
"$build/agent/vvt-agent" --server "ws://127.0.0.1:$port" --token "$rt_token" --bench "$rt_name" \
  --realtime >"$work/rt.log" 2>&1 &
rt_pid=$!

python3 - "$api" "$token" "$rt_id" "$fleet" "$duration" "$rt_pid" "$work" <<'PY'
import json, shutil, subprocess, sys, time, urllib.request
api, token, rt, fleet, duration, pid, work = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5]), sys.argv[6], sys.argv[7]
def call(path, body=None):
    r = urllib.request.Request(api + path, headers={"Authorization": "Bearer " + token,
                                                    "Content-Type": "application/json"},
                               data=None if body is None else json.dumps(body).encode())
    return json.load(urllib.request.urlopen(r))
def connected():
    n, offset = 0, 0
    while True:
        page = call(f"/benches?limit=1000&offset={offset}")["items"]
        n += sum(b["live"]["connected"] for b in page)
        offset += len(page)
        if len(page) < 1000: return n
deadline = time.time() + 120
while connected() < fleet + 1:
    if time.time() > deadline: sys.exit("not every bench connected")
    time.sleep(0.2)
started = time.time()
def loop_thread_faults():  # minor faults of the SCHED_FIFO thread (the control loop)
    import glob
    for task in glob.glob(f"/proc/{pid}/task/*"):
        if int(open(f"{task}/stat").read().rsplit(")", 1)[1].split()[38]) == 1:  # policy FIFO
            return int(open(f"{task}/stat").read().rsplit(")", 1)[1].split()[7])
    return None
faults0 = loop_thread_faults()
cyclic = None
if shutil.which("cyclictest"):
    cyclic = subprocess.Popen(["cyclictest", "-m", "-p", "80", "-i", "5000", "-t", "1", "-q",
                               "-D", str(int(duration)), "-h", "20000"],
                              stdout=open(f"{work}/cyclictest.txt", "w"), stderr=subprocess.STDOUT)
plan = {"plan": {"kind": "prbs_id", "prbs_order": 13, "settle_s": 0.5,
                 "duration_s": duration + 30}, "seed": 1}
for b in list(range(1, fleet + 1)) + [rt]:
    call(f"/benches/{b}/experiments", plan)
def loop():
    live = call(f"/benches/{rt}")["live"]
    return live["status"]["loop"], live["status"]["realtime_priority"]
next_report = started + 60
while time.time() < started + duration:
    time.sleep(min(5.0, max(0.1, started + duration - time.time())))
    if time.time() >= next_report:
        l, _ = loop()
        load = open("/proc/loadavg").read().split()[0]
        print(f"  {time.time() - started:4.0f} s: {l['ticks']} ticks, p99 {l['jitter_p99_us']:.0f} us, "
              f"max {l['jitter_max_us']:.0f} us, overruns {l['overruns']}, "
              f"exec max {l['exec_max_us']:.0f} us, load {load}", flush=True)
        next_report += 60
l, rt_prio = loop()
faults1 = loop_thread_faults()
if cyclic: cyclic.wait()
print(f"real-time bench over {time.time() - started:.0f} s with {fleet} fleet benches streaming: "
      f"{l['ticks']} ticks, jitter p99 {l['jitter_p99_us']:.0f} us, max {l['jitter_max_us']:.0f} us, "
      f"overruns {l['overruns']}, exec mean {l['exec_mean_us']:.1f} us, max {l['exec_max_us']:.0f} us, "
      f"realtime_priority {str(rt_prio).lower()}")
print(f"loop thread minor page faults during the run: "
      f"{'n/a (no SCHED_FIFO thread)' if faults0 is None else faults1 - faults0}")
exps = call(f"/experiments?limit=1000")["items"]
print(f"experiments still running at the end: {sum(e['status'] == 'running' for e in exps)} of "
      f"{len(exps)}; ended otherwise: {[(e['id'], e['status']) for e in exps if e['status'] != 'running'][:5]}")
PY
grep -m1 -i 'warning' "$work/rt.log" || true
echo "server WAL at the end $(du -h "$work/v.db-wal" | cut -f1); $(curl -sf "http://127.0.0.1:$port/metrics" |
  grep '^vvt_database_checkpoint' | tr '\n' ' ')"
if [ -s "$work/cyclictest.txt" ]; then
  python3 - "$work/cyclictest.txt" <<'PY'
import sys
rows = [l.split() for l in open(sys.argv[1]) if l[:1].isdigit()]
hist = [(int(us), int(n)) for us, n in rows if int(n) > 0]
total = sum(n for _, n in hist)
seen, p99 = 0, None
for us, n in hist:
    seen += n
    if p99 is None and seen * 100 >= total * 99: p99 = us
mx = [l for l in open(sys.argv[1]) if l.startswith("# Max Latencies")]
over = [l for l in open(sys.argv[1]) if l.startswith("# Histogram Overflows")]
print(f"cyclictest alongside (SCHED_FIFO 80, 5 ms): {total} wake-ups, p99 {p99} us, "
      f"max {int(mx[0].split(':')[1])} us, beyond 20 ms {int(over[0].split(':')[1])}")
PY
fi
echo "machine: $(nproc) cores, load average before $load0, after $(cut -d' ' -f1-3 /proc/loadavg)"
