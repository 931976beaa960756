# docker compose -f docker/compose.yaml up --build
# The service on http://127.0.0.1:8080 (docs at /docs/), jobs kept in the named volume.
# Published on the loopback only: without tokens anyone who reaches the port may submit
# jobs. To serve other machines, require tokens and publish on all interfaces together
# (docker/README.md, "Opening the port"):
#   cp docker/tokens.example docker/tokens     # then add `name sha256hex` lines
#   BOOMCUF_PUBLISH=0.0.0.0:8080 docker compose -f docker/compose.yaml -f docker/compose.tokens.yaml up
# or put it behind HTTPS: docker/compose.tls.yaml.
services:
  boomcuf:
    build:
      context: ..
      dockerfile: Dockerfile
    image: boomcuf:latest
    ports:
      - "${BOOMCUF_PUBLISH:-127.0.0.1:8080}:8080"
    environment:
      # Any `boomcuf serve --help` setting; for example:
      BOOMCUF_QUEUE_CAPACITY: "64"
    volumes:
      - boomcuf-data:/data
    # More than BOOMCUF_SHUTDOWN_GRACE_S (20 s in the image), so running jobs can finish
    # or be re-queued before the engine kills the process.
    stop_grace_period: 30s
    restart: unless-stopped

volumes:
  boomcuf-data:
