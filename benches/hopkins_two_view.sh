#!/usr/bin/env bash
# Two-view on Hopkins155 (first and last frame of every sequence), in one run: the closed form, the
# default solver with n given and with n estimated, and the sequential-RANSAC OpenCV baseline.
#   bash benches/hopkins_two_view.sh [DATA_DIR]   (default ../shared/data/hopkins155)
set -euo pipefail
cd "$(dirname "$0")/.."
DATA=${1:-../shared/data/hopkins155}
cargo build --release -q
BIN=target/release/multibody
echo "## closed form (init algebraic, no refinement), n given"
"$BIN" eval "$DATA" --two-view --init algebraic --no-refine 2>/dev/null
echo "## default (init auto, refinement, spatial prior), n given"
"$BIN" eval "$DATA" --two-view 2>/dev/null
echo "## default, n estimated"
"$BIN" eval "$DATA" --two-view --estimate-motions 2>/dev/null
echo "## baseline: sequential RANSAC (OpenCV), 1 px"
python3 -m pip install -q -r benches/requirements-baseline.txt >/dev/null 2>&1 || true
python3 benches/two_view_ransac_baseline.py "$DATA" --threshold 1.0 2>/dev/null
