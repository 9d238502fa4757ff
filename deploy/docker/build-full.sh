#!/usr/bin/env bash
# The full multi-stage build of deploy/Dockerfile: compiles the release binaries inside Docker
# (debian:bookworm), then makes the runtime image (debian:bookworm-slim), and checks that the image
# runs. Not part of CI (it compiles the C++ a second time, past the CI budget; the compose test
# packages the binaries CI has built instead): run it by hand after changing the Dockerfile or the
# build dependencies. Time on the 2-core CI machine: tests/bench/RESULTS.md.
# Usage: bash deploy/docker/build-full.sh [TAG]   (default vvtlab:latest; needs an engine:
#        export DOCKER_HOST=$(bash deploy/docker/engine.sh start))
set -euo pipefail
cd "$(dirname "$0")/../.."
tag=${1:-vvtlab:latest}
docker=$(if [[ -x /usr/bin/docker ]]; then echo /usr/bin/docker; else command -v docker; fi)
if [[ -z ${DOCKER_HOST:-} ]]; then
  DOCKER_HOST=$(bash deploy/docker/engine.sh status) || {
    echo "build-full: no Docker engine answers; start one: export DOCKER_HOST=\$(bash deploy/docker/engine.sh start)" >&2
    exit 1
  }
fi
export DOCKER_HOST
t0=$SECONDS
bash deploy/docker/base-images.sh
t1=$SECONDS
# The classic builder (buildx is not packaged in Debian 12); the compile runs at nice 10 inside
# (the Dockerfile's VVT_NICE default: no build argument, so that compose builds hit the same cache).
DOCKER_BUILDKIT=0 "$docker" build -f deploy/Dockerfile -t "$tag" .
t2=$SECONDS
# The image runs: its binaries load their libraries, the simulator works, the web root is whole.
"$docker" run --rm "$tag" sh -c 'vvtctl simulate --plan open_loop --volts 0,5 --switch-at 0.5 \
  --duration 1 --rpm 1500 --oil-psi 60 | grep -c "^[0-9]" && vvt-server --help >/dev/null &&
  vvt-agent --help 2>&1 | grep -q usage && test -s /usr/share/vvtlab/web/vendor/uPlot.esm.js &&
  test -s /usr/share/vvtlab/web/index.html' >/dev/null
echo "build-full: $tag built and checked; base images $((t1 - t0)) s, docker build $((t2 - t1)) s," \
  "$("$docker" image inspect -f '{{.Size}}' "$tag" | awk '{ printf "%.0f MB", $1 / 1e6 }')"
