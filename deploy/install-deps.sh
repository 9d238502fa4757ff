#!/usr/bin/env bash
# Installs the Debian 12 packages vvtlab needs to build, test and run. Idempotent; run as root
# (or with sudo available). Skips apt entirely when everything is already installed.
set -euo pipefail

# postgresql: the tests of the PostgreSQL backend start a private server from its binaries
# (tests/support/postgres_server.cpp); the cluster the package itself sets up is not used.
packages=(
  build-essential cmake ninja-build ccache pkg-config git ca-certificates
  libeigen3-dev nlohmann-json3-dev libboost-dev libboost-system-dev libsqlite3-dev sqlite3 libssl-dev
  libspdlog-dev
  libpq-dev postgresql
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  clang-format curl jq
)
if [[ "${VVT_WITH_BROWSER:-0}" == 1 ]]; then packages+=(chromium nodejs npm); fi
if [[ "${VVT_WITH_OCTAVE:-0}" == 1 ]]; then packages+=(octave octave-control); fi
# The dashboard's browser tests (tests/web/) drive Debian's chromium with playwright-core from npm;
# Node and npm come from Debian unless some npm is installed already.
packages+=(chromium)
command -v npm >/dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
else
  sudo_cmd=()
  if [[ $(id -u) != 0 ]]; then sudo_cmd=(sudo); fi
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  echo "install-deps: done"
fi

# The dashboard's npm packages, exactly as package-lock.json pins them (uPlot, served from
# web/vendor/, which npm's postinstall copies; playwright-core and axe for tests/web/). Skipped
# when node_modules already matches the lockfile and web/vendor/ is there.
cd "$(dirname "$0")/.."
if [[ ! -f node_modules/.package-lock.json || package-lock.json -nt node_modules/.package-lock.json ||
  ! -f web/vendor/uPlot.esm.js ]]; then
  echo "install-deps: npm ci"
  npm ci --no-audit --no-fund --loglevel=error
else
  echo "install-deps: node_modules up to date"
fi
