#!/usr/bin/env bash
# Regenerate the example requests (two-view and multi-frame) and their real responses (run after a solver change; the tests
# check that the stored responses still match what the service answers, timings aside).
#   bash examples/regenerate.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
BIN=target/release/multibody
"$BIN" synth two-view --motions 2 --points 300 --noise 0 --seed 1 --give-motions \
  --truth examples/two_view.truth.json >examples/two_view.json
# A real sequence: Hopkins155 cars1 (traffic, 2 motions, 307 points), first and last frame. The truth
# labels are renumbered 0..n-1 by first appearance, as the service numbers them.
HOPKINS=${HOPKINS:-../shared/data/hopkins155}
jq -c '{x1: .frames[0], x2: .frames[-1], motions: .motions, image_sizes: [.image_size, .image_size]}' "$HOPKINS/cars1.json" \
  >examples/hopkins155_cars1_two_view.json
jq -c '.labels as $l | (reduce $l[] as $x ([]; if index([$x]) then . else . + [$x] end)) as $order
  | {name, source, labels: [$l[] | . as $x | $order | index([$x])]}' "$HOPKINS/cars1.json" \
  >examples/hopkins155_cars1.truth.json
"$BIN" synth multi-frame --motions 2 --points 60 --frames 8 --noise 0 --seed 1 --give-motions \
  --truth examples/multi_frame.truth.json >examples/multi_frame.json
jq -c '{frames: .frames, motions: .motions, image_size: .image_size}' "$HOPKINS/cars1.json" >examples/hopkins155_cars1_multi_frame.json
# Real tracks with missing entries (null where the tracker lost a point): KT3DMoSeg Seq028_Clip01 (KITTI
# traffic, 2 motions, 15 frames, 242 tracks, 41% of the entries missing); no method given, so the
# service uses fused-lsa.
KT3D=${KT3D:-../shared/data/kt3dmoseg}
jq -c '{frames: .frames, motions: .motions}' "$KT3D/Seq028_Clip01.json" >examples/kt3dmoseg_seq028_clip01_multi_frame.json
jq -c '.labels as $l | (reduce $l[] as $x ([]; if index([$x]) then . else . + [$x] end)) as $order
  | {name, source, labels: [$l[] | . as $x | $order | index([$x])]}' "$KT3D/Seq028_Clip01.json" \
  >examples/kt3dmoseg_seq028_clip01.truth.json
LOG=$(mktemp)
"$BIN" serve --addr 127.0.0.1:0 2>"$LOG" &
PID=$!
trap 'kill -TERM "$PID"; rm -f "$LOG"' EXIT
until grep -q 'listening' "$LOG"; do sleep 0.05; done
BASE="http://$(grep -o 'listening addr=[0-9.:]*' "$LOG" | head -n1 | cut -d= -f2)"
curl -s -X POST "$BASE/v1/two-view" -H 'content-type: application/json' -d @examples/two_view.json \
  >examples/two_view.response.json
echo >>examples/two_view.response.json
curl -s -X POST "$BASE/v1/two-view" -H 'content-type: application/json' \
  -d @examples/hopkins155_cars1_two_view.json >examples/hopkins155_cars1_two_view.response.json
echo >>examples/hopkins155_cars1_two_view.response.json
for name in multi_frame hopkins155_cars1_multi_frame kt3dmoseg_seq028_clip01_multi_frame; do
  curl -s -X POST "$BASE/v1/multi-frame" -H 'content-type: application/json' -d @"examples/$name.json" \
    >"examples/$name.response.json"
  echo >>"examples/$name.response.json"
done

# The inline one_motion example of openapi/openapi.yaml: post its request line, rewrite its response line.
SPEC=openapi/openapi.yaml
sed -n '/# one_motion request/{n;s/^ *value: //p;}' "$SPEC" >"$LOG.req"
RESPONSE=$(curl -s -X POST "$BASE/v1/two-view" -H 'content-type: application/json' -d @"$LOG.req")
sed -i "/# one_motion response/{n;s|value: .*|value: $RESPONSE|;}" "$SPEC"
rm -f "$LOG.req"
