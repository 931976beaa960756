# docker compose -f docker/compose.yaml up --build
# The service on http://localhost:8080 (docs at /docs/), jobs kept in the named volume.
services:
  boomcuf:
    build:
      context: ..
      dockerfile: Dockerfile
    image: boomcuf:latest
    ports:
      - "8080:8080"
    environment:
      # Any `boomcuf serve --help` setting; for example:
      BOOMCUF_CORS_ORIGINS: "http://localhost:3000"
      BOOMCUF_QUEUE_CAPACITY: "64"
    volumes:
      - boomcuf-data:/data
    # More than BOOMCUF_SHUTDOWN_GRACE_S (20 s in the image), so running jobs can finish
    # or be re-queued before the engine kills the process.
    stop_grace_period: 30s
    restart: unless-stopped

volumes:
  boomcuf-data:
