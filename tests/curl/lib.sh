# Helpers sourced by the curl scripts. Needs: MULTIBODY_BIN (the binary), REPO (the repository root),
# curl and jq. Every server started here is stopped (SIGTERM, by pid) when the script exits.
set -euo pipefail

: "${MULTIBODY_BIN:?set MULTIBODY_BIN to the multibody binary}"
: "${REPO:?set REPO to the repository root}"
WORK=$(mktemp -d)
SERVER_PIDS=()

cleanup() {
  for pid in "${SERVER_PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# wait_for SECONDS COMMAND...: retry COMMAND every 50 ms until it succeeds (the timeout is a safety net).
wait_for() {
  local deadline=$((SECONDS + $1)); shift
  until "$@"; do
    [ "$SECONDS" -lt "$deadline" ] || fail "timed out waiting for: $*"
    sleep 0.05
  done
}

# start_server NAME [FLAGS...]: run `multibody serve` on a free loopback port; sets BASE and PID.
# Environment variables set by the caller (e.g. MULTIBODY_API_TOKEN) pass through.
start_server() {
  local name=$1; shift
  "$MULTIBODY_BIN" serve --addr 127.0.0.1:0 "$@" 2>"$WORK/$name.log" &
  PID=$!
  SERVER_PIDS+=("$PID")
  wait_for 60 grep -q 'listening' "$WORK/$name.log"
  BASE="http://$(bound_addr "$WORK/$name.log")"
}

# bound_addr LOG: the address in the server's "listening" line (text: addr=H:P; JSON: "addr":"H:P").
bound_addr() {
  grep -m1 'listening' "$1" | grep -oE 'addr"?[=:]"?[0-9.]+:[0-9]+' | grep -oE '[0-9.]+:[0-9]+'
}

# stop_server PID: SIGTERM, then the exit status must be 0.
stop_server() {
  kill -TERM "$1"
  local status=0
  wait "$1" || status=$?
  [ "$status" -eq 0 ] || fail "server $1 exited with $status"
}

# post PATH FILE [CURL ARGS...]: POST a file as $CT (default application/json); body in $WORK/body,
# headers in $WORK/headers; prints the status.
post() {
  local path=$1 file=$2; shift 2
  curl -s -o "$WORK/body" -D "$WORK/headers" -w '%{http_code}' -X POST "$BASE$path" \
    -H "content-type: ${CT:-application/json}" --data-binary "@$file" "$@"
}

# expect_error STATUS CODE: the last response ($WORK/body) is the JSON error CODE with STATUS $got.
expect_error() {
  [ "$got" = "$1" ] || fail "expected status $1, got $got: $(head -c 300 "$WORK/body")"
  jq -e --arg code "$2" '(.error.code == $code) and (.error.message | length > 0) and (keys == ["error"])' \
    "$WORK/body" >/dev/null || fail "expected error $2, got $(head -c 300 "$WORK/body")"
  grep -qi '^content-type: application/json' "$WORK/headers" || fail "error $2 is not application/json"
}

# metric_line LINE: the server at $BASE has exactly this line in its /metrics (fetched whole first:
# `curl | grep -q` can fail under pipefail when grep stops reading early).
metric_line() {
  curl -s -o "$WORK/metrics.now" "$BASE/metrics" && grep -qxF "$1" "$WORK/metrics.now"
}

# in_flight N: the server at $BASE reports N solves running.
in_flight() { metric_line "multibody_solves_in_flight $1"; }

# slow_request FILE: a request that takes seconds to solve (5 motions, 20000 points).
slow_request() { "$MULTIBODY_BIN" synth two-view --motions 5 --points 20000 --seed 2 --give-motions >"$1"; }

EXAMPLE="$REPO/examples/two_view.json"
TRUTH="$REPO/examples/two_view.truth.json"
