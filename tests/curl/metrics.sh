#!/usr/bin/env bash
# /metrics reflects the requests made: counts per route and status, histogram counts, pool gauges.
# The server logs JSON lines here: each request's line has its status, route and request id.
. "$(dirname "$0")/lib.sh"

start_server metrics --log-format json
for _ in 1 2 3; do post /v1/two-view "$EXAMPLE" >/dev/null; done
printf '{' >"$WORK/bad.json"
post /v1/two-view "$WORK/bad.json" >/dev/null
curl -s -o /dev/null "$BASE/nowhere"
curl -s "$BASE/metrics" >"$WORK/metrics.txt"
expect_line() { grep -qxF "$1" "$WORK/metrics.txt" || fail "missing: $1"; }
expect_line 'multibody_http_requests_total{method="POST",route="/v1/two-view",status="200"} 3'
expect_line 'multibody_http_requests_total{method="POST",route="/v1/two-view",status="400"} 1'
expect_line 'multibody_http_requests_total{method="GET",route="unmatched",status="404"} 1'
expect_line 'multibody_http_request_duration_seconds_count{method="POST",route="/v1/two-view",status="200"} 3'
expect_line 'multibody_http_request_duration_seconds_bucket{method="POST",route="/v1/two-view",status="200",le="+Inf"} 3'
expect_line 'multibody_solves_in_flight 0'
expect_line 'multibody_solve_queue_depth 0'
grep -q '^# TYPE multibody_http_request_duration_seconds histogram$' "$WORK/metrics.txt" || fail "no histogram TYPE"
stop_server "$PID"
jq -e -s 'map(select(.span.route == "/v1/two-view" and .fields.status == 200 and (.span.request_id | length) == 36))
  | length == 3' "$WORK/metrics.log" >/dev/null || fail "JSON request logs: $(head -c 600 "$WORK/metrics.log")"
echo "metrics: ok"
