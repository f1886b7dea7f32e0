#!/usr/bin/env bash
# Every error code the service can produce (auth and overload have their own scripts), and a hunt for
# `internal`: odd bodies must never get a 500.
. "$(dirname "$0")/lib.sh"

start_server main
printf '{"x1": [[1, 2]' >"$WORK/truncated.json"
got=$(post /v1/two-view "$WORK/truncated.json"); expect_error 400 malformed_json

echo '{"x1": [[1, 2]], "x2": [[1, 2], [3, 4]]}' >"$WORK/lengths.json"
got=$(post /v1/two-view "$WORK/lengths.json"); expect_error 422 invalid_input
jq -e '.error.path == "x2"' "$WORK/body" >/dev/null || fail "invalid_input path"

# 3 motions need 24 points (8 per motion for the sampling start).
jq '.motions = 3 | .x1 = .x1[:20] | .x2 = .x2[:20]' "$EXAMPLE" >"$WORK/few.json"
got=$(post /v1/two-view "$WORK/few.json"); expect_error 422 too_few_points
jq -e '.error.message | test("24")' "$WORK/body" >/dev/null || fail "too_few_points does not say how many"

jq -n '[range(40)] | {x1: map([., 2 * . + 3]), x2: map([., 2 * . + 3])}' >"$WORK/line.json"
got=$(post /v1/two-view "$WORK/line.json"); expect_error 422 degenerate_input

got=$(CT=text/plain post /v1/two-view "$EXAMPLE"); expect_error 415 unsupported_media_type
got=$(post /v1/two-view "$EXAMPLE" -H 'accept: text/html'); expect_error 406 not_acceptable
got=$(curl -s -o "$WORK/body" -D "$WORK/headers" -w '%{http_code}' "$BASE/v1/nothing"); expect_error 404 not_found
got=$(curl -s -o "$WORK/body" -D "$WORK/headers" -w '%{http_code}' "$BASE/v1/two-view"); expect_error 405 method_not_allowed
grep -qi '^allow: POST' "$WORK/headers" || fail "405 without Allow"

for body in 'null' '[]' '{}' '{"x1": [], "x2": []}' '{"x1": [[1e999, 0]], "x2": [[0, 0]]}' \
    '{"x1": [[0, 0]], "x2": [[0, 0]], "motions": 0}' '{"x1": [[0, 0]], "x2": [[0, 0]], "options": {"seed": -1}}'; do
  printf '%s' "$body" >"$WORK/odd.json"
  got=$(post /v1/two-view "$WORK/odd.json")
  case "$got" in 4??) ;; *) fail "odd body $body got $got" ;; esac
  jq -e '.error.code != "internal"' "$WORK/body" >/dev/null || fail "internal for $body"
done
stop_server "$PID"

start_server small --max-body-bytes 2000
got=$(post /v1/two-view "$EXAMPLE"); expect_error 413 payload_too_large
stop_server "$PID"

start_server points --max-points 100
got=$(post /v1/two-view "$EXAMPLE"); expect_error 413 payload_too_large
stop_server "$PID"

slow_request "$WORK/slow.json"
start_server deadline --deadline-ms 50
got=$(post /v1/two-view "$WORK/slow.json"); expect_error 504 deadline_exceeded
stop_server "$PID"
echo "errors: ok"
