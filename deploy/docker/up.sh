#!/usr/bin/env bash
# Brings the compose deployment up (deploy/docker-compose.yml, project `vvtlab`):
#   export DOCKER_HOST=$(bash deploy/docker/engine.sh start)   # where no engine runs yet
#   bash deploy/docker/up.sh
# Makes the Debian base images when missing (base-images.sh), the admin token file when missing
# (var/docker/admin-token, or $VVT_ADMIN_TOKEN_FILE: 0400, owned by the image's uid 10001), builds
# the image (deploy/Dockerfile, compiling inside Docker; or, with VVT_PREBUILT=BUILD_DIR, packages
# that build tree's binaries: deploy/docker/build-prebuilt.sh) and runs `docker-compose up -d`.
# Other settings come from the environment as deploy/docker-compose.yml lists them.
# Stop with: docker-compose -p vvtlab -f deploy/docker-compose.yml down   (-v also drops the data)
set -euo pipefail
cd "$(dirname "$0")/../.."
if [[ -z ${DOCKER_HOST:-} ]]; then
  DOCKER_HOST=$(bash deploy/docker/engine.sh status) || {
    echo "up: no Docker engine answers; start one: export DOCKER_HOST=\$(bash deploy/docker/engine.sh start)" >&2
    exit 1
  }
fi
export DOCKER_HOST DOCKER_BUILDKIT=0 COMPOSE_DOCKER_CLI_BUILD=0
bash deploy/docker/base-images.sh

token_file=${VVT_ADMIN_TOKEN_FILE:-$PWD/var/docker/admin-token}
if [[ ! -s $token_file ]]; then
  mkdir -p "$(dirname "$token_file")"
  (umask 077 && od -An -N16 -tx1 /dev/urandom | tr -d ' \n' >"$token_file")
  echo "up: new admin token in $token_file"
fi
# The server runs as uid 10001 and reads the file through a bind mount (a compose secret).
if chown 10001:10001 "$token_file" 2>/dev/null; then
  chmod 0400 "$token_file"
else
  echo "up: cannot hand $token_file to uid 10001 (not root?); making it world-readable" >&2
  chmod 0444 "$token_file"
fi
export VVT_ADMIN_TOKEN_FILE=$token_file

build=(--build)
if [[ -n ${VVT_PREBUILT:-} ]]; then
  bash deploy/docker/build-prebuilt.sh "$VVT_PREBUILT" "${VVT_IMAGE:-vvtlab:latest}"
  build=(--no-build)
fi
nice -n 10 docker-compose -p "${COMPOSE_PROJECT_NAME:-vvtlab}" -f deploy/docker-compose.yml \
  up -d "${build[@]}"
echo "up: dashboard on http://${VVT_HOST_BIND:-127.0.0.1}:${VVT_HOST_PORT:-8080}/ -" \
  "sign in with the admin token in $token_file"
