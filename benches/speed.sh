#!/usr/bin/env bash
# The speed table of issue 33 in one run, one core per solve, each peer in the same run:
#   1. two views, 2 motions, 40 % wrong matches, 0.5 px, 300 / 3 000 / 30 000 / 100 000 matches: ours
#      against OpenCV's sequential USAC_MAGSAC (benches/two_view_speed.py, medians over 5 seeds), and the
#      growth exponent of our time from 300 to 100 000 (issue 33's range);
#   2. Hopkins155 multi-frame, the default method, whole run: ours (`multibody eval DIR`) against
#      scikit-learn LSA (benches/lsa_peer.py);
#   3. multi-frame, 20 frames x 300 / 1 000 / 2 000 / 5 000 tracks (2 motions, 0.5 px): time and the
#      growth exponent (no peer);
#   4. multi-frame, a clip of 100 frames and 750 tracks with about half the entries missing (2 motions,
#      the simulated tracker of `synth multi-frame --missing 0.5`; no peer).
# Needs python3 with benches/requirements-baseline.txt installed (OpenCV, scikit-learn).
#   bash benches/speed.sh [path/to/multibody] [HOPKINS155_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$(realpath "${1:-target/release/multibody}")
hopkins=$(realpath "${2:-$here/../../shared/data/hopkins155}")
export MULTIBODY_THREADS=1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), one thread per solve"
echo
echo "## 1. Two views"
(cd "$here" && python3 two_view_speed.py --bin "$bin" --points 300,3000,30000,100000 --seeds 5)
echo
echo "## 2. Hopkins155 multi-frame, default method"
ours=$("$bin" eval "$hopkins" | grep -E '^\| all \| all|^time')
echo "ours: $(echo "$ours" | tr '\n' ' ')"
python3 "$here/lsa_peer.py" "$hopkins"
echo
echo "## 3. Multi-frame, 20 frames x P tracks"
: >"$dir/p"
for p in 300 1000 2000 5000; do
  "$bin" synth multi-frame --motions 2 --points "$((p / 2))" --frames 20 --noise 0.5 --seed 1 --give-motions >"$dir/req.json"
  s=$("$bin" multi-frame "$dir/req.json" | jq '.timings_ms.total / 1000')
  printf '| %s tracks | %.2f s |\n' "$p" "$s"
  echo "$p $s" >>"$dir/p"
done
awk '{ x = log($1); y = log($2); n++; sx += x; sy += y; sxx += x*x; sxy += x*y }
     END { printf "fitted exponent of time in P: %.2f\n", (n*sxy - sx*sy) / (n*sxx - sx*sx) }' "$dir/p"
echo
echo "## 4. Multi-frame, 100 frames x 750 tracks, half the entries missing"
"$bin" synth multi-frame --motions 2 --points 375 --frames 100 --noise 0.5 --missing 0.5 --seed 1 --give-motions >"$dir/clip.json"
missing=$(jq '[.frames[][] | select(. == null)] | length' "$dir/clip.json")
s=$("$bin" multi-frame "$dir/clip.json" | jq '.timings_ms.total / 1000')
printf '| 100 frames, 750 tracks, %s of 75 000 entries missing | %.2f s |\n' "$missing" "$s"
