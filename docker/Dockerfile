# syntax=docker/dockerfile:1
#
# Container image for the multibody HTTP service.
#
#   Public build (from the repository root):
#     docker build -f docker/Dockerfile -t multibody .
#
#   Build from a binary already compiled on the host (`cargo build --release`), no Rust toolchain in the
#   build, e.g. where crates.io cannot be reached from inside a build (docker/verify.sh does this):
#     docker build -f docker/Dockerfile --target prebuilt -t multibody .
#
# Base images are build arguments so the same file builds from public images and from local ones
# (docker/verify.sh passes RUNTIME_IMAGE=localhost/bookworm-slim:local).

ARG BUILDER_IMAGE=rust:1-bookworm
ARG RUNTIME_IMAGE=debian:bookworm-slim

# ---------------------------------------------------------------------------------------------------------
# builder: dependencies in their own layer (rebuilt only when Cargo.toml / Cargo.lock change), then the crate.
FROM ${BUILDER_IMAGE} AS builder
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
# Stub targets so `cargo build` can compile the dependency graph alone.
RUN mkdir -p src benches \
 && echo 'fn main() {}' > src/main.rs \
 && touch src/lib.rs \
 && for b in two_view multi_frame http_baseline; do echo 'fn main() {}' > "benches/$b.rs"; done \
 && cargo build --release --locked --bin multibody \
 && rm -rf src benches target/release/multibody target/release/deps/multibody-* \
           target/release/.fingerprint/multibody-* target/release/deps/libmultibody-*
COPY src ./src
COPY benches ./benches
COPY openapi ./openapi
RUN cargo build --release --locked --bin multibody

# ---------------------------------------------------------------------------------------------------------
# runtime-base: slim Debian, curl for the HEALTHCHECK, an unprivileged user. Nothing is written at run time
# outside /tmp, so the container runs with a read-only root filesystem (`--read-only`, k8s
# readOnlyRootFilesystem: true).
FROM ${RUNTIME_IMAGE} AS runtime-base
RUN set -eu; \
    if ! command -v curl >/dev/null; then \
      apt-get update \
      && apt-get install -y --no-install-recommends curl ca-certificates \
      && rm -rf /var/lib/apt/lists/*; \
    fi; \
    groupadd --gid 10001 multibody; \
    useradd --uid 10001 --gid 10001 --no-create-home --home-dir /nonexistent \
            --shell /usr/sbin/nologin multibody
# Configuration is by environment only (see README "Configuration"); these are the image's defaults.
ENV MULTIBODY_ADDR=0.0.0.0:8080 \
    MULTIBODY_LOG_FORMAT=json \
    RUST_LOG=info \
    TMPDIR=/tmp
EXPOSE 8080
USER 10001:10001
# The port is taken from MULTIBODY_ADDR so the check follows a changed listen address.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD curl -fsS -o /dev/null "http://127.0.0.1:${MULTIBODY_ADDR##*:}/healthz" || exit 1
# The server handles SIGTERM itself (stops accepting, lets in-flight solves finish, exits 0), so it can
# run as PID 1 without an init; exec form so the signal reaches it.
ENTRYPOINT ["/usr/local/bin/multibody"]
CMD ["serve"]

# ---------------------------------------------------------------------------------------------------------
# prebuilt: the runtime with a host-built binary from the build context (see .dockerignore, which lets
# exactly target/release/multibody through).
FROM runtime-base AS prebuilt
ARG PREBUILT_BINARY=target/release/multibody
COPY --chmod=0755 ${PREBUILT_BINARY} /usr/local/bin/multibody

# ---------------------------------------------------------------------------------------------------------
# runtime (default target): the runtime with the binary from the builder stage.
FROM runtime-base AS runtime
COPY --from=builder /src/target/release/multibody /usr/local/bin/multibody
