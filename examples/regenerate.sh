#!/usr/bin/env bash
# Regenerate the example requests and their real responses (run after a solver change; the tests
# check that the stored responses still match what the service answers, timings aside).
#   bash examples/regenerate.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
BIN=target/release/multibody
"$BIN" synth two-view --motions 2 --points 300 --noise 0 --seed 1 --give-motions \
  --truth examples/two_view.truth.json >examples/two_view.json
LOG=$(mktemp)
"$BIN" serve --addr 127.0.0.1:0 2>"$LOG" &
PID=$!
trap 'kill -TERM "$PID"; rm -f "$LOG"' EXIT
until grep -q 'listening addr=' "$LOG"; do sleep 0.05; done
BASE="http://$(grep -o 'listening addr=[0-9.:]*' "$LOG" | head -n1 | cut -d= -f2)"
curl -s -X POST "$BASE/v1/two-view" -H 'content-type: application/json' -d @examples/two_view.json \
  >examples/two_view.response.json
echo >>examples/two_view.response.json

# The inline one_motion example of openapi/openapi.yaml: post its request line, rewrite its response line.
SPEC=openapi/openapi.yaml
sed -n '/# one_motion request/{n;s/^ *value: //p;}' "$SPEC" >"$LOG.req"
RESPONSE=$(curl -s -X POST "$BASE/v1/two-view" -H 'content-type: application/json' -d @"$LOG.req")
sed -i "/# one_motion response/{n;s|value: .*|value: $RESPONSE|;}" "$SPEC"
rm -f "$LOG.req"
