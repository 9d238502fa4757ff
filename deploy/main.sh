#!/usr/bin/env bash
# The main job. For now (until the server lands): installs what it needs, builds the release
# binaries and identifies the bundled example experiment, printing the open-loop Model JSON.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target vvtctl
./build/release/server/vvtctl identify tests/data/example-prbs-1500rpm.csv
