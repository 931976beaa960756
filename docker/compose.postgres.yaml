# Several servers on one PostgreSQL queue (README, "Which store"):
#
#   docker compose -f docker/compose.postgres.yaml up --build --scale boomcuf=3
#
# Three `boomcuf serve` processes share the jobs table of the `postgres` service: any of
# them takes a submission, any idle worker claims the next job (FOR UPDATE SKIP LOCKED), a
# job whose server died is claimed again when its lease expires. Each replica listens on
# one host port of 8080-8089 (`docker compose ps` shows which); put a load balancer in
# front for one address. On separate machines, run `boomcuf serve --store postgres://...`
# on each with the same connection string.
services:
  postgres:
    image: postgres:16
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
      - "8080-8089:8080"
    environment:
      BOOMCUF_STORE: "postgres://boomcuf:boomcuf@postgres:5432/boomcuf"
      # Each replica: one worker per core of its container (the default).
      BOOMCUF_QUEUE_CAPACITY: "64"
    # More than BOOMCUF_SHUTDOWN_GRACE_S (20 s in the image): running jobs finish or go
    # back to the shared queue, where another replica takes them.
    stop_grace_period: 30s
    restart: unless-stopped

volumes:
  boomcuf-pg:
