#!/usr/bin/env bash
# /metrics reflects the requests made: counts per route and status, histogram counts, pool gauges.
. "$(dirname "$0")/lib.sh"

start_server metrics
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
echo "metrics: ok"
