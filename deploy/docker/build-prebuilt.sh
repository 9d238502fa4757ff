#!/usr/bin/env bash
# Packages binaries built outside Docker into the runtime image (deploy/Dockerfile.prebuilt):
#   deploy/docker/build-prebuilt.sh [BIN_DIR] [TAG]
# BIN_DIR is a build tree with server/vvt-server, server/vvtctl, agent/vvt-agent (and optionally
# agent/vvt-bench-peer): default build/release. TAG defaults to vvtlab:prebuilt. The build context
# is a small staging folder (binaries, web/, the image's scripts), not the repository.
# Needs an engine (DOCKER_HOST) and the base image debian:bookworm-slim (base-images.sh).
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
bin=${1:-$repo/build/release}
tag=${2:-vvtlab:prebuilt}
docker=$(if [[ -x /usr/bin/docker ]]; then echo /usr/bin/docker; else command -v docker; fi)

for f in server/vvt-server server/vvtctl agent/vvt-agent; do
  [[ -x $bin/$f ]] || {
    echo "build-prebuilt: $bin/$f is missing (build the release binaries first)" >&2
    exit 1
  }
done
[[ -f $repo/web/vendor/uPlot.esm.js ]] || {
  echo "build-prebuilt: web/vendor/ is missing (npm ci, run by deploy/install-deps.sh, makes it)" >&2
  exit 1
}
ctx=$(mktemp -d -t vvt-image.XXXXXX)
trap 'rm -rf "$ctx"' EXIT
mkdir -p "$ctx/bin" "$ctx/deploy/docker"
# Copies, not links: the other build may replace the binaries while the context is sent.
cp "$bin/server/vvt-server" "$bin/server/vvtctl" "$bin/agent/vvt-agent" "$ctx/bin/"
if [[ -x $bin/agent/vvt-bench-peer ]]; then cp "$bin/agent/vvt-bench-peer" "$ctx/bin/"; fi
cp -r "$repo/web" "$ctx/web"
rm -rf "$ctx/web/node_modules"
cp "$repo"/deploy/docker/{runtime-setup.sh,vvt-healthcheck,vvt-provision} "$ctx/deploy/docker/"
DOCKER_BUILDKIT=0 "$docker" build -q -f "$repo/deploy/Dockerfile.prebuilt" -t "$tag" "$ctx" >/dev/null
echo "build-prebuilt: $tag from $bin" >&2
