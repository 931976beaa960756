# Tokens for docker/compose.yaml, to be given together with it when the port is opened
# beyond the loopback (docker/README.md, "Opening the port"):
#   BOOMCUF_PUBLISH=0.0.0.0:8080 docker compose -f docker/compose.yaml -f docker/compose.tokens.yaml up
# docker/tokens (or the file BOOMCUF_TOKENS_SECRET names): `name sha256hex` lines
# (docker/tokens.example), readable by uid 10001. Without a line the server refuses to start.
services:
  boomcuf:
    environment:
      BOOMCUF_TOKENS_FILE: /run/secrets/boomcuf_tokens
    secrets:
      - boomcuf_tokens

secrets:
  boomcuf_tokens:
    file: ${BOOMCUF_TOKENS_SECRET:-./tokens}
