#!/usr/bin/env bash
# Bearer auth: with MULTIBODY_API_TOKEN set, /v1/* needs the token; health, readiness and metrics do not.
. "$(dirname "$0")/lib.sh"

export MULTIBODY_API_TOKEN=let-me-in
start_server auth
unset MULTIBODY_API_TOKEN
got=$(post /v1/two-view "$EXAMPLE"); expect_error 401 unauthorized
got=$(post /v1/two-view "$EXAMPLE" -H 'authorization: Bearer let-me-out'); expect_error 401 unauthorized
got=$(post /v1/two-view "$EXAMPLE" -H 'authorization: Bearer let-me-in')
[ "$got" = 200 ] || fail "with the token: $got"
for path in /healthz /readyz /metrics /openapi.yaml; do
  [ "$(curl -s -o /dev/null -w '%{http_code}' "$BASE$path")" = 200 ] || fail "$path needs no token"
done
stop_server "$PID"

status=0
"$MULTIBODY_BIN" serve --addr 127.0.0.1:0 --api-token '' 2>"$WORK/empty.log" || status=$?
[ "$status" = 2 ] || fail "an empty token must be refused at startup (status $status)"
grep -q 'must not be empty' "$WORK/empty.log" || fail "no reason given for the empty token"
echo "auth: ok"
