#!/usr/bin/env bash
# HTTP load benchmark (BENCHMARKS.md, "HTTP service"): wrk on loopback against the release binary.
#   1. in-process baseline: the same solves on 2 threads (cargo bench --bench http_baseline);
#   2. POST examples/two_view.json at 1, 16 and 64 connections for $DURATION (default 30s) each, with
#      the server's defaults; status counts from /metrics; peak RSS (VmHWM) of the server;
#   3. overload: --workers 1 --queue 0 at 64 connections for 10s: 503s expected, no timeouts or crashes.
# Usage: cargo build --release && bash benches/http/load.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=target/release/multibody
DURATION=${DURATION:-30s}
BODY_FILE=examples/two_view.json
LOG=$(mktemp)
PID=
trap '[ -n "$PID" ] && kill -TERM "$PID" 2>/dev/null; rm -f "$LOG"' EXIT

start() {
  "$BIN" serve --addr 127.0.0.1:0 "$@" 2>"$LOG" &
  PID=$!
  until grep -q 'listening' "$LOG"; do sleep 0.05; done
  BASE="http://$(grep -o 'listening addr=[0-9.:]*' "$LOG" | head -n1 | cut -d= -f2)"
}

stop() {
  echo "busy processes now: $(busy)"
  echo "server peak RSS: $(grep VmHWM "/proc/$PID/status" | awk '{print $2, $3}')"
  echo "server answers by status:"
  curl -s "$BASE/metrics" | grep '^multibody_http_requests_total{method="POST"' || true
  kill -TERM "$PID"
  wait "$PID"
  echo "server exit status: $?"
  PID=
}

load() {
  local connections=$1 threads=$2 duration=$3
  echo "== wrk -t$threads -c$connections -d$duration --latency (POST $BODY_FILE)"
  BODY=$BODY_FILE wrk -t"$threads" -c"$connections" -d"$duration" --latency -s benches/http/post.lua \
    "$BASE/v1/two-view"
}

busy() { ps -eo pcpu,comm --sort=-pcpu | awk 'NR > 1 && $1 > 5 {printf "%s %s%%; ", $2, $1}'; }
echo "== machine: $(nproc) cores; load average: $(cut -d' ' -f1-3 /proc/loadavg); busy processes: $(busy)"
THREADS=2 SECONDS=10 cargo bench -q --bench http_baseline
start
load 1 1 "$DURATION"
load 16 2 "$DURATION"
load 64 2 "$DURATION"
stop
echo "== overload: --workers 1 --queue 0"
start --workers 1 --queue 0
load 64 2 10s
stop
