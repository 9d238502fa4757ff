#!/usr/bin/env bash
# Browser tests of the dashboard: playwright-core drives Debian's chromium (headless, --no-sandbox
# as root) against a real vvt-server (VVT_SERVER_BIN, default the release build) on a free loopback
# port with a temporary database, and real bench agents (VVT_AGENT_BIN, default the release
# vvt-agent) for the live tests and the campaign (with VVT_CTL_BIN, default the release
# vvtctl). Screenshots and metrics go to build/web-artifacts/.
# Usage: bash tests/web/run.sh   (after deploy/install-deps.sh and the release build)
set -euo pipefail
cd "$(dirname "$0")/../.."
export VVT_SERVER_BIN=${VVT_SERVER_BIN:-build/release/server/vvt-server}
export VVT_AGENT_BIN=${VVT_AGENT_BIN:-build/release/agent/vvt-agent}
# vvtctl: simulated data for the engine-cycle test, and `vvtctl campaign` for the Comparison view's
# real campaign (both tests are skipped without it; the campaign test also without its verb).
export VVT_CTL_BIN=${VVT_CTL_BIN:-build/release/server/vvtctl}
[[ -x "$VVT_SERVER_BIN" ]] || { echo "tests/web: no server binary at $VVT_SERVER_BIN" >&2; exit 1; }
[[ -x "$VVT_AGENT_BIN" ]] || { echo "tests/web: no bench agent at $VVT_AGENT_BIN (the live-bench tests need it)" >&2; exit 1; }
command -v "${CHROMIUM:-/usr/bin/chromium}" >/dev/null || { echo "tests/web: chromium is not installed (deploy/install-deps.sh)" >&2; exit 1; }
# node_modules from the lockfile (npm ci also copies uPlot into web/vendor/). A symlinked
# node_modules is another tree's install (a git worktree sharing it): npm ci would empty that
# tree through the link, so it is used as it is and only web/vendor/ is refreshed from it.
if [[ -L node_modules ]]; then
  [[ -f web/vendor/uPlot.esm.js ]] || npm run --silent postinstall
elif [[ ! -f node_modules/.package-lock.json || package-lock.json -nt node_modules/.package-lock.json ||
  ! -f web/vendor/uPlot.esm.js ]]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
mkdir -p build/web-artifacts
# ~60-90 s on this 2-core machine; the limit leaves room for a machine loaded by other builds.
timeout --foreground "${VVT_WEB_TIMEOUT_S:-300}" \
  node --test --test-concurrency=1 --test-reporter=spec tests/web/dashboard.test.mjs
echo "tests/web: screenshots and metrics.json in build/web-artifacts/"
