#!/usr/bin/env bash
# The main job: installs what it needs, builds the release binaries, starts vvt-server with an
# embedded SQLite file (var/vvtlab.db) and the dashboard, and runs the paper's campaign against it
# through the public REST API:
#   1. closed-loop PRBS experiments on the simulated phaser at 1000 and 1500 rpm, 60 psi
#      (P gain 0.1 V/deg, inverse PRBS order 13, 14 +- 12 deg, 5 ms input, cam phase 4x per cycle);
#   2. q-Markov Cover identification of each into one model family, 1500 rpm as the nominal model,
#      and the 4th-order model with the engine-cycle mode, which is then removed (paper §4);
#   3. the PI baseline (Eq. 26) and the three OCC designs (Eq. 29-31) on the nominal model;
#   4. closed-loop analysis of each on the nominal model (sampled bench loop, 20 deg step);
# then prints a summary and keeps serving until Ctrl-C (VVT_MAIN_ONESHOT=1 stops after the campaign).
# Environment: VVT_PORT (8080), VVT_ADMIN_TOKEN (random if unset), VVT_DB (var/vvtlab.db).
set -euo pipefail
cd "$(dirname "$0")/.."

bash deploy/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target vvt-server vvtctl

bin=build/release/server
port=${VVT_PORT:-8080}
db=${VVT_DB:-var/vvtlab.db}
token=${VVT_ADMIN_TOKEN:-$(od -An -N16 -tx1 /dev/urandom | tr -d ' \n')}
mkdir -p "$(dirname "$db")" var

"$bin/vvt-server" --bind 127.0.0.1 --port "$port" --db "$db" --web-root web --workers 2 \
  --admin-token "$token" >var/server.log 2>&1 &
server_pid=$!
trap 'kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do
  curl -fsS "http://127.0.0.1:$port/api/v1/health" >/dev/null 2>&1 && break
  kill -0 "$server_pid" 2>/dev/null || { cat var/server.log; exit 1; }
  sleep 0.1
done
export VVT_SERVER="http://127.0.0.1:$port" VVT_TOKEN="$token"
ctl() { "$bin/vvtctl" "$@"; }

echo "== vvt-server on $VVT_SERVER (database $db)"
# One family per campaign run (family names are unique, and the database keeps earlier runs).
campaign=$(date -u +%Y-%m-%dT%H:%M:%SZ)
family=$(ctl families create --name "simulated phaser, 60 psi, campaign $campaign" | jq -r .id)
declare -A model
for rpm in 1000 1500; do
  csv="var/prbs-${rpm}rpm.csv"
  ctl simulate --plan prbs_id --kp 0.1 --prbs-order 13 --amplitude 12 --nominal 14 --periods 1 \
    --settle 2 --rpm "$rpm" --oil-psi 60 --seed "$rpm" >"$csv"
  experiment=$(ctl experiments import "$csv" --name "PRBS $rpm rpm 60 psi" | jq -r .id)
  job=$(ctl jobs submit --kind identify --experiment "$experiment" --family "$family" \
    --params '{"order":2}' --wait)
  model[$rpm]=$(jq -r .result.model_id <<<"$job")
  echo "-- $rpm rpm: experiment $experiment -> model ${model[$rpm]}:" \
    "$(ctl models get "${model[$rpm]}" | jq -c '{tf: .continuous.tf, order, q, fit: .fit}')"
  # As in the paper: the 4th-order model (output covariances from the data) carries the
  # engine-cycle mode at rpm/120 Hz; removing that pair gives a 2nd-order plant like the one above.
  cycle_hz=$(awk -v r="$rpm" 'BEGIN { printf "%.4f", r / 120 }')
  job=$(ctl jobs submit --kind identify --experiment "$experiment" --wait \
    --params "{\"order\":4,\"covariance\":\"data\",\"remove_mode_hz\":$cycle_hz}")
  echo "   4th order, data covariances: $(ctl models get "$(jq -r .result.model_id <<<"$job")" |
    jq -c '{residual_resonance, removed_mode_hz, tf_after_removal: .continuous.tf}')"
done
ctl families nominal "$family" --model "${model[1500]}" >/dev/null
nominal=${model[1500]}

printf '\n== designs on the nominal model %s, analysed on it (sampled loop, 20 deg step)\n' "$nominal"
printf '%-12s %-7s %-7s %10s %10s %10s %10s %10s\n' design stable "bench" "OS lin" "OS bench" \
  "Ts bench" "Tr bench" "int|u|"
for spec in 'pi|{"variant":"pi"}' \
  'single|{"variant":"single","domain":"continuous","wp":1,"v":0.01,"r":[1],"ybar":50}' \
  'integrator|{"variant":"integrator","domain":"continuous","wp":1,"v":0.01,"r":[1],"ybar":10}' \
  'dual_input|{"variant":"dual_input","domain":"continuous","wp":1,"v":0.01,"r":[1,20],"ybar":200}'; do
  name=${spec%%|*}
  job=$(ctl jobs submit --kind design --model "$nominal" --params "${spec#*|}" --wait)
  controller=$(jq -r .result.controller_id <<<"$job")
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
echo "== campaign done. Dashboard: $VVT_SERVER/   API: $VVT_SERVER/api/v1/openapi.yaml"
echo "   admin token: $token"
if [[ "${VVT_MAIN_ONESHOT:-0}" == 1 ]]; then exit 0; fi
echo "   serving until Ctrl-C"
wait "$server_pid"
