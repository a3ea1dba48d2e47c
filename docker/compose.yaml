# shearjam service: one server and N workers sharing nothing but the HTTP API.
#   docker compose -f docker/compose.yaml up --build -d          # server + 2 workers
#   docker compose -f docker/compose.yaml up -d --scale worker=8 # more workers
# Dashboard and API on http://127.0.0.1:8080 (host loopback only). Results and the SQLite
# database live in the shearjam-data volume. Workers on other hosts run the worker image (or
# `shearjam-worker serve --server URL`) against the same URL.
name: shearjam

services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: server
    image: shearjam-server
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - shearjam-data:/data
    restart: unless-stopped
    # With a token, state-changing endpoints need `Authorization: Bearer <token>`:
    # command: ["--token-file", "/run/secrets/shearjam_token"]

  worker:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: worker
    image: shearjam-worker
    environment:
      SHEARJAM_SERVER: http://server:8080
      SHEARJAM_THREADS: "1"
      # SHEARJAM_TOKEN_FILE: /run/secrets/shearjam_token
    depends_on:
      - server
    restart: unless-stopped
    deploy:
      replicas: 2

volumes:
  shearjam-data:
