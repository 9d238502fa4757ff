#!/bin/sh
# Shared by the runtime stage of deploy/Dockerfile and by deploy/Dockerfile.prebuilt (keep the
# two images alike): the shared libraries the binaries link and jq (the provision script), the
# non-root user, and the folders its volumes mount on.
set -eu
uid=${1:-10001}
# The base images made by deploy/docker/base-images.sh carry these already (no apt, no network);
# a registry's debian:bookworm-slim does not, so then they are installed.
missing=""
for p in libsqlite3-0 libpq5 libssl3 jq; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'ok installed' || missing="$missing $p"
done
if [ -n "$missing" ]; then
  apt-get update -qq
  # shellcheck disable=SC2086 # a list of package names
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing >/dev/null
  rm -rf /var/lib/apt/lists/*
fi
groupadd --system --gid "$uid" vvt
useradd --system --uid "$uid" --gid vvt --home-dir /var/lib/vvtlab --no-create-home \
  --shell /usr/sbin/nologin vvt
# Named volumes start as a copy of these folders, so they belong to vvt from the start.
install -d -o vvt -g vvt -m 0750 /var/lib/vvtlab
install -d -o vvt -g vvt -m 0700 /var/lib/vvtlab-tokens
