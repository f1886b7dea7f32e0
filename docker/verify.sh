#!/usr/bin/env bash
# End-to-end check of the container image with podman, without Docker or a public registry:
#   1. build the release binary on the host (cargo build --release);
#   2. make a local Debian bookworm base image with debootstrap (cached as a tarball under
#      target/container/, so it is built once) and import it as localhost/bookworm-slim:local;
#   3. build docker/Dockerfile's `prebuilt` target against it (podman build --isolation chroot --format docker),
#      or with --full the default target;
#   4. check the image's metadata (non-root user, port 8080, HEALTHCHECK);
#   5. run it read-only, wait for /healthz, run the image's HEALTHCHECK, POST examples/two_view.json and
#      examples/multi_frame.json and check the answers against the examples' ground truth;
#   6. send SIGTERM while a solve of a few seconds is in flight: it is answered 200, the container exits 0;
#   7. with --scale: the compose `scale` topology by hand (podman has no compose here): 3 replicas on a podman
#      network under the alias `replica`, nginx (Debian's, built on the local base) with docker/nginx.conf;
#      requests through the proxy all succeed and reach every replica, also after one replica is stopped.
#
#   --full: build the default target instead (the multi-stage build with its cached dependency layer). With
#      no rust image here, the builder is the local base plus gcc, with the host's Rust toolchain and cargo
#      registry cache (RUSTUP_HOME, CARGO_HOME) mounted into the build; slower (a release build, ~1.5 min).
#
# Usage (as root, or a user podman works for):  docker/verify.sh [--full] [--scale]
# Needs: podman buildah debootstrap runc (apt-get install podman buildah debootstrap runc), jq, curl, cargo.
# Env: VERIFY_PORT (host port, default 18080), DEBIAN_MIRROR (default: first URI in /etc/apt/sources.list*),
#      PODMAN_RUNTIME (default runc), KEEP_IMAGE=1 to keep localhost/multibody:verify afterwards.
set -euo pipefail
cd "$(dirname "$0")/.."

PORT=${VERIFY_PORT:-18080}
PROXY_PORT=${VERIFY_PROXY_PORT:-18081}
SCALE=0
FULL=0
for arg in "$@"; do
  case "$arg" in
    --scale) SCALE=1 ;;
    --full) FULL=1 ;;
    *) echo "usage: $0 [--full] [--scale]" >&2; exit 2 ;;
  esac
done
RUNTIME=${PODMAN_RUNTIME:-runc}
CACHE=target/container
BASE_TAR=$CACHE/bookworm-slim.tar
BASE_IMAGE=localhost/bookworm-slim:local
IMAGE=localhost/multibody:verify
NAME=multibody-verify-$$
RUN_FLAGS=(--runtime "$RUNTIME" --ulimit nofile=20000:20000 --ulimit nproc=32768:32768)

step() { printf '\n== %s\n' "$*"; }
fail() { printf 'FAIL: %s\n' "$*" >&2; exit 1; }
ok() { printf 'ok: %s\n' "$*"; }

for tool in podman jq curl cargo; do
  command -v "$tool" >/dev/null || fail "$tool not found (apt-get install podman buildah debootstrap runc jq curl)"
done

cleanup() {
  podman rm -f "$NAME" >/dev/null 2>&1 || true
  if [ "$SCALE" = 1 ]; then
    for c in proxy r1 r2 r3; do podman rm -f "$NAME-$c" >/dev/null 2>&1 || true; done
    podman network rm "$NAME" >/dev/null 2>&1 || true
  fi
  if [ "${KEEP_IMAGE:-0}" != 1 ]; then podman rmi -f "$IMAGE" >/dev/null 2>&1 || true; fi
}
trap cleanup EXIT

if [ "$FULL" = 0 ]; then
  step "release binary (host build)"
  cargo build --release --locked --bin multibody 2>&1 | tail -n 1
  test -x target/release/multibody || fail "target/release/multibody missing"
  ok "target/release/multibody $(du -h target/release/multibody | cut -f1)"
fi

step "local base image $BASE_IMAGE"
mkdir -p "$CACHE"
if [ ! -s "$BASE_TAR" ]; then
  command -v debootstrap >/dev/null || fail "debootstrap not found"
  mirror=${DEBIAN_MIRROR:-$(grep -hoE '^(URIs:|deb)[[:space:]]+[^[:space:]]+' /etc/apt/sources.list /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list 2>/dev/null \
            | awk '{print $2}' | grep -v security | head -n 1 || true)}
  mirror=${mirror:-http://deb.debian.org/debian}
  echo "debootstrap bookworm from $mirror (once; cached in $BASE_TAR)"
  rm -rf "$CACHE/rootfs"
  t0=$(date +%s)
  debootstrap --variant=minbase --include=curl,ca-certificates bookworm "$CACHE/rootfs" "$mirror" \
    > "$CACHE/debootstrap.log" 2>&1 || { tail -n 20 "$CACHE/debootstrap.log"; fail "debootstrap"; }
  echo "debootstrap took $(( $(date +%s) - t0 )) s"
  # Slim it: no docs, man pages, locales or apt lists in the runtime base.
  rm -rf "$CACHE"/rootfs/usr/share/{doc,man,info,locale}/* "$CACHE"/rootfs/var/lib/apt/lists/* \
         "$CACHE"/rootfs/var/cache/apt/*.bin
  tar -C "$CACHE/rootfs" --numeric-owner -cf "$BASE_TAR.tmp" . && mv "$BASE_TAR.tmp" "$BASE_TAR"
  rm -rf "$CACHE/rootfs"
else
  echo "using cached $BASE_TAR"
fi
if ! podman image exists "$BASE_IMAGE"; then
  podman import "$BASE_TAR" "$BASE_IMAGE" >/dev/null
fi
ok "$BASE_IMAGE ($(podman image inspect --format '{{.Size}}' "$BASE_IMAGE") bytes)"

t0=$(date +%s)
if [ "$FULL" = 1 ]; then
  step "podman build (default target: builder stage + runtime)"
  mkdir -p "$CACHE/builder"
  cat > "$CACHE/builder/Dockerfile" <<'BUILDER'
ARG BASE=localhost/bookworm-slim:local
FROM ${BASE}
RUN apt-get update && apt-get install -y --no-install-recommends gcc libc6-dev && rm -rf /var/lib/apt/lists/*
ENV CARGO_HOME=/usr/local/cargo RUSTUP_HOME=/usr/local/rustup \
    PATH=/usr/local/cargo/bin:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
BUILDER
  if ! podman image exists localhost/rust-builder:verify; then
    podman build --isolation chroot --format docker --build-arg BASE="$BASE_IMAGE" \
      -t localhost/rust-builder:verify "$CACHE/builder" >/dev/null 2>&1 || fail "local builder image (apt-get in build)"
  fi
  cargo_home=${CARGO_HOME:-$HOME/.cargo}
  rustup_home=${RUSTUP_HOME:-$HOME/.rustup}
  [ -d "$cargo_home/bin" ] && [ -d "$rustup_home/toolchains" ] || fail "--full needs a rustup toolchain in $rustup_home"
  podman build --isolation chroot --format docker -f docker/Dockerfile \
    --build-arg RUNTIME_IMAGE="$BASE_IMAGE" --build-arg BUILDER_IMAGE=localhost/rust-builder:verify \
    -v "$cargo_home:/usr/local/cargo" -v "$rustup_home:/usr/local/rustup:ro" \
    -t "$IMAGE" . 2>&1 | grep -E 'STEP|COMMIT|Successfully|Error|error:|Compiling multibody|Finished' || true
else
  step "podman build --target prebuilt"
  # BUILDER_IMAGE is pointed at the local base too: the builder stage is not needed for this target and is
  # skipped, but this keeps a build from ever trying to pull rust:1-bookworm here.
  podman build --isolation chroot --format docker -f docker/Dockerfile --target prebuilt \
    --build-arg RUNTIME_IMAGE="$BASE_IMAGE" --build-arg BUILDER_IMAGE="$BASE_IMAGE" \
    -t "$IMAGE" . 2>&1 | grep -E 'STEP|COMMIT|Successfully|Error|error:' || true
fi
podman image exists "$IMAGE" || fail "image build"
ok "built $IMAGE in $(( $(date +%s) - t0 )) s"

step "image metadata"
# podman reports the docker-format HEALTHCHECK at the top level, not under .Config.
cfg=$(podman image inspect "$IMAGE" | jq '.[0] | .Config + {Healthcheck: (.Healthcheck // .Config.Healthcheck)}')
echo "$cfg" | jq -c '{User, ExposedPorts, Entrypoint, Cmd, Healthcheck: .Healthcheck.Test}'
[ "$(echo "$cfg" | jq -r .User)" = "10001:10001" ] || fail "image user is not 10001:10001"
echo "$cfg" | jq -e '.ExposedPorts | has("8080/tcp")' >/dev/null || fail "8080/tcp not exposed"
echo "$cfg" | jq -e '.Healthcheck.Test | join(" ") | test("/healthz")' >/dev/null || fail "no HEALTHCHECK on /healthz"
ok "non-root user, EXPOSE 8080, HEALTHCHECK on /healthz"

step "run (read-only root filesystem, tmpfs /tmp)"
podman run -d --name "$NAME" "${RUN_FLAGS[@]}" --read-only --tmpfs /tmp --cap-drop ALL \
  --security-opt no-new-privileges -p "127.0.0.1:$PORT:8080" \
  -e MULTIBODY_WORKERS=2 -e MULTIBODY_QUEUE=16 "$IMAGE" >/dev/null
base=http://127.0.0.1:$PORT
t0=$(date +%s%N)
for _ in $(seq 1 100); do
  if curl -fsS -o /dev/null "$base/healthz" 2>/dev/null; then break; fi
  if [ "$(podman inspect --format '{{.State.Running}}' "$NAME")" != true ]; then
    podman logs "$NAME" >&2; fail "container exited early"
  fi
  sleep 0.1
done
curl -fsS "$base/healthz" >/dev/null || { podman logs "$NAME" >&2; fail "/healthz never answered"; }
ok "/healthz answered after $(( ($(date +%s%N) - t0) / 1000000 )) ms: $(curl -fsS "$base/healthz")"
ok "/readyz: $(curl -fsS "$base/readyz")"
podman healthcheck run "$NAME" && ok "podman healthcheck run: healthy"
[ "$(podman exec "$NAME" id -u)" = 10001 ] && ok "process runs as uid 10001"
[ "$(podman inspect --format '{{.HostConfig.ReadonlyRootfs}}' "$NAME")" = true ] || fail "root filesystem is not read-only"
podman exec "$NAME" sh -c 'echo probe > /tmp/probe && rm /tmp/probe' || fail "/tmp is not writable"
ok "read-only root filesystem, writable /tmp, serving"

step "POST examples/two_view.json"
resp=$(curl -fsS -X POST "$base/v1/two-view" -H 'content-type: application/json' --data-binary @examples/two_view.json)
n=$(jq '.x1 | length' examples/two_view.json)
echo "$resp" | jq -c '{motions, labels: (.labels | length), fundamental_matrices: (.fundamental_matrices | length)}'
[ "$(echo "$resp" | jq '.motions')" = 2 ] || fail "two-view: motions != 2"
[ "$(echo "$resp" | jq '.labels | length')" = "$n" ] || fail "two-view: labels count != $n"
[ "$(echo "$resp" | jq '.fundamental_matrices | length')" = 2 ] || fail "two-view: fundamental matrices != 2"
# Perfect segmentation up to a relabelling: exactly one distinct (label, true label) pair per motion.
pairs=$(jq -n --argjson r "$resp" --slurpfile t examples/two_view.truth.json '[$r.labels, $t[0].labels] | transpose | unique | length')
[ "$pairs" = 2 ] || fail "two-view: labels disagree with examples/two_view.truth.json ($pairs label pairs)"
ok "two-view: 2 motions, $n labels, segmentation matches the ground truth"

step "POST examples/multi_frame.json"
resp=$(curl -fsS -X POST "$base/v1/multi-frame" -H 'content-type: application/json' --data-binary @examples/multi_frame.json)
n=$(jq '.frames[0] | length' examples/multi_frame.json)
echo "$resp" | jq -c '{motions, labels: (.labels | length), method, converged, motions_detail: (.motions_detail | length)}'
[ "$(echo "$resp" | jq '.motions')" = 2 ] || fail "multi-frame: motions != 2"
[ "$(echo "$resp" | jq '.labels | length')" = "$n" ] || fail "multi-frame: labels count != $n"
[ "$(echo "$resp" | jq '.motions_detail | length')" = 2 ] || fail "multi-frame: motions_detail != 2"
pairs=$(jq -n --argjson r "$resp" --slurpfile t examples/multi_frame.truth.json '[$r.labels, $t[0].labels] | transpose | unique | length')
[ "$pairs" = 2 ] || fail "multi-frame: labels disagree with examples/multi_frame.truth.json ($pairs label pairs)"
ok "multi-frame: 2 motions, $n labels, segmentation matches the ground truth"

step "/metrics"
metrics=$(curl -fsS "$base/metrics")
echo "$metrics" | grep -c . | xargs printf 'ok: /metrics has %s lines\n'

step "SIGTERM during a solve (drain)"
# A solve of a few seconds (20000 correspondences, 3 motions), made by the image's own binary, in flight
# when SIGTERM arrives: it must still be answered 200, then the server exits 0.
podman exec "$NAME" multibody synth two-view --motions 3 --points 20000 --noise 1 --seed 3 --give-motions \
  > "$CACHE/drain.json"
curl -s -o /dev/null -w '%{http_code}' -X POST "$base/v1/two-view" -H 'content-type: application/json' \
  --data-binary @"$CACHE/drain.json" > "$CACHE/drain.status" &
curl_pid=$!
for _ in $(seq 1 100); do
  [ "$(curl -fsS "$base/metrics" | awk '/^multibody_solves_in_flight / {print $2}')" = 1 ] && break
  sleep 0.05
done
t0=$(date +%s%N)
podman kill --signal TERM "$NAME" >/dev/null
code=$(timeout 40 podman wait "$NAME") || fail "container did not exit within 40 s of SIGTERM"
ms=$(( ($(date +%s%N) - t0) / 1000000 ))
wait "$curl_pid" || true
podman logs "$NAME" 2>&1 | tail -n 3
[ "$(cat "$CACHE/drain.status")" = 200 ] || fail "in-flight solve got $(cat "$CACHE/drain.status") instead of 200"
[ "$code" = 0 ] || fail "exit code $code after SIGTERM"
podman logs "$NAME" 2>&1 | grep -q 'shut down cleanly' || fail "no 'shut down cleanly' in the log"
ok "the in-flight solve was answered 200; exited 0 in $ms ms after SIGTERM, log says 'shut down cleanly'"

if [ "$SCALE" = 1 ]; then
  step "scale-out: 3 replicas behind nginx (docker/nginx.conf)"
  mkdir -p "$CACHE/nginx"
  cat > "$CACHE/nginx/Dockerfile" <<'NGINX'
ARG RUNTIME_IMAGE=localhost/bookworm-slim:local
FROM ${RUNTIME_IMAGE}
RUN apt-get update && apt-get install -y --no-install-recommends nginx-light && rm -rf /var/lib/apt/lists/*
CMD ["nginx", "-g", "daemon off;"]
NGINX
  if ! podman image exists localhost/nginx:verify; then
    podman build --isolation chroot --format docker --build-arg RUNTIME_IMAGE="$BASE_IMAGE" \
      -t localhost/nginx:verify "$CACHE/nginx" >/dev/null 2>&1 || fail "local nginx image build (apt-get in build)"
  fi
  podman network create "$NAME" >/dev/null
  for i in 1 2 3; do
    podman run -d --name "$NAME-r$i" "${RUN_FLAGS[@]}" --read-only --tmpfs /tmp --network "$NAME" \
      --network-alias replica -e MULTIBODY_WORKERS=1 "$IMAGE" >/dev/null 2>&1
  done
  for i in 1 2 3; do
    for _ in $(seq 1 100); do
      podman exec "$NAME-r$i" curl -fsS -o /dev/null http://127.0.0.1:8080/healthz 2>/dev/null && break
      sleep 0.1
    done
  done
  podman run -d --name "$NAME-proxy" "${RUN_FLAGS[@]}" --network "$NAME" \
    -v "$PWD/docker/nginx.conf:/etc/nginx/nginx.conf:ro" -p "127.0.0.1:$PROXY_PORT:8081" localhost/nginx:verify >/dev/null
  proxy=http://127.0.0.1:$PROXY_PORT
  for _ in $(seq 1 100); do curl -fsS -o /dev/null "$proxy/proxy-healthz" 2>/dev/null && break; sleep 0.1; done
  curl -fsS -o /dev/null "$proxy/proxy-healthz" || { podman logs "$NAME-proxy" >&2; fail "nginx did not start"; }
  ok "nginx $(podman exec "$NAME-proxy" nginx -v 2>&1 | sed 's/.*nginx\///') on 127.0.0.1:$PROXY_PORT, /readyz through it: $(curl -fsS "$proxy/readyz")"
  served() { podman exec "$NAME-r$1" curl -fsS http://127.0.0.1:8080/metrics \
    | awk '/^multibody_http_requests_total\{method="POST",route="\/v1\/two-view",status="200"\}/ {print $2}'; }
  post_many() {
    local codes
    codes=$(for _ in $(seq 1 "$1"); do
      curl -s -o /dev/null -w '%{http_code}\n' -X POST "$proxy/v1/two-view" -H 'content-type: application/json' \
        --data-binary @examples/two_view.json
    done | sort | uniq -c | tr -s ' ' | tr '\n' ',')
    echo "$codes"
  }
  codes=$(post_many 30)
  [ "$codes" = " 30 200," ] || fail "through nginx: status counts $codes"
  counts="$(served 1) $(served 2) $(served 3)"
  for n in $counts; do [ "${n:-0}" -ge 1 ] || fail "a replica got no request (per-replica counts: $counts)"; done
  ok "30/30 POST /v1/two-view through nginx answered 200; per-replica counts: $counts"
  podman kill --signal TERM "$NAME-r2" >/dev/null
  code=$(timeout 20 podman wait "$NAME-r2") || fail "replica 2 did not stop"
  [ "$code" = 0 ] || fail "replica 2 exit code $code"
  codes=$(post_many 20)
  [ "$codes" = " 20 200," ] || fail "after stopping a replica: status counts $codes"
  ok "replica 2 stopped by SIGTERM (exit 0); 20/20 more through nginx answered 200; counts of 1 and 3: $(served 1) $(served 3)"
fi

printf '\nverify.sh: all checks passed\n' 
