#!/usr/bin/env bash
# HTTP soak and fault run (BENCHMARKS.md, "HTTP service: soak"): wrk on loopback against the release
# binary.
#   1. soak: $SEGMENTS (default 10) back-to-back wrk runs of $SEGMENT (default 60s) each, $CONNECTIONS
#      (default 24) connections POSTing examples/two_view.json to a server with --workers 2 --queue 16.
#      benches/http/soak.lua alternates 10 s bursts (no think time: more requests than workers + queue,
#      so the queue fills and the excess gets the designed 503) with 20 s of light load (200 ms think
#      time); after a 503 a client waits $RETRY_AFTER_MS (default 1000 = Retry-After; 0: retry at
#      once, a 503 storm). Per segment: requests, p50/p99, 503s, socket errors. Every 10 s: the server's RSS.
#      Checks: no 5xx but 503 (from /metrics), RSS at the end within 10 % of RSS after the first
#      segment (warm-up).
#   2. fault: SIGTERM while wrk is loading the server and a seconds-long solve is in flight: the
#      in-flight solve must answer 200, the process must exit 0, and new connections must be refused.
# Usage: cargo build --release && bash benches/http/soak.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=target/release/multibody
SEGMENTS=${SEGMENTS:-10}
SEGMENT=${SEGMENT:-60s}
CONNECTIONS=${CONNECTIONS:-24}
BODY_FILE=examples/two_view.json
WORK=$(mktemp -d)
PID=
SAMPLER=
trap '[ -n "$SAMPLER" ] && kill "$SAMPLER" 2>/dev/null; [ -n "$PID" ] && kill -TERM "$PID" 2>/dev/null; rm -rf "$WORK"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

start() {
  : >"$WORK/server.log"
  "$BIN" serve --addr 127.0.0.1:0 "$@" 2>"$WORK/server.log" &
  PID=$!
  until grep -q 'listening' "$WORK/server.log"; do sleep 0.05; done
  BASE="http://$(grep -o 'listening addr=[0-9.:]*' "$WORK/server.log" | head -n1 | cut -d= -f2)"
}

TICK=$(getconf CLK_TCK)
machine_busy() { awk '/^cpu /{print $2+$3+$4+$7+$8+$9}' /proc/stat; }   # user nice system irq softirq steal
process_cpu() { awk '{print $14+$15}' "/proc/$1/stat"; }                  # utime + stime

rss_kb() { awk '/^VmRSS/ {print $2}' "/proc/$1/status"; }

# sample_rss PID FILE: append "seconds rss_kb" every 10 s until the process is gone.
sample_rss() {
  local start=$SECONDS
  while [ -e "/proc/$1" ]; do
    echo "$((SECONDS - start)) $(rss_kb "$1")" >>"$2"
    sleep 10
  done
}

# status_counts: "status count" of every POST answer so far, from /metrics.
status_counts() {
  curl -s "$BASE/metrics" | sed -n 's/^multibody_http_requests_total{method="POST",route="[^"]*",status="\([0-9]*\)"} \([0-9]*\)$/\1 \2/p' |
    awk '{n[$1] += $2} END {for (s in n) print s, n[s]}' | sort
}

echo "== machine: $(nproc) cores (shared with other jobs), $(date -u +%FT%TZ), commit $(git rev-parse --short HEAD)"
export RETRY_AFTER_MS=${RETRY_AFTER_MS:-1000}
echo "== soak: $SEGMENTS x $SEGMENT, $CONNECTIONS connections, --workers 2 --queue 16, retry after a 503: $RETRY_AFTER_MS ms"
start --workers 2 --queue 16
sample_rss "$PID" "$WORK/rss" &
SAMPLER=$!
busy0=$(machine_busy); server0=$(process_cpu "$PID"); wall0=$SECONDS
printf '%-8s %9s %9s %10s %10s %8s %8s\n' segment requests req/s p50 p99 non-2xx errors
for i in $(seq 1 "$SEGMENTS"); do
  BODY=$BODY_FILE wrk -t2 -c"$CONNECTIONS" -d"$SEGMENT" --timeout 30s --latency -s benches/http/soak.lua \
    "$BASE/v1/two-view" >"$WORK/wrk.$i"
  awk -v seg="$i" '
    /requests in/ {req = $1}
    /^Requests\/sec/ {rate = $2}
    /^ +50%/ {p50 = $2}
    /^ +99%/ {p99 = $2}
    /Non-2xx/ {non2xx = $5}
    /Socket errors/ {errors = $0; sub(/.*Socket errors: /, "", errors); gsub(/ /, "", errors)}
    END {printf "%-8s %9s %9s %10s %10s %8s %8s\n", seg, req, rate, p50, p99, non2xx + 0, (errors == "" ? "0" : errors)}' \
    "$WORK/wrk.$i"
  [ "$i" = 1 ] && WARM_RSS=$(rss_kb "$PID")
done
END_RSS=$(rss_kb "$PID")
busy1=$(machine_busy); server1=$(process_cpu "$PID")
echo "CPU seconds over $((SECONDS - wall0)) s: machine $(((busy1 - busy0) / TICK)) of $(((SECONDS - wall0) * $(nproc))), server $(((server1 - server0) / TICK)) (the rest: wrk and other processes)"
echo "answers by status: $(status_counts | tr '\n' ' ')"
echo "RSS (kB) every 10 s: $(awk '{print $2}' "$WORK/rss" | tr '\n' ' ')"
echo "RSS after warm-up (first segment) ${WARM_RSS} kB, at the end ${END_RSS} kB, peak $(awk '/^VmHWM/ {print $2}' "/proc/$PID/status") kB"
bad=$(status_counts | awk '$1 >= 500 && $1 != 503 {n += $2} END {print n + 0}')
[ "$bad" = 0 ] || fail "$bad answers were 5xx other than 503"
[ "$END_RSS" -le $((WARM_RSS * 110 / 100)) ] || fail "RSS grew from $WARM_RSS to $END_RSS kB"
kill "$SAMPLER"; SAMPLER=
kill -TERM "$PID"; status=0; wait "$PID" || status=$?; PID=
[ "$status" = 0 ] || fail "exit status $status"
echo "soak: ok"

echo "== fault: SIGTERM under load with a seconds-long solve in flight"
"$BIN" synth two-view --motions 5 --points 20000 --seed 2 --give-motions >"$WORK/slow.json"
start --workers 2 --queue 16
# The slow solve first, so it holds a worker before wrk fills the queue.
curl -s -o "$WORK/slow.out" -w '%{http_code}' -X POST "$BASE/v1/two-view" -H 'content-type: application/json' \
  --data-binary "@$WORK/slow.json" >"$WORK/slow.status" &
SLOW=$!
until curl -s "$BASE/metrics" | grep -q '^multibody_solves_in_flight 1$'; do sleep 0.05; done
BODY=$BODY_FILE wrk -t2 -c"$CONNECTIONS" -d60s --timeout 30s -s benches/http/soak.lua "$BASE/v1/two-view" >"$WORK/wrk.fault" &
WRK=$!
sleep 2
before=$(status_counts | tr '\n' ' ')
kill -TERM "$PID"
until grep -q 'SIGTERM received' "$WORK/server.log"; do sleep 0.05; done
refused=no
for _ in $(seq 1 200); do
  if ! curl -s -o /dev/null --max-time 1 "$BASE/healthz"; then refused=yes; break; fi
  sleep 0.05
done
wait "$SLOW" || true
status=0; wait "$PID" || status=$?; PID=
kill -INT "$WRK" 2>/dev/null || true   # the server is gone: stop wrk retrying against a closed port
wait "$WRK" || true
echo "answers by status just before SIGTERM: $before"
echo "in-flight slow solve: HTTP $(cat "$WORK/slow.status"), $(jq '.labels | length' "$WORK/slow.out" 2>/dev/null || echo none) labels"
echo "new connections after SIGTERM refused: $refused; server exit status: $status"
echo "wrk during the fault run (its socket errors after the exit are the refused connections): $(grep -E 'requests in|Socket errors|Non-2xx' "$WORK/wrk.fault" | tr -s ' \n' ' ')"
[ "$(cat "$WORK/slow.status")" = 200 ] || fail "the in-flight solve got $(cat "$WORK/slow.status")"
[ "$refused" = yes ] || fail "connections still accepted after SIGTERM"
[ "$status" = 0 ] || fail "exit status $status after SIGTERM"
grep -q 'shut down cleanly' "$WORK/server.log" || fail "no clean shutdown logged"
echo "fault: ok"
