#!/usr/bin/env bash
# Installs the Debian 12 packages vvtlab needs to build, test and run. Idempotent; run as root
# (or with sudo available). Skips apt entirely when everything is already installed.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git ca-certificates
  libeigen3-dev nlohmann-json3-dev libboost-dev libboost-system-dev libsqlite3-dev sqlite3 libssl-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  clang-format curl jq
)
if [[ "${VVT_WITH_BROWSER:-0}" == 1 ]]; then packages+=(chromium nodejs npm); fi
if [[ "${VVT_WITH_OCTAVE:-0}" == 1 ]]; then packages+=(octave octave-control); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) != 0 ]]; then sudo_cmd=(sudo); fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
