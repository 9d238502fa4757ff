#!/usr/bin/env bash
# The whole test suite: installs what it needs, builds everything once with ASan + UBSan (-O1,
# assertions on, warnings as errors), runs every test against the instrumented binaries (unit,
# command-line, and integration tests with real vvt-server processes), then compiles the release
# binaries that deploy/main.sh runs, so that optimiser-only warnings fail here too, and with them
# the dashboard in a real browser and the compose deployment on a real Docker engine.
# Usage: bash deploy/test.sh   (from anywhere; prints a per-stage time summary at the end)
set -euo pipefail
cd "$(dirname "$0")/.."
source deploy/stages.sh
jobs=$(nproc)

stage "install (apt)" bash deploy/install-deps.sh
stage "tests (api: OpenAPI 3.1 validator)" bash tests/api/run.sh
stage "configure (asan)" cmake --preset asan
stage "build (asan: everything)" cmake --build --preset asan -j "$jobs"
stage "tests (asan: unit, cli, integration)" ctest --preset asan -j "$jobs"
stage "configure (release)" cmake --preset release
stage "build (release: vvt-server, vvtctl, vvt-agent, vvt-bench-peer)" \
  cmake --build --preset release -j "$jobs" --target vvt-server vvtctl vvt-agent vvt-bench-peer
stage "tests (browser: dashboard)" bash tests/web/run.sh
stage "tests (compose: real Docker engine)" bash tests/compose/run.sh build/release
if command -v ccache >/dev/null; then ccache --show-stats | grep -E 'Hits|Misses' || true; fi
[[ -n "${VVT_STAGES_NESTED:-}" ]] || stage_summary
