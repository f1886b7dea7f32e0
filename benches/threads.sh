#!/usr/bin/env bash
# One request's wall time on 1 and on 2 threads, runs alternated, median per row: multi-frame (Hopkins155
# cars1 and KT3DMoSeg Seq028_Clip01 from examples/, n given and estimated) and two views (synthetic 3 000
# and 30 000 matches, n given; Hopkins155 cars1's first and last frames, n estimated).
#   bash benches/threads.sh [BIN] [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-target/release/multibody}
RUNS=${2:-3}
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
python3 - "$DIR" <<'PY'
import json, sys
out = sys.argv[1]
for name, src in [("mf-cars1", "examples/hopkins155_cars1_multi_frame.json"),
                  ("mf-seq028", "examples/kt3dmoseg_seq028_clip01_multi_frame.json"),
                  ("tv-cars1", "examples/hopkins155_cars1_two_view.json")]:
    req = json.load(open(src))
    if name.startswith("mf"):
        json.dump(req, open(f"{out}/{name}-given.json", "w"))
    req.pop("motions", None)
    json.dump(req, open(f"{out}/{name}-estimated.json", "w"))
PY
"$BIN" synth two-view --motions 2 --points 1800 --outliers 0.4 --noise 0.5 --seed 0 --give-motions >"$DIR/tv-3000-given.json"
"$BIN" synth two-view --motions 2 --points 18000 --outliers 0.4 --noise 0.5 --seed 0 --give-motions >"$DIR/tv-30000-given.json"
echo "| request | 1 thread, s | 2 threads, s | speed-up |"
echo "|---|---|---|---|"
for f in "$DIR"/*.json; do
  name=$(basename "$f" .json)
  kind=multi-frame; [[ $name == tv-* ]] && kind=two-view
  declare -A times=([1]="" [2]="")
  for _ in $(seq "$RUNS"); do
    for t in 1 2; do
      s=$(date +%s.%N); "$BIN" --threads "$t" "$kind" "$f" >/dev/null; e=$(date +%s.%N)
      times[$t]+="$(echo "$e - $s" | bc) "
    done
  done
  med() { tr ' ' '\n' <<<"$1" | grep . | sort -g | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}'; }
  m1=$(med "${times[1]}"); m2=$(med "${times[2]}")
  printf '| %s | %.3f | %.3f | %.2fx |\n' "$name" "$m1" "$m2" "$(echo "$m1 / $m2" | bc -l)"
done
