#!/usr/bin/env bash
# Graceful shutdown: after SIGTERM the server stops accepting connections, the in-flight solve still
# completes with 200, and the process exits 0.
. "$(dirname "$0")/lib.sh"

slow_request "$WORK/slow.json"
start_server shutdown
curl -s -o "$WORK/slow.out" -w '%{http_code}' -X POST "$BASE/v1/two-view" \
  -H 'content-type: application/json' --data-binary "@$WORK/slow.json" >"$WORK/slow.status" &
SLOW=$!
wait_for 60 in_flight 1
kill -TERM "$PID"
wait_for 30 grep -q 'SIGTERM received' "$WORK/shutdown.log"
wait_for 30 sh -c "! curl -s -o /dev/null '$BASE/healthz'"
wait "$SLOW"
[ "$(cat "$WORK/slow.status")" = 200 ] || fail "in-flight request: $(cat "$WORK/slow.status")"
jq -e '.motions == 5 and (.labels | length) == 20000' "$WORK/slow.out" >/dev/null || fail "incomplete response"
status=0
wait "$PID" || status=$?
[ "$status" = 0 ] || fail "exit status $status after SIGTERM"
grep -q 'shut down cleanly' "$WORK/shutdown.log" || fail "no clean shutdown logged"
echo "shutdown: ok"
