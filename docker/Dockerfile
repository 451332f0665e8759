# weldpath service image.
# Build from the repository root:  docker build -f docker/Dockerfile -t weldpath .
# Run:  docker run -p 8080:8080 -v weldpath-data:/data weldpath

# --- build stage --------------------------------------------------------------
FROM rust:1.94-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin weldpath \
 && cp target/release/weldpath /usr/local/bin/weldpath

# --- runtime stage ------------------------------------------------------------
FROM debian:bookworm-slim
# curl serves the health check only.
RUN apt-get update \
 && apt-get install -y --no-install-recommends ca-certificates curl \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /data --shell /usr/sbin/nologin weldpath \
 && mkdir -p /data \
 && chown weldpath:weldpath /data
COPY --from=build /usr/local/bin/weldpath /usr/local/bin/weldpath

# The SQLite database (and its -wal/-shm files) lives on this volume.
VOLUME ["/data"]
WORKDIR /data
USER weldpath

ENV WELDPATH_ADDR=0.0.0.0:8080 \
    WELDPATH_DB=/data/weldpath.db \
    RUST_LOG=info
EXPOSE 8080

HEALTHCHECK --interval=10s --timeout=3s --start-period=10s --retries=3 \
  CMD curl --fail --silent http://127.0.0.1:8080/healthz || exit 1

# SIGTERM (docker stop) checkpoints running jobs and puts them back in the queue.
STOPSIGNAL SIGTERM
ENTRYPOINT ["weldpath"]
CMD ["serve"]
