#!/usr/bin/env bash
# Happy paths: the two-view and multi-frame examples recover the true labels; the SVG picture; health, readiness,
# OpenAPI, request ids, gzip; the binary without arguments serves (configured by env vars).
. "$(dirname "$0")/lib.sh"

MULTIBODY_ADDR=127.0.0.1:0 "$MULTIBODY_BIN" 2>"$WORK/default.log" &
PID=$!; SERVER_PIDS+=("$PID")
wait_for 60 grep -q 'listening' "$WORK/default.log"
BASE="http://$(bound_addr "$WORK/default.log")"
[[ "$BASE" == http://127.0.0.1:* ]] || fail "MULTIBODY_ADDR ignored: $BASE"

got=$(post /v1/two-view "$EXAMPLE")
[ "$got" = 200 ] || fail "two-view: $got $(head -c 300 "$WORK/body")"
jq -e --slurpfile truth "$TRUTH" '.motions == 2 and .labels == $truth[0].labels' "$WORK/body" >/dev/null \
  || fail "labels differ from the truth"
grep -qi '^content-type: application/json' "$WORK/headers" || fail "two-view content type"
grep -qi '^x-request-id: ' "$WORK/headers" || fail "no x-request-id"

got=$(post /v1/two-view "$EXAMPLE" -H 'x-request-id: trace-me-42' --compressed)
[ "$got" = 200 ] || fail "compressed two-view: $got"
grep -qi '^content-encoding: gzip' "$WORK/headers" || fail "not gzipped"
grep -qi '^x-request-id: trace-me-42' "$WORK/headers" || fail "request id not propagated"
jq -e --slurpfile truth "$TRUTH" '.labels == $truth[0].labels' "$WORK/body" >/dev/null || fail "gzipped labels"
grep -q 'request_id=trace-me-42' "$WORK/default.log" || fail "request id not in the logs"

got=$(post /v1/multi-frame "$REPO/examples/multi_frame.json")
[ "$got" = 200 ] || fail "multi-frame: $got $(head -c 300 "$WORK/body")"
jq -e --slurpfile truth "$REPO/examples/multi_frame.truth.json" \
  '.motions == 2 and .labels == $truth[0].labels and (.motions_detail | length) == 2' "$WORK/body" >/dev/null \
  || fail "multi-frame labels differ from the truth"

# The picture: Accept image/svg+xml (gzipped on the wire) is byte for byte what `multibody plot` draws.
CARS1="$REPO/examples/hopkins155_cars1_two_view"
got=$(post /v1/two-view "$CARS1.json" -H 'accept: image/svg+xml' --compressed)
[ "$got" = 200 ] || fail "two-view svg: $got $(head -c 300 "$WORK/body")"
grep -qi '^content-type: image/svg+xml' "$WORK/headers" || fail "svg content type"
grep -qi '^content-encoding: gzip' "$WORK/headers" || fail "svg not gzipped"
"$MULTIBODY_BIN" plot "$CARS1.json" "$CARS1.response.json" | cmp - "$WORK/body" || fail "served svg differs from multibody plot"

[ "$(curl -s "$BASE/healthz" | jq -r .status)" = ok ] || fail healthz
[ "$(curl -s "$BASE/readyz" | jq -r .status)" = ready ] || fail readyz
curl -s "$BASE/openapi.yaml" | cmp - "$REPO/openapi/openapi.yaml" || fail "openapi.yaml differs"
stop_server "$PID"
echo "happy: ok"
