#!/usr/bin/env bash
# Time and peak memory of one solve against the request's size, through the CLI (no deadline, one
# core): two views against N (2 motions, 0.5 px, default options), many frames against F (P = 300)
# and against P (F = 20), each with the exponent of a least-squares fit of log time on log size.
# "solve s" is the response's timings_ms.total; "wall s" and the peak RSS are the whole command's.
# Usage: bash benches/scaling.sh [path/to/multibody]   (default: target/release/multibody)
set -euo pipefail
export MULTIBODY_THREADS=1   # one core per solve (the CLI's default is every core)
bin=${1:-target/release/multibody}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

# run LABEL SIZE REQUEST KIND: print a table row, append "size seconds" to $dir/LABEL.
run() {
  local label=$1 size=$2 request=$3 kind=$4
  /usr/bin/time -f '%e %M' -o "$dir/time" "$bin" "$kind" "$request" >"$dir/out"
  read -r wall kb <"$dir/time"
  seconds=$(jq '.timings_ms.total / 1000' "$dir/out")
  printf '| %s | %s | %.3f | %s | %d |\n' "$label" "$size" "$seconds" "$wall" "$((kb / 1024))"
  echo "$size $seconds" >>"$dir/$label"
}

# exponent LABEL: slope of log(seconds) against log(size).
exponent() {
  awk '{ x = log($1); y = log($2); n++; sx += x; sy += y; sxx += x*x; sxy += x*y }
       END { printf "%s: fitted exponent %.2f\n", FILENAME, (n*sxy - sx*sy) / (n*sxx - sx*sx) }' "$dir/$1" |
    sed "s|$dir/||"
}

echo '| series | size | solve s | wall s | peak RSS MiB |'
echo '| --- | ---: | ---: | ---: | ---: |'
for n in 300 3000 30000 100000; do
  "$bin" synth two-view --motions 2 --points "$n" --noise 0.5 --seed 1 --give-motions >"$dir/req.json"
  run two-view-N "$n" "$dir/req.json" two-view
done
for f in 20 100 300 1000; do
  "$bin" synth multi-frame --motions 2 --points 150 --frames "$f" --noise 0.5 --seed 1 --give-motions >"$dir/req.json"
  run multi-frame-F "$f" "$dir/req.json" multi-frame
done
for p in 300 1000 2000 5000; do
  "$bin" synth multi-frame --motions 2 --points "$((p / 2))" --frames 20 --noise 0.5 --seed 1 --give-motions >"$dir/req.json"
  run multi-frame-P "$p" "$dir/req.json" multi-frame
done
echo
for s in two-view-N multi-frame-F multi-frame-P; do exponent "$s"; done
