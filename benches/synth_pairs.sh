#!/usr/bin/env bash
# Write synthetic two-view pairs as a data folder (index.json, NAME.json with x1, x2, labels: 0 for a
# wrong match, k + 1 for motion k) that `multibody eval DIR --two-view` and
# benches/two_view_ransac_baseline.py both read, so that both score the very same pairs.
#   [POINTS=P] [NOISE=S] bash benches/synth_pairs.sh OUT MOTIONS OUTLIERS [SEEDS] [extra synth flags...]
# (POINTS: scene points, default 100 per motion, the wrong matches come on top; NOISE: pixel noise,
# default 0.5.)
set -euo pipefail
out=$1 motions=$2 outliers=$3 seeds=${4:-20}
shift $(( $# < 4 ? $# : 4 ))
bin=${BIN:-target/release/multibody}
points=${POINTS:-$((100 * motions))}
noise=${NOISE:-0.5}
mkdir -p "$out"
entries=()
for seed in $(seq 0 $((seeds - 1))); do
  name="synth_n${motions}_o${outliers}_s${seed}"
  "$bin" synth two-view --motions "$motions" --points "$points" --noise "$noise" --outliers "$outliers" \
    --seed "$seed" --truth "$out/$name.truth.json" "$@" >"$out/$name.request.json"
  jq -c --slurpfile t "$out/$name.truth.json" --arg name "$name" --argjson m "$motions" \
    '{name: $name, motions: $m, x1, x2, labels: [$t[0].labels[] | . + 1]}' "$out/$name.request.json" >"$out/$name.json"
  rm "$out/$name.request.json" "$out/$name.truth.json"
  entries+=("{\"name\": \"$name\", \"category\": \"synthetic\", \"motions\": $motions}")
done
(IFS=,; echo "{\"sequences\": [${entries[*]}]}") >"$out/index.json"
