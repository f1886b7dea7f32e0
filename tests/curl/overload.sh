#!/usr/bin/env bash
# A full queue answers 503 overloaded with Retry-After at once (no waiting, no crash), and readiness
# reports it; the service recovers when the slow solve ends.
. "$(dirname "$0")/lib.sh"

slow_request "$WORK/slow.json"
start_server overload --workers 1 --queue 0
curl -s -o "$WORK/slow.out" -w '%{http_code}' -X POST "$BASE/v1/two-view" \
  -H 'content-type: application/json' --data-binary "@$WORK/slow.json" >"$WORK/slow.status" &
SLOW=$!
wait_for 60 in_flight 1
got=$(post /v1/two-view "$EXAMPLE"); expect_error 503 overloaded
grep -qi '^retry-after: 1' "$WORK/headers" || fail "503 without Retry-After"
got=$(curl -s -o "$WORK/body" -D "$WORK/headers" -w '%{http_code}' "$BASE/readyz"); expect_error 503 overloaded
[ "$(curl -s -o /dev/null -w '%{http_code}' "$BASE/healthz")" = 200 ] || fail "healthz while overloaded"
wait "$SLOW"
[ "$(cat "$WORK/slow.status")" = 200 ] || fail "the slow solve: $(cat "$WORK/slow.status")"
got=$(post /v1/two-view "$EXAMPLE"); [ "$got" = 200 ] || fail "no recovery: $got"
metric_line 'multibody_http_requests_total{method="POST",route="/v1/two-view",status="503"} 1' \
  || fail "the 503 is not counted"
stop_server "$PID"
echo "overload: ok"
