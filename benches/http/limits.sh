#!/usr/bin/env bash
# The extremes of every documented limit against the release binary with --deadline-ms 3000 (2
# workers): prints the table of BENCHMARKS.md "Resource bounds" (request, status, seconds, peak RSS)
# and fails unless every answer is 200, 413, 422 or 504 within 5 s, the server's peak RSS stays
# under 1 GiB and /healthz answers afterwards. About half a minute.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo test --release --test http_limits -- --ignored --nocapture the_extremes 2>&1 |
  grep -E '^\||^server peak|^test result|panicked'
