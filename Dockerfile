# lsfm render service: `docker build -t lsfm .` then
#   docker run -p 8080:8080 -v lsfm-data:/data lsfm
# (add -e LSFM_TOKEN=... to require a bearer token on /v1).

# --- build ---------------------------------------------------------------
# the toolchain the lock file was resolved and tested with
FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
# dependencies first, in their own layer: a source change does not rebuild them
COPY Cargo.toml Cargo.lock ./
RUN mkdir -p src && echo 'fn main() {}' > src/main.rs && touch src/lib.rs \
 && cargo build --release --locked --bin lsfm \
 && rm -rf src target/release/deps/lsfm-* target/release/deps/liblsfm-* target/release/.fingerprint/lsfm-*
COPY src ./src
COPY data ./data
# the shared queue's schema, compiled into the binary (src/queue/pg.rs)
COPY migrations ./migrations
# the viewer page and the scenes it offers, embedded too (src/service/viewer.rs)
COPY viewer ./viewer
COPY scenes ./scenes
RUN cargo build --release --locked --bin lsfm \
 && strip target/release/lsfm

# --- run -------------------------------------------------------------------
FROM debian:bookworm-slim
# the CA certificates an s3:// --store over HTTPS verifies its endpoint with
RUN apt-get update && apt-get install -y --no-install-recommends ca-certificates \
 && rm -rf /var/lib/apt/lists/*
RUN useradd --system --uid 10001 --home-dir /data --shell /usr/sbin/nologin lsfm \
 && mkdir -p /data && chown lsfm:lsfm /data
COPY --from=build /src/target/release/lsfm /usr/local/bin/lsfm
USER lsfm
VOLUME /data
EXPOSE 8080
ENV RUST_LOG=info
# the binary probes itself: the slim image has no curl
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
  CMD ["/usr/local/bin/lsfm", "health", "--addr", "127.0.0.1:8080"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/lsfm"]
CMD ["serve", "--addr", "0.0.0.0:8080", "--data", "/data"]
