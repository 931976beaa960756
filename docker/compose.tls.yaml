# TLS in front of boomcuf: Caddy terminates HTTPS (and HTTP/2) and proxies to the service,
# which is not published itself. boomcuf serves plain HTTP/1.1 and leaves TLS to a proxy.
#
#   cp docker/tokens.example docker/tokens        # then add `name sha256hex` lines
#   BOOMCUF_DOMAIN=boom.example.org docker compose -f docker/compose.tls.yaml up --build
#
# With a public domain name Caddy obtains a certificate itself (ACME, ports 80 and 443
# reachable); with the default `localhost` it uses its own local CA (`curl -k`, or trust
# Caddy's root certificate). The tokens are required here: the service is reachable beyond
# the loopback, and behind the proxy every client has the proxy's address, so the
# per-client quota needs the token names to tell clients apart (docs/reliability.md).
# docker/compose.yaml (no proxy, no tokens) stays the quick local set-up.
services:
  boomcuf:
    build:
      context: ..
      dockerfile: Dockerfile
    image: boomcuf:latest
    environment:
      BOOMCUF_TOKENS_FILE: /run/secrets/boomcuf_tokens
      BOOMCUF_QUEUE_CAPACITY: "64"
      BOOMCUF_MAX_QUEUED_PER_CLIENT: "16"
    secrets:
      - boomcuf_tokens
    volumes:
      - boomcuf-data:/data
    expose:
      - "8080"
    # More than BOOMCUF_SHUTDOWN_GRACE_S (20 s in the image) plus the connection drain.
    stop_grace_period: 30s
    restart: unless-stopped

  caddy:
    image: caddy:2.6.2
    depends_on:
      - boomcuf
    ports:
      # All interfaces (the proxy is the public side; the tokens are required). For a test
      # on one machine: BOOMCUF_HTTP_PUBLISH=127.0.0.1:8081 BOOMCUF_HTTPS_PUBLISH=127.0.0.1:8443.
      - "${BOOMCUF_HTTP_PUBLISH:-80}:80"
      - "${BOOMCUF_HTTPS_PUBLISH:-443}:443"
    environment:
      BOOMCUF_DOMAIN: ${BOOMCUF_DOMAIN:-localhost}
    volumes:
      - ./Caddyfile:/etc/caddy/Caddyfile:ro
      - caddy-data:/data
      - caddy-config:/config
    restart: unless-stopped

secrets:
  boomcuf_tokens:
    # Readable by uid 10001 (the service's user); BOOMCUF_TOKENS_SECRET names another file.
    file: ${BOOMCUF_TOKENS_SECRET:-./tokens}

volumes:
  boomcuf-data:
  caddy-data:
  caddy-config:
