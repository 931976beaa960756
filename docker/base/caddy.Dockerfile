# caddy:CADDY_VERSION made here (docker/base-images.sh) from Debian's caddy package, set up
# like the official image: configuration in /etc/caddy/Caddyfile, certificates and its local
# CA in /data (XDG_DATA_HOME), its autosaved configuration in /config, ports 80 and 443.
FROM debian:bookworm-slim
ARG CADDY_VERSION
RUN apt-get update \
 && apt-get install -y --no-install-recommends ca-certificates caddy \
 && rm -rf /var/lib/apt/lists/* \
 && caddy version | grep -Eq "^v?${CADDY_VERSION}( |$)" \
 && mkdir -p /data /config /srv
ENV XDG_CONFIG_HOME=/config XDG_DATA_HOME=/data
VOLUME /data /config
EXPOSE 80 443
WORKDIR /srv
CMD ["caddy", "run", "--config", "/etc/caddy/Caddyfile", "--adapter", "caddyfile"]
