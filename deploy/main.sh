#!/usr/bin/env bash
# The main job: installs what it needs, builds the release binaries, starts vvt-server with an
# embedded SQLite file (var/vvtlab.db) and the dashboard, connects three simulated benches
# (vvt-agent --driver sim at 1000, 1500 and 1800 rpm; accelerated x20, or --realtime), and runs the
# paper's campaign through them with `vvtctl campaign` (api/campaign.md): PRBS identification on
# the benches, the model family and its nominal model, the engine-cycle mode removal, the PI
# baseline and the OCC designs (Eq. 29-31), their validation, deployment and step tests at the
# eight Table 3 operating points, and the comparison. Prints Table 3 as measured on the benches
# and the designs' sampled-loop analysis on the nominal model, writes the report to var/report/,
# and keeps serving until Ctrl-C (VVT_MAIN_ONESHOT=1 stops after the campaign).
# Environment: VVT_PORT (8080), VVT_ADMIN_TOKEN (random if unset), VVT_DB (var/vvtlab.db).
set -euo pipefail
cd "$(dirname "$0")/.."

speed=(--accelerated 20)
for arg in "$@"; do
  case $arg in
    --realtime) speed=(--realtime) ;;
    *) echo "usage: bash deploy/main.sh [--realtime]" >&2; exit 2 ;;
  esac
done

bash deploy/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target vvt-server vvtctl vvt-agent

bin=build/release/server
port=${VVT_PORT:-8080}
db=${VVT_DB:-var/vvtlab.db}
token=${VVT_ADMIN_TOKEN:-$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')}
mkdir -p "$(dirname "$db")" var
(umask 077 && printf '%s\n' "$token" >var/admin.token)  # a file, not an argument `ps` shows

"$bin/vvt-server" --bind 127.0.0.1 --port "$port" --db "$db" --web-root web --workers 2 \
  --admin-token-file var/admin.token >var/server.log 2>&1 &
server_pid=$!
agent_pids=()
stop_all() {
  kill "${agent_pids[@]}" 2>/dev/null || true
  kill "$server_pid" 2>/dev/null || true
  wait 2>/dev/null || true
}
trap stop_all EXIT
for _ in $(seq 1 100); do
  curl -fsS "http://127.0.0.1:$port/api/v1/health" >/dev/null 2>&1 && break
  kill -0 "$server_pid" 2>/dev/null || { cat var/server.log; exit 1; }
  sleep 0.1
done
export VVT_SERVER="http://127.0.0.1:$port" VVT_TOKEN="$token"
ctl() { "$bin/vvtctl" "$@"; }
ctl_get() { curl -fsS -H "Authorization: Bearer $token" "$VVT_SERVER$1"; }

echo "== vvt-server on $VVT_SERVER (database $db)"
# Three simulated benches, each with its agent. A bench kept from an earlier run gets a new agent
# token (tokens are shown only once). Tokens go to files so that they stay off `ps`.
mkdir -p var/agents
agent_pids=()
for rpm in 1000 1500 1800; do
  name="sim-$rpm"
  id=$(ctl benches list --limit 1000 | jq -r --arg n "$name" '.items[] | select(.name == $n) | .id')
  if [[ -z "$id" ]]; then
    ctl benches create --name "$name" --driver sim | jq -r .agent_token >"var/agents/$name.token"
  else
    curl -fsS -X POST -H "Authorization: Bearer $token" \
      "$VVT_SERVER/api/v1/benches/$id/token" | jq -r .agent_token >"var/agents/$name.token"
  fi
  chmod 600 "var/agents/$name.token"
  "$bin/../agent/vvt-agent" --server "ws://127.0.0.1:$port" --token-file "var/agents/$name.token" \
    --bench "$name" --driver sim --rpm "$rpm" --seed "$rpm" "${speed[@]}" \
    >"var/agents/$name.log" 2>&1 &
  agent_pids+=("$!")
done
for _ in $(seq 1 100); do
  n=$(ctl benches list --limit 1000 | jq '[.items[] | select(.name | startswith("sim-")) |
    select(.live.connected)] | length')
  [[ "$n" == 3 ]] && break
  sleep 0.1
done
echo "== 3 simulated benches connected (${speed[*]})"

# The campaign (vvtctl campaign, api/campaign.md): PRBS identification on the benches at 1000 rpm
# 45 psi and 1500 rpm 60 psi (the nominal model), the 4th-order models and their engine-cycle mode
# removal, the PI baseline and the OCC designs (Eq. 29-31), their pre-deploy validation on the
# family, deployment and 0 -> 20 -> 0 deg step tests of the PI and the dual-input OCC at the eight
# Table 3 operating points, and the comparison, stored on the server.
report_dir=var/report
ctl campaign --report "$report_dir" | tee var/campaign.txt
campaign=$(head -1 var/campaign.txt | awk '{print $2}')
family=$(ctl_get "/api/v1/campaigns/$campaign" | jq -r '.steps.family.result.family_id')
nominal=$(ctl_get "/api/v1/campaigns/$campaign" | jq -r '.steps.nominal.result.model_id')
declare -A designed
for name in pi single integrator dual_input; do
  designed[$name]=$(ctl_get "/api/v1/campaigns/$campaign" |
    jq -r --arg k "design:$name" '.steps[$k].result.controller_id')
done

printf '\n== the designs analysed on the nominal model %s (family %s; sampled loop, 20 deg step)\n' \
  "$nominal" "$family"
printf '%-12s %-7s %-7s %10s %10s %10s %10s %10s\n' design stable "bench" "OS lin" "OS bench" \
  "Ts bench" "Tr bench" "int|u|"
for name in pi single integrator dual_input; do
  controller=${designed[$name]}
  job=$(ctl jobs submit --kind analyze --model "$nominal" --controller "$controller" \
    --params '{"step":20,"sampled":true,"ratio":4,"quant":1,"u0":2.5}' --wait)
  ctl jobs get "$(jq -r .id <<<"$job")" | jq .result >"var/analysis-$name.json"
  # Stability of the linear loop and of the bench loop (cam phase every 20 ms, held: the spectral
  # radius over one measurement period), linear overshoot, then the sampled bench loop (5 ms
  # controller, 1 deg quantisation, 0-5 V): overshoot (deg), settling into +-1 deg (s), rise
  # 10-90 % (s).
  jq -r --arg n "$name" '.analysis as $a | def f: if . == null then "n/a" else (. * 1000 | round / 1000 | tostring) end;
      [$n, ($a.loop.stable | tostring), ($a.sampled.multirate.stable | tostring),
       ($a.step.metrics.overshoot_deg | f),
       ($a.sampled.metrics.overshoot_deg | f), ($a.sampled.metrics.settling_time_s | f),
       ($a.sampled.metrics.rise_time_10_90_s | f), ($a.sampled.metrics.effort.int_abs_u | f)] | @tsv' \
    "var/analysis-$name.json" |
    awk -F'\t' '{printf "%-12s %-7s %-7s %10s %10s %10s %10s %10s\n",$1,$2,$3,$4,$5,$6,$7,$8}'
done

echo
echo "== campaign $campaign done. Report: $report_dir/report.html (also report.json, table3.csv)"
echo "   Dashboard: $VVT_SERVER/   API: $VVT_SERVER/api/v1/openapi.yaml"
echo "   admin token: in var/admin.token"
if [[ "${VVT_MAIN_ONESHOT:-0}" == 1 ]]; then exit 0; fi
echo "   serving (with the three agents) until Ctrl-C"
wait "$server_pid"
