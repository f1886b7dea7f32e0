#!/usr/bin/env bash
# Schema-driven API fuzzing (BENCHMARKS.md, "HTTP service: schemathesis"): schemathesis generates
# requests for every operation of openapi/openapi.yaml (valid and invalid ones) against the release
# binary and checks every response against the spec: no 5xx, documented status codes, content types,
# headers and schemas. Needs schemathesis (pip install schemathesis), so it is not part of CI.
# Usage: cargo build --release && bash benches/http/schemathesis.sh [max examples per operation, default 1000]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=target/release/multibody
EXAMPLES=${1:-1000}
LOG=$(mktemp)
PID=
trap '[ -n "$PID" ] && kill -TERM "$PID" 2>/dev/null; rm -f "$LOG"' EXIT
"$BIN" serve --addr 127.0.0.1:0 --workers 2 2>"$LOG" &
PID=$!
until grep -q 'listening' "$LOG"; do sleep 0.05; done
BASE="http://$(grep -o 'listening addr=[0-9.:]*' "$LOG" | head -n1 | cut -d= -f2)"
echo "== $(st --version), $(nproc) cores (shared), $(date -u +%FT%TZ), commit $(git rev-parse --short HEAD)"
# positive_data_acceptance is left out: a schema-valid request may rightly be refused with a
# documented 422 (too_few_points, degenerate_input), which that check counts as a failure.
st run openapi/openapi.yaml --url "$BASE" --checks all --exclude-checks positive_data_acceptance \
  --max-examples "$EXAMPLES" --seed 20240601 --workers 1 --request-timeout 60 --no-color
