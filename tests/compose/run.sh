#!/usr/bin/env bash
# The compose integration test: deploy/docker-compose.yml with a real Docker engine, against the
# published port. The last stage of deploy/test.sh, after the release build and the browser tests.
#   1. starts an engine when none answers (deploy/docker/engine.sh: installs docker.io,
#      docker-compose, debootstrap when missing); SKIPS, with exit 0, only when no engine can run
#      on this machine (not root, no overlayfs/namespaces/cgroups);
#   2. makes the Debian base images (deploy/docker/base-images.sh, cached) and the runtime image
#      from the release binaries already built (deploy/Dockerfile.prebuilt: no C++ compiled here);
#   3. brings the stack up (server, provision, three simulated agents) and waits until the server
#      is healthy and the three benches are connected;
#   4. runs the campaign at one operating point through the published port (VVT_COMPOSE_CAMPAIGN=0
#      leaves it out) and checks its report;
#   5. starts a PRBS experiment on the 1500 rpm bench, restarts the server container in the middle
#      of it, and checks that no sample was lost or duplicated: the experiment completes, its
#      tick_count and measurement_count are those of the record, the record's checksum computed
#      here equals the one the agent reported, and the record is sample for sample what
#      `vvtctl simulate` gives for the same plan, operating point and seed;
#   6. stops the stack (every container must exit 0 on SIGTERM) and removes it with `down -v`.
# Whatever happens, the stack, its volumes, the test image and the engine it started are removed
# (the engine's data root, with the cached base images, stays for the next run).
# Usage: bash tests/compose/run.sh [RELEASE_DIR]   (or VVT_RELEASE_DIR; default build/release:
#        server/vvt-server, server/vvtctl, agent/vvt-agent). Prints the time of each step.
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD
# shellcheck source=deploy/stages.sh
source deploy/stages.sh

# The campaign step (api/campaign.md); the server restart below runs either way.
campaign_enabled=${VVT_COMPOSE_CAMPAIGN:-1}

bin=$(cd "${1:-${VVT_RELEASE_DIR:-build/release}}" && pwd)
ctl=$bin/server/vvtctl
project=vvtlab-test-$$
image=vvtlab:compose-test-$$
tmp=$(mktemp -d -t vvt-compose.XXXXXX)
docker=$(if [[ -x /usr/bin/docker ]]; then echo /usr/bin/docker; else command -v docker || true; fi)
started_engine=0
stack_up=0
current_step=""
step_start=""
rootfs_pid=""
log() { echo "compose test: $*"; }
fail() {
  echo "compose test: FAILED: $*" >&2
  exit 1
}
dc() { docker-compose -p "$project" -f "$repo/deploy/docker-compose.yml" "$@"; }

cleanup() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  if [[ -n $current_step ]]; then record_step "failed ($rc)"; fi
  if [[ -n $rootfs_pid ]]; then kill -- "-$rootfs_pid" 2>/dev/null; fi
  if ((stack_up)); then
    if ((rc != 0)); then
      echo "== compose logs (last 40 lines per service)" >&2
      dc ps >&2
      dc logs --no-color --tail 40 >&2
    fi
    dc down -v --remove-orphans -t 20 >/dev/null 2>&1 || echo "compose test: down -v failed" >&2
  fi
  if [[ -n ${DOCKER_HOST:-} && -n $docker ]] && "$docker" version >/dev/null 2>&1; then
    "$docker" image rm -f "$image" >/dev/null 2>&1
  fi
  if ((started_engine)); then bash deploy/docker/engine.sh stop; fi
  rm -rf "$tmp"
  if ((rc != 0 && VVT_STAGE_DEPTH == 0)); then stage_summary; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# step NAME FUNCTION: runs FUNCTION in this shell (so that set -e holds inside it, which it would
# not under deploy/stages.sh's `stage`) and logs its time to the same stage log, one level deeper
# than the caller; a step that fails is logged by cleanup.
record_step() { # STATUS
  awk -v n="$current_step" -v d="$VVT_STAGE_DEPTH" -v a="$step_start" -v b="$EPOCHREALTIME" -v s="$1" \
    'BEGIN { printf "%s\t%s\t%.1f\t%s\n", d, n, b - a, s }' >>"$VVT_STAGE_LOG"
}
step() {
  current_step=$1
  step_start=$EPOCHREALTIME
  echo "== $1"
  "$2"
  record_step ok
  current_step=""
}

# wait_for WHAT SECONDS COMMAND...: polls COMMAND every 0.5 s.
wait_for() {
  local what=$1 deadline=$((SECONDS + $2))
  shift 2
  until "$@"; do
    ((SECONDS < deadline)) || fail "timed out waiting for $what"
    sleep 0.5
  done
}

# ---- 1. engine --------------------------------------------------------------------------------
step_engine() {
  # On a fresh machine the base rootfs (debootstrap, minutes) is made while the engine is being
  # installed: debootstrap first, then the rest in the background of it.
  local apt_update=1
  if [[ $(id -u) == 0 ]] && ! command -v debootstrap >/dev/null; then
    bash deploy/docker/engine.sh install debootstrap
    apt_update=0
  fi
  if [[ $(id -u) == 0 ]] && command -v debootstrap >/dev/null; then
    # A process group of its own, so that cleanup can stop all of it.
    setsid -w nice -n 10 bash deploy/docker/base-images.sh --rootfs >"$tmp/rootfs.log" 2>&1 &
    rootfs_pid=$!
  fi
  if bash deploy/docker/engine.sh status >/dev/null 2>&1; then
    DOCKER_HOST=$(bash deploy/docker/engine.sh status)
  else
    local rc=0
    DOCKER_HOST=$(VVT_APT_UPDATE=$apt_update bash deploy/docker/engine.sh start) || rc=$?
    if ((rc == 2)); then
      log "SKIPPED: no Docker engine can run on this machine (the reason is above); nothing was tested"
      trap - EXIT
      if [[ -n $rootfs_pid ]]; then kill -- "-$rootfs_pid" 2>/dev/null || true; fi
      rm -rf "$tmp"
      exit 0
    fi
    ((rc == 0)) || fail "the Docker engine did not start (engine.sh start: $rc)"
    started_engine=1
  fi
  export DOCKER_HOST
  docker=$(if [[ -x /usr/bin/docker ]]; then echo /usr/bin/docker; else command -v docker; fi)
  log "engine $("$docker" version --format '{{.Server.Version}}') on $DOCKER_HOST"
  if [[ -n $rootfs_pid ]]; then
    local rc=0
    wait "$rootfs_pid" || rc=$?
    rootfs_pid=""
    cat "$tmp/rootfs.log"
    ((rc == 0)) || fail "the base rootfs was not made (base-images.sh --rootfs: $rc)"
  fi
}

# ---- 2. images --------------------------------------------------------------------------------
step_images() {
  nice -n 10 bash deploy/docker/base-images.sh slim
  nice -n 10 bash deploy/docker/build-prebuilt.sh "$bin" "$image"
}

# ---- 3. stack ---------------------------------------------------------------------------------
step_up() {
  # The admin token, as a file the server (uid 10001 in the image) can read and nobody else.
  token=$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')
  (umask 077 && printf '%s\n' "$token" >"$tmp/admin-token")
  chown 10001:10001 "$tmp/admin-token" 2>/dev/null || chmod 0644 "$tmp/admin-token"
  # A free port, fixed for the whole test: with port 0 the engine would pick a new one at the
  # restart, and a client's URL must survive that.
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export VVT_ADMIN_TOKEN_FILE=$tmp/admin-token VVT_IMAGE=$image VVT_HOST_PORT=$port
  stack_up=1
  dc up -d --no-build
  [[ $(dc port server 8080) == "127.0.0.1:$port" ]] || fail "the server is not published on 127.0.0.1:$port"
  export VVT_SERVER=http://127.0.0.1:$port VVT_TOKEN=$token
  log "server published on $VVT_SERVER"
}

healthy() { "$ctl" health >/dev/null 2>&1; }
benches_connected() {
  local n
  n=$("$ctl" benches list | jq '[.items[] | select(.live.connected)] | length') || return 1
  [[ $n == 3 ]]
}
step_ready() {
  wait_for "the server's health" 60 healthy
  wait_for "3 connected benches" 90 benches_connected
  "$ctl" benches list | jq -r '.items[] | "  bench \(.id) \(.name): \(.live.status.operating_point.rpm) rpm, connected \(.live.connected)"'
  # The dashboard is served, with its vendored plot library.
  # (Output captured before grep -q: under pipefail, a writer that grep stops early fails.)
  local page
  page=$(curl -fsS "$VVT_SERVER/") || fail "GET / failed"
  grep -qi '<html' <<<"$page" || fail "the dashboard is not served at /"
  curl -fsS -o /dev/null "$VVT_SERVER/vendor/uPlot.esm.js" || fail "web/vendor/uPlot.esm.js is not served"
  # The admin token is on no command line and in no container's configuration.
  local ids seen
  mapfile -t ids < <(dc ps -q)
  seen=$(dc top && "$docker" inspect "${ids[@]}") || fail "cannot list the containers' processes"
  if grep -qF "$token" <<<"$seen"; then
    fail "the admin token shows in a command line or a container's configuration"
  fi
}

# ---- 4. the campaign (api/campaign.md) --------------------------------------------------------
# One operating point against the published port; the report
# (HTML with inline SVG, JSON, CSV) is checked for Table 3's row and for external assets.
run_campaign() {
  local report=$tmp/report
  "$ctl" campaign --points 1500:60 --report "$report"
  local html json
  html=$(find "$report" -name '*.html' | head -1)
  json=$(grep -l '"table3"' "$report"/*.json 2>/dev/null | head -1)
  [[ -n $html && -n $json ]] || fail "the report in $report lacks its HTML or JSON"
  compgen -G "$report/*.csv" >/dev/null || fail "the report in $report has no CSV"
  grep -q '<svg' "$html" || fail "the HTML report has no inline SVG plot"
  if grep -Eq '(src|href)="(https?:)?//' "$html"; then fail "the HTML report loads external assets"; fi
  jq -e '.table3.rows | length == 1 and (.[0] | .rpm == 1500 and .oil_psi == 60
           and .pi.experiment_id != null and .occ.experiment_id != null)' "$json" >/dev/null ||
    fail "Table 3 of the report is not one row at 1500 rpm / 60 psi with PI and OCC step tests"
  jq -e '[.designs[].label] | sort == ["dual_input", "integrator", "pi", "single"]' "$json" \
    >/dev/null || fail "the report lacks one of the four designs"
  log "campaign report: $(jq -c '.table3.rows[0] | {rpm, oil_psi, pi: .pi.advance, occ: .occ.advance}' "$json")"
}

# ---- 5. a server restart in the middle of an experiment ---------------------------------------
# The checksum of api::agent::SampleChecksum (FNV-1a over the little-endian bytes of r, u per tick
# and y_time, y per measurement), computed independently from GET /experiments/{id}/samples.
checksum() {
  python3 -c '
import json, struct, sys
s = json.load(sys.stdin)
def mix(h, x):
    for b in struct.pack("<d", float(x)):
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h
t = m = 14695981039346656037
for r, u in zip(s["r"], s["u"]):
    t = mix(mix(t, r), u)
for yt, y in zip(s["y_time"], s["y"]):
    m = mix(mix(m, yt), y)
print("%016x:%016x %d %d" % (t, m, len(s["r"]), len(s["y"])))'
}
experiment_field() { "$ctl" experiments get "$experiment" | jq -r "$1"; }
bench_progress() { "$ctl" benches get "$bench" | jq -r '.live.status.progress // 0'; }
progressed() { awk -v p="$(bench_progress)" 'BEGIN { exit !(p >= 0.15) }'; }
experiment_finished() {
  local status
  status=$(experiment_field .status) && [[ -n $status && $status != running ]]
}

step_restart() {
  # PRBS order 13, one period: 16,382 ticks (82 s of bench time, ~8 s at the agents' x10).
  local plan=$tmp/plan.json
  echo '{"kind": "prbs_id", "kp": 0.1, "prbs_order": 13, "amplitude_deg": 12, "nominal_deg": 14,
         "periods": 1, "settle_s": 1}' >"$plan"
  bench=$("$ctl" benches list | jq -r '.items[] | select(.name == "bench-1500") | .id')
  experiment=$("$ctl" experiments start --bench "$bench" --plan "$plan" --seed 7 \
    --name "compose: server restarted mid-experiment" | jq -r .id)
  wait_for "the experiment to get under way" 60 progressed
  local before
  before=$(bench_progress)
  [[ $(experiment_field .status) == running ]] || fail "the experiment ended before the restart"
  awk -v p="$before" 'BEGIN { exit !(p < 1) }' || fail "the experiment ended before the restart"
  local started
  started=$("$docker" inspect -f '{{.State.StartedAt}}' "$(dc ps -q server)")
  log "experiment $experiment on bench $bench at progress $before: restarting the server"
  dc restart -t 20 server
  [[ $("$docker" inspect -f '{{.State.StartedAt}}' "$(dc ps -q server)") != "$started" ]] ||
    fail "the server container was not restarted"
  wait_for "the server's health after the restart" 60 healthy
  grep -Eq ' info stopped( |$)' <<<"$(dc logs --no-color server)" ||
    fail "the server did not stop cleanly on SIGTERM"
  wait_for "experiment $experiment to finish" 240 experiment_finished
  local e
  e=$("$ctl" experiments get "$experiment")
  [[ $(jq -r .status <<<"$e") == complete ]] || fail "experiment $experiment: $(jq -c '{status, error}' <<<"$e")"

  # The agent lost its link and connected again (what it had not had acknowledged, it resent).
  local resumed
  resumed=$(dc logs --no-color agent-1500 | grep -o 'resuming after seq [0-9]* ([0-9]* to resend)' |
    tail -1)
  [[ $(dc logs --no-color agent-1500 | grep -c 'connected as bench') -ge 2 ]] ||
    fail "the 1500 rpm agent did not connect again after the restart"

  # Every sample exactly once: the stored record against the agent's own count and checksum.
  local sum ticks measurements
  read -r sum ticks measurements < <("$ctl" experiments export "$experiment" --format json | checksum)
  [[ $sum == "$(jq -r .agent_checksum <<<"$e")" ]] ||
    fail "stored samples ($sum) differ from what the agent recorded ($(jq -r .agent_checksum <<<"$e"))"
  [[ $ticks == "$(jq -r .tick_count <<<"$e")" && $measurements == "$(jq -r .measurement_count <<<"$e")" ]] ||
    fail "record has $ticks ticks / $measurements measurements, the experiment says $(jq -c '{tick_count, measurement_count}' <<<"$e")"
  # ... and against the offline simulation of the same plan, operating point and seed.
  "$ctl" simulate --plan prbs_id --kp 0.1 --prbs-order 13 --amplitude 12 --nominal 14 --periods 1 \
    --settle 1 --rpm 1500 --oil-psi 60 --seed 7 | grep -v '^#' >"$tmp/simulated.csv"
  "$ctl" experiments export "$experiment" --format csv | grep -v '^#' >"$tmp/stored.csv"
  cmp -s "$tmp/simulated.csv" "$tmp/stored.csv" ||
    fail "the stored record differs from vvtctl simulate: $(diff "$tmp/simulated.csv" "$tmp/stored.csv" | head -3 | tr '\n' ' ')"
  [[ $ticks == $(($(wc -l <"$tmp/simulated.csv") - 1)) ]] || fail "tick count differs from the simulation"
  log "experiment $experiment complete across the restart: $ticks ticks, $measurements measurements," \
    "checksum $sum = the agent's, identical to vvtctl simulate; the agent reconnected, $resumed"
}

# ---- 6. stop and remove -----------------------------------------------------------------------
step_down() {
  dc stop -t 20
  local c bad=""
  for c in $(dc ps -q); do
    bad+=$("$docker" inspect -f '{{if ne .State.ExitCode 0}}{{.Name}} exited {{.State.ExitCode}} {{end}}' "$c")
  done
  [[ -z $bad ]] || fail "not every container stopped cleanly on SIGTERM: $bad"
  dc down -v --remove-orphans
  stack_up=0
  [[ -z $("$docker" volume ls -q --filter "label=com.docker.compose.project=$project") ]] ||
    fail "volumes of $project are left"
  # The test image goes; the base images stay for the next run.
  "$docker" image rm -f "$image" >/dev/null
}

step_engine_stop() {
  bash deploy/docker/engine.sh stop
  started_engine=0
}

[[ -x $ctl && -x $bin/server/vvt-server && -x $bin/agent/vvt-agent ]] ||
  fail "release binaries missing in $bin (build them first: cmake --build --preset release)"
for tool in jq curl; do command -v "$tool" >/dev/null || fail "$tool is needed"; done
step "compose: engine (+ base rootfs)" step_engine
# (python3, for the checksum, comes with docker-compose at the latest.)
command -v python3 >/dev/null || fail "python3 is needed"
step "compose: base image + runtime image" step_images
step "compose: stack up" step_up
step "compose: healthy, 3 benches connected" step_ready
if [[ $campaign_enabled == 1 ]]; then
  step "compose: campaign (1500 rpm, 60 psi)" run_campaign
fi
step "compose: server restart mid-experiment" step_restart
step "compose: stop (SIGTERM) + down -v" step_down
if ((started_engine)); then
  step "compose: engine stop + clean-up" step_engine_stop
fi
log "passed"
((VVT_STAGE_DEPTH > 0)) || stage_summary
