#!/usr/bin/env bash
# Run the fuzz targets one after another, one core each (the machine is shared), seeded from the
# examples; new interesting inputs land in fuzz/corpus/<target>/, crashes in fuzz/artifacts/<target>/.
# A per-input -timeout catches hangs early (the targets' own checks: 1 s budget + 4 s grace of the
# thread's CPU time, 120 s wall-clock).
# Usage: bash fuzz/run.sh [seconds per target, default 600] [targets..., default: body solve]
set -euo pipefail
cd "$(dirname "$0")"
SECONDS_PER_TARGET=${1:-600}
shift || true
TARGETS=("${@:-body}")
[ $# -eq 0 ] && TARGETS=(body solve)
mkdir -p corpus/body corpus/solve
cp ../examples/two_view.json ../examples/multi_frame.json corpus/body/
for target in "${TARGETS[@]}"; do
  extra=(-len_control=0 -max_len=4096)
  [ "$target" = body ] && extra=(-dict=body.dict -max_len=40000)
  echo "== $target for ${SECONDS_PER_TARGET}s ($(date -u +%FT%TZ))"
  cargo +nightly fuzz run -O "$target" -- -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 "${extra[@]}"
done
