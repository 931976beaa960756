# Several servers on one PostgreSQL queue (README, "Which store"):
#
#   docker compose -f docker/compose.postgres.yaml up --build --scale boomcuf=3
#
# Three `boomcuf serve` processes share the jobs table of the `postgres` service: any of
# them takes a submission, any idle worker claims the next job (FOR UPDATE SKIP LOCKED), a
# job whose server died is claimed again when its lease expires. Each replica listens on
# one port of 127.0.0.1:8080-8089 (`docker compose ps` shows which; BOOMCUF_PUBLISH=
# 127.0.0.1: lets the engine pick free ones); put a load balancer in front for one address.
# On separate machines, run `boomcuf serve --store postgres://...` on each with the same
# connection string. The replicas keep nothing in /data (the image declares no volume).
#
# Backup (docker/README.md, "PostgreSQL backup"): pg_dump through the postgres service,
#   docker compose -f docker/compose.postgres.yaml exec -T postgres pg_dump -U boomcuf -Fc boomcuf > boomcuf.dump
# (`boomcuf backup` copies the SQLite store only).
services:
  postgres:
    image: postgres:15-bookworm
    environment:
      POSTGRES_USER: boomcuf
      # Change it (or use POSTGRES_PASSWORD_FILE with a secret) outside a test setup.
      POSTGRES_PASSWORD: boomcuf
      POSTGRES_DB: boomcuf
    volumes:
      - boomcuf-pg:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U boomcuf -d boomcuf"]
      interval: 2s
      timeout: 5s
      retries: 30
    restart: unless-stopped

  boomcuf:
    build:
      context: ..
      dockerfile: Dockerfile
    image: boomcuf:latest
    depends_on:
      postgres:
        condition: service_healthy
    ports:
      - "${BOOMCUF_PUBLISH:-127.0.0.1:8080-8089}:8080"
    environment:
      # The TCP options make a replica cut off from the database notice it within seconds
      # (tcp_user_timeout in ms, keepalives in s): without them a query on a connection
      # whose packets are dropped waits for the kernel's retransmission timeout (about
      # 15 min), and the replica's workers stay stuck after the network is back.
      BOOMCUF_STORE: "postgres://boomcuf:boomcuf@postgres:5432/boomcuf?connect_timeout=5&tcp_user_timeout=5000&keepalives_idle=5&keepalives_interval=1&keepalives_retries=3"
      # Each replica: one worker per core of its container (the default).
      BOOMCUF_QUEUE_CAPACITY: "64"
    # More than BOOMCUF_SHUTDOWN_GRACE_S (20 s in the image): running jobs finish or go
    # back to the shared queue, where another replica takes them.
    stop_grace_period: 30s
    restart: unless-stopped

volumes:
  boomcuf-pg:
