#!/usr/bin/env bash
# The hard real two-view scenes of issue 32, made synthetic (our generator, seeded; 20 seeds each):
# two bodies that move alike beside a third, a small body among wrong matches. Each scene is written
# with its truth by benches/synth_pairs.sh and solved with n given by `multibody eval DIR --two-view`,
# which prints the mean misclassification and how many answers hold a motion of fewer than 8 points
# with the default model (`auto`); the translating scenes also with `--general` (the general model
# only) and `--translation` (the model of bodies that only translate).
#   [BIN=target/release/multibody] bash benches/hard_scenes.sh [OUT]
set -euo pipefail
out=${1:-target/hard_scenes}
bin=${BIN:-target/release/multibody}
export BIN=$bin
here=$(dirname "$0")
scene() {
  local name=$1 motions=$2 outliers=$3; shift 3
  rm -rf "${out:?}/$name"
  NOISE=1 bash "$here/synth_pairs.sh" "$out/$name" "$motions" "$outliers" 20 "$@"
  echo "## $name: $motions motions, $outliers wrong, 1 px, $*"
  "$bin" --threads 1 eval "$out/$name" --two-view | grep -E '^\| all \| all|fewer than 8'
  if [ -n "${TRANSLATION:-}" ]; then
    echo "## $name, the general model only (motion_model: general)"
    "$bin" --threads 1 eval "$out/$name" --two-view --general | grep -E '^\| all \| all|fewer than 8'
    echo "## $name, the translational model (motion_model: translation)"
    "$bin" --threads 1 eval "$out/$name" --two-view --translation | grep -E '^\| all \| all|fewer than 8'
  fi
}
# Bodies 0 and 1 (60 matches each) move alike: body 1 turns a further 3-6 degrees (F_0 explains body
# 1 within a median 1.7-3.4 px); a third body of 120 matches.
for alike in 3 4 6; do
  scene "alike${alike}" 3 0.5 --sizes 60,60,120 --alike "$alike"
done
# A small body: 30 matches (5 % of all) beside two of 150, or beside one of 285, among 50 % wrong.
scene small3 3 0.5 --sizes 150,150,30
scene small2 2 0.5 --sizes 285,30
# Bodies that only translate, each spanning the whole image (cars and camera driving straight, seen
# interleaved), 100 matches each among 40 % wrong: solved by the default, the general and the
# translational model.
TRANSLATION=1 scene translating2 2 0.4 --layout interleaved --translating
TRANSLATION=1 scene translating3 3 0.4 --layout interleaved --translating
