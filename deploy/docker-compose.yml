# vvtlab in containers: vvt-server (SQLite file in the named volume `db`, dashboard at /) and three
# simulated bench agents at 1000, 1500 and 1800 rpm. `bash deploy/docker/up.sh` prepares what it
# needs and runs `docker-compose -p vvtlab -f deploy/docker-compose.yml up -d --build`.
# Compose file format: the Compose Specification (no `version:`), as docker-compose 1.29 (Debian
# 12) and Compose v2 read it.
#
# Configuration, from the environment of docker-compose (defaults in brackets):
#   VVT_ADMIN_TOKEN_FILE  host file with the admin token [../var/docker/admin-token]; mounted as
#                         a secret, read by the server with --admin-token-file, never on a command line;
#                         it must be readable by uid 10001, the image's user (up.sh makes it so)
#   VVT_IMAGE             image to run [vvtlab:latest], built from deploy/Dockerfile when missing
#   VVT_HOST_BIND, VVT_HOST_PORT   where the server is published [127.0.0.1, 8080; port 0: any free one]
#   VVT_WORKERS, VVT_IO_THREADS    server job workers and I/O threads [2, 2]
#   VVT_AGENT_ACCELERATED the agents' simulation speed-up [10]; 1 runs them in real time
#
# Bench tokens: the one-shot `provision` service registers the benches (admin token) once the
# server is healthy and writes each agent token into the volume `bench-tokens`; the agents start
# after it succeeded and read their token with --token-file. `docker-compose down -v` removes both
# volumes together, so the database and the tokens always match.

x-vvt-image: &vvt-image
  image: ${VVT_IMAGE:-vvtlab:latest}
  # tini as PID 1 forwards SIGTERM and reaps; the server and the agents stop cleanly on it.
  init: true

x-agent: &agent
  <<: *vvt-image
  command: ["vvt-agent"]
  depends_on:
    server: {condition: service_healthy}
    provision: {condition: service_completed_successfully}
  volumes:
    - bench-tokens:/var/lib/vvtlab-tokens:ro
  restart: unless-stopped

x-agent-env: &agent-env
  VVT_AGENT_SERVER: ws://server:8080
  VVT_AGENT_DRIVER: sim
  VVT_AGENT_ACCELERATED: ${VVT_AGENT_ACCELERATED:-10}

services:
  server:
    <<: *vvt-image
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    command: ["vvt-server"]
    environment:
      VVT_BIND: 0.0.0.0
      VVT_PORT: 8080
      VVT_DB: /var/lib/vvtlab/vvtlab.db
      VVT_ADMIN_TOKEN_FILE: /run/secrets/admin_token
      VVT_WORKERS: ${VVT_WORKERS:-2}
      VVT_IO_THREADS: ${VVT_IO_THREADS:-2}
    secrets: [admin_token]
    volumes:
      - db:/var/lib/vvtlab
    ports:
      - "${VVT_HOST_BIND:-127.0.0.1}:${VVT_HOST_PORT:-8080}:8080"
    healthcheck:
      test: ["CMD", "vvt-healthcheck"]
      interval: 2s
      timeout: 5s
      retries: 5
      start_period: 30s
    # SIGTERM lets running jobs finish before the database is closed.
    stop_grace_period: 30s
    restart: unless-stopped

  provision:
    <<: *vvt-image
    command: ["vvt-provision"]
    depends_on:
      server: {condition: service_healthy}
    environment:
      VVT_SERVER: http://server:8080
      VVT_ADMIN_TOKEN_FILE: /run/secrets/admin_token
      VVT_BENCHES: bench-1000 bench-1500 bench-1800
      VVT_TOKEN_DIR: /var/lib/vvtlab-tokens
    secrets: [admin_token]
    volumes:
      - bench-tokens:/var/lib/vvtlab-tokens
    restart: "no"

  agent-1000:
    <<: *agent
    environment:
      <<: *agent-env
      VVT_AGENT_BENCH: bench-1000
      VVT_AGENT_TOKEN_FILE: /var/lib/vvtlab-tokens/bench-1000.token
      VVT_AGENT_RPM: 1000
      VVT_AGENT_OIL_PSI: 45
      VVT_AGENT_SEED: 1

  agent-1500:
    <<: *agent
    environment:
      <<: *agent-env
      VVT_AGENT_BENCH: bench-1500
      VVT_AGENT_TOKEN_FILE: /var/lib/vvtlab-tokens/bench-1500.token
      VVT_AGENT_RPM: 1500
      VVT_AGENT_OIL_PSI: 60
      VVT_AGENT_SEED: 2

  agent-1800:
    <<: *agent
    environment:
      <<: *agent-env
      VVT_AGENT_BENCH: bench-1800
      VVT_AGENT_TOKEN_FILE: /var/lib/vvtlab-tokens/bench-1800.token
      VVT_AGENT_RPM: 1800
      VVT_AGENT_OIL_PSI: 60
      VVT_AGENT_SEED: 3

volumes:
  db:
  bench-tokens:

secrets:
  admin_token:
    file: ${VVT_ADMIN_TOKEN_FILE:-../var/docker/admin-token}
