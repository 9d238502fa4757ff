# vvtlab's container image: vvt-server, vvt-agent and vvtctl in one image with two entry points
# (CMD vvt-server by default; `vvt-agent` as the command runs a bench agent, configured by
# VVT_AGENT_* variables). Multi-stage: compiled on debian:bookworm, run on debian:bookworm-slim
# as the non-root user vvt. Build from the repository root with the classic builder:
#   DOCKER_BUILDKIT=0 docker build -f deploy/Dockerfile -t vvtlab .
# (deploy/docker/build-full.sh does this; deploy/docker/base-images.sh makes the two Debian
# images when no registry can be reached). deploy/Dockerfile.prebuilt makes the same runtime
# image from binaries built outside Docker (what the compose test in CI uses).

FROM debian:bookworm AS build
# The build half of deploy/install-deps.sh (no tests, benchmarks, browser or formatter here).
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      build-essential cmake ninja-build pkg-config ca-certificates curl jq \
      libeigen3-dev nlohmann-json3-dev libboost-dev libboost-system-dev libsqlite3-dev libssl-dev \
      libspdlog-dev libpq-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY CMakeLists.txt CMakePresets.json ./
COPY cmake/ cmake/
COPY migrations/ migrations/
COPY core/ core/
COPY api/ api/
COPY server/ server/
COPY agent/ agent/
# The release preset, as CI builds it (-O3, warnings as errors, unity batches); no tests.
# At nice 10: the compile yields to other work on a shared machine (VVT_NICE=0 does not).
ARG VVT_NICE=10
RUN cmake --preset release -DVVT_BUILD_TESTS=OFF -DVVT_BUILD_BENCH=OFF >/dev/null \
 && nice -n "$VVT_NICE" cmake --build --preset release -j "$(nproc)" \
      --target vvt-server vvtctl vvt-agent vvt-bench-peer \
 && mkdir -p /out \
 && cp build/release/server/vvt-server build/release/server/vvtctl \
       build/release/agent/vvt-agent build/release/agent/vvt-bench-peer /out/ \
 && strip /out/*
# The dashboard, with its one run-time package, uPlot, in web/vendor/: as `npm ci` put it there
# in the context (deploy/install-deps.sh runs it), or else fetched here exactly as
# package-lock.json pins it (checked against the lockfile's sha512).
COPY package.json package-lock.json ./
COPY web/ web/
RUN set -eu; \
    if [ -s web/vendor/uPlot.esm.js ] && [ -s web/vendor/uPlot.min.css ]; then exit 0; fi; \
    version=$(jq -r '.packages["node_modules/uplot"].version' package-lock.json); \
    integrity=$(jq -r '.packages["node_modules/uplot"].integrity' package-lock.json); \
    curl -fsSL -o /tmp/uplot.tgz "https://registry.npmjs.org/uplot/-/uplot-$version.tgz"; \
    echo "$(echo "${integrity#sha512-}" | base64 -d | od -An -v -tx1 | tr -d ' \n')  /tmp/uplot.tgz" \
      | sha512sum -c --quiet; \
    mkdir -p /tmp/uplot web/vendor; \
    tar -xzf /tmp/uplot.tgz -C /tmp/uplot; \
    cp /tmp/uplot/package/dist/uPlot.esm.js /tmp/uplot/package/dist/uPlot.min.css web/vendor/; \
    cp /tmp/uplot/package/LICENSE web/vendor/uPlot.LICENSE; \
    rm -rf /tmp/uplot /tmp/uplot.tgz

FROM debian:bookworm-slim AS runtime
ARG VVT_UID=10001
COPY deploy/docker/runtime-setup.sh /usr/local/lib/vvtlab/runtime-setup.sh
RUN sh /usr/local/lib/vvtlab/runtime-setup.sh "$VVT_UID"
COPY deploy/docker/vvt-healthcheck deploy/docker/vvt-provision /usr/local/bin/
COPY --from=build /src/web/ /usr/share/vvtlab/web/
COPY --from=build /out/ /usr/local/bin/
# From here on the same as deploy/Dockerfile.prebuilt.
ENV VVT_BIND=0.0.0.0 VVT_PORT=8080 VVT_DB=/var/lib/vvtlab/vvtlab.db \
    VVT_WEB_ROOT=/usr/share/vvtlab/web
USER vvt
WORKDIR /var/lib/vvtlab
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=5s --start-period=10s --retries=3 CMD ["vvt-healthcheck"]
CMD ["vvt-server"]
