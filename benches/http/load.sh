#!/usr/bin/env bash
# HTTP load benchmark (BENCHMARKS.md, "HTTP service"): wrk on loopback against the release binary.
#   1. in-process baseline: the same solves on 2 threads (cargo bench --bench http_baseline);
#   2. POST examples/two_view.json at 1, 16 and 64 connections for $DURATION (default 30s) each, with
#      the server's defaults; status counts from /metrics; peak RSS (VmHWM) of the server;
#   3. overload: --workers 1 --queue 0 at 64 connections for 10s: 503s expected, no timeouts or crashes.
# The machine may be shared: each run also prints the CPU seconds used by the server, by wrk and by
# every other process during the run (from /proc), so contention is visible in the numbers.
# Usage: cargo build --release && bash benches/http/load.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=target/release/multibody
DURATION=${DURATION:-30s}
BODY_FILE=examples/two_view.json
LOG=$(mktemp)
PID=
trap '[ -n "$PID" ] && kill -TERM "$PID" 2>/dev/null; rm -f "$LOG" "$LOG.wrk" "$LOG.time"' EXIT
TICK=$(getconf CLK_TCK)

machine_busy() { awk '/^cpu /{print $2+$3+$4+$7+$8+$9}' /proc/stat; }   # user nice system irq softirq steal
process_cpu() { awk '{print $14+$15}' "/proc/$1/stat"; }                  # utime + stime

start() {
  : >"$LOG"   # the previous server's "listening" line must not be read as this one's
  "$BIN" serve --addr 127.0.0.1:0 "$@" 2>"$LOG" &
  PID=$!
  until grep -q 'listening' "$LOG"; do sleep 0.05; done
  BASE="http://$(grep -o 'listening addr=[0-9.:]*' "$LOG" | head -n1 | cut -d= -f2)"
}

stop() {
  echo "server peak RSS: $(grep VmHWM "/proc/$PID/status" | awk '{print $2, $3}')"
  echo "server answers by status:"
  curl -s "$BASE/metrics" | grep '^multibody_http_requests_total{method="POST"' || true
  kill -TERM "$PID"
  local status=0
  wait "$PID" || status=$?
  echo "server exit status: $status"
  PID=
}

load() {
  local connections=$1 threads=$2 duration=$3
  echo "== wrk -t$threads -c$connections -d$duration --latency (POST $BODY_FILE)"
  local busy0 server0
  busy0=$(machine_busy); server0=$(process_cpu "$PID")
  BODY=$BODY_FILE /usr/bin/time -f '%U %S' -o "$LOG.time" wrk -t"$threads" -c"$connections" -d"$duration" \
    --latency -s benches/http/post.lua "$BASE/v1/two-view"
  local busy1 server1
  busy1=$(machine_busy); server1=$(process_cpu "$PID")
  awk -v b=$((busy1 - busy0)) -v s=$((server1 - server0)) -v tick="$TICK" '{ w = $1 + $2;
    printf "CPU seconds during the run: server %.1f, wrk %.1f, other processes %.1f\n", s / tick, w, b / tick - s / tick - w }' \
    "$LOG.time"
}

echo "== machine: $(nproc) cores; commit $(git rev-parse --short HEAD)"
busy0=$(machine_busy)
THREADS=2 SECONDS=10 /usr/bin/time -f '%U %S' -o "$LOG.time" cargo bench -q --bench http_baseline
awk -v b=$(($(machine_busy) - busy0)) -v tick="$TICK" '{ printf "CPU seconds during the run: baseline %.1f, other processes %.1f\n", $1 + $2, b / tick - $1 - $2 }' "$LOG.time"
start
load 1 1 "$DURATION"
load 16 2 "$DURATION"
load 64 2 "$DURATION"
stop
echo "== overload: --workers 1 --queue 0"
start --workers 1 --queue 0
load 64 2 10s
stop
