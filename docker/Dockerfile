# shearjam images: a Debian 12 build stage that installs the dependencies with
# scripts/install-deps.sh, builds everything and runs the test suite (browser tests excluded: no
# chromium in the image), then slim runtime images `server` and `worker`.
# Build from the repo root:  docker build -f docker/Dockerfile --target server -t shearjam-server .
#                            docker build -f docker/Dockerfile --target worker -t shearjam-worker .
# (docker/Dockerfile.dockerignore keeps build trees, node_modules and data out of the context.)

FROM debian:12 AS build
ARG JOBS=2
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
# npm only fetches the dashboard's locked plotting library; it stays in this stage.
RUN bash scripts/install-deps.sh \
 && apt-get install -y -qq --no-install-recommends npm >/dev/null \
 && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cd web-ui && npm ci --omit=dev --no-audit --no-fund
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSHEARJAM_WERROR=ON \
 && cmake --build build -j"${JOBS}"
# The image is only produced when the suite passes.
RUN ctest --test-dir build --output-on-failure -LE browser -j"${JOBS}"

# Shared runtime: only the shared libraries the three executables load, plus curl for health checks.
FROM debian:12-slim AS runtime
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends \
      libhdf5-103-1 libsqlite3-0 libcpp-httplib0.11 libceres3 libgomp1 libssl3 libspdlog1.10 libfmt9 \
      curl ca-certificates >/dev/null \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --create-home --home-dir /home/shearjam shearjam
COPY --from=build /src/build/worker/shearjam /usr/local/bin/shearjam

FROM runtime AS server
COPY --from=build /src/build/server/shearjam-server /usr/local/bin/shearjam-server
COPY --from=build /src/web-ui /usr/share/shearjam/web-ui
RUN mkdir -p /data && chown shearjam /data
USER shearjam
VOLUME /data
EXPOSE 8080
# Listens on all interfaces inside the container; compose.yaml publishes it on the host's
# loopback only, hence --insecure (no token needed on that network) and the compose service name
# "server" as a Host the workers use (docs/service.md "Security"). Extra flags (e.g.
# --token-file /run/secrets/token) are appended by `command:`.
ENTRYPOINT ["shearjam-server", "--host", "0.0.0.0", "--port", "8080", "--data", "/data", \
            "--web-root", "/usr/share/shearjam/web-ui", "--insecure", "--allowed-host", "server"]
HEALTHCHECK --interval=10s --timeout=3s --retries=3 CMD curl -fsS http://127.0.0.1:8080/api/health || exit 1

FROM runtime AS worker
COPY --from=build /src/build/worker/shearjam-worker /usr/local/bin/shearjam-worker
COPY docker/entrypoint-worker.sh /usr/local/bin/entrypoint-worker.sh
USER shearjam
WORKDIR /home/shearjam
ENTRYPOINT ["/usr/local/bin/entrypoint-worker.sh"]
