#!/usr/bin/env python3
"""Sequential-RANSAC two-view motion-segmentation baseline (OpenCV findFundamentalMat).

For each sequence, only the first and the last frame are used (or the pair itself, for two-view files
with x1, x2, such as ../shared/data/adelaide_static or the folders `multibody eval --write-pairs`
writes). With n = the given number of motions, fit a fundamental matrix n times with OpenCV's RANSAC
(--method ransac) or USAC_MAGSAC (--method magsac), each time taking the inliers as one motion and
removing them. Then every point goes to the motion whose F gives the smallest Sampson distance; with
--outliers, a point that no fit took as an inlier gets -1 instead. The error is the fraction of
points mislabelled under the best one-to-one matching of predicted to true labels, true label 0 (a
wrong match) being a class of its own that only -1 matches, as in the Rust tool (src/eval.rs). The
table printed to stdout has the same form as the Rust `eval` tool's (`format_table`), so the two can
be compared line by line.

Run it from the repository root:

    python3 -m pip install -r benches/requirements-baseline.txt && \
        python3 benches/two_view_ransac_baseline.py ../shared/data/hopkins155

Options: --threshold T (RANSAC threshold in pixels, default 1.0), --method ransac|magsac,
--outliers, --json OUT (per-sequence results: name, category, motions, error, seconds).
"""

import argparse
import itertools
import json
import statistics
import sys
import time
from pathlib import Path

import cv2
import numpy as np

MIN_POINTS = 8  # the 8-point algorithm (and OpenCV's RANSAC) needs at least 8 correspondences


def fit_fundamental(x1, x2, threshold, method=cv2.FM_RANSAC):
    """F from RANSAC and its inlier mask (bool, len(x1)); 8-point on all points if RANSAC fails.

    Returns (None, all-False mask) when there are too few points for any F."""
    m = len(x1)
    none = np.zeros(m, dtype=bool)
    if m < MIN_POINTS:
        return None, none
    F, mask = cv2.findFundamentalMat(x1, x2, method, ransacReprojThreshold=threshold,
                                     confidence=0.999, maxIters=2000)
    # RANSAC "fails" if it gives no F, several candidate F's (stacked 3k x 3), or too few inliers.
    if F is not None and F.shape == (3, 3) and mask is not None and mask.sum() >= MIN_POINTS:
        return F, mask.ravel().astype(bool)
    F, _ = cv2.findFundamentalMat(x1, x2, cv2.FM_8POINT)
    if F is None or F.shape != (3, 3):
        return None, none
    return F, np.ones(m, dtype=bool)


def sampson(F, x1, x2):
    """Sampson distance (pixels) of each correspondence x1[i] <-> x2[i] to F."""
    h1 = np.column_stack([x1, np.ones(len(x1))])
    h2 = np.column_stack([x2, np.ones(len(x2))])
    Fx1 = h1 @ F.T          # rows: F x1
    Ftx2 = h2 @ F           # rows: F^T x2
    num = np.einsum("ij,ij->i", h2, Fx1) ** 2
    den = Fx1[:, 0] ** 2 + Fx1[:, 1] ** 2 + Ftx2[:, 0] ** 2 + Ftx2[:, 1] ** 2
    return np.sqrt(num / np.maximum(den, 1e-300))


def segment(x1, x2, n, threshold, method=cv2.FM_RANSAC, outliers=False):
    """Labels 0..n-1 for every point (-1: in no fit's consensus, with `outliers`), by sequential
    RANSAC then nearest-F (Sampson) assignment."""
    remaining = np.arange(len(x1))
    models = []
    taken = np.zeros(len(x1), dtype=bool)
    for _ in range(n):
        F, inl = fit_fundamental(x1[remaining], x2[remaining], threshold, method)
        if F is None:
            break  # too few points left: fewer models than motions
        models.append(F)
        taken[remaining[inl]] = True
        remaining = remaining[~inl]
    if not models:
        return np.zeros(len(x1), dtype=int)
    dist = np.stack([sampson(F, x1, x2) for F in models])  # models x points
    labels = dist.argmin(axis=0)
    if outliers:
        labels[~taken] = -1
    return labels


def misclassification(pred, truth):
    """Fraction mislabelled under the best one-to-one matching of predicted to true labels.

    True label 0 (a wrong match) is right only when predicted -1, and -1 only on a true 0. All
    permutations are tried (n <= 3 here)."""
    true_ids = sorted(set(truth.tolist()) - {0})
    pred_ids = sorted(set(pred.tolist()) - {-1})
    found = int(np.sum((pred == -1) & (truth == 0)))
    counts = np.array([[np.sum((pred == p) & (truth == t)) for t in true_ids] for p in pred_ids])
    k = max(len(pred_ids), len(true_ids))
    counts = np.pad(counts, ((0, k - counts.shape[0]), (0, k - counts.shape[1])))
    best = max(counts[np.arange(k), list(perm)].sum() for perm in itertools.permutations(range(k)))
    return 1.0 - (best + found) / len(truth)


def format_table(results):
    """Same layout and rounding as the Rust tool's eval::format_table."""
    lines = ["| subset | motions | sequences | mean % | median % |", "|---|---|---|---|---|"]
    for cat in sorted({r["category"] for r in results}) + [None]:
        for motions in (2, 3, None):
            errs = [100.0 * r["error"] for r in results
                    if (cat is None or r["category"] == cat) and (motions is None or r["motions"] == motions)]
            if errs:
                lines.append(f"| {cat or 'all'} | {motions or 'all'} | {len(errs)} | "
                             f"{statistics.mean(errs):.2f} | {statistics.median(errs):.2f} |")
    total = sum(r["seconds"] for r in results)
    per = total / len(results) if results else 0.0
    return "\n".join(lines) + f"\n\ntime: {total:.2f} s in all, {per * 1e3:.1f} ms per sequence"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data", nargs="?", default="../shared/data/hopkins155",
                    help="folder with index.json and NAME.json per sequence")
    ap.add_argument("--threshold", type=float, default=1.0, help="RANSAC threshold, pixels")
    ap.add_argument("--json", type=Path, help="write per-sequence results here")
    ap.add_argument("--method", choices=["ransac", "magsac"], default="ransac",
                    help="OpenCV estimator: FM_RANSAC or USAC_MAGSAC")
    ap.add_argument("--outliers", action="store_true",
                    help="label -1 the points no fit took as an inlier")
    args = ap.parse_args()

    data = Path(args.data)
    index = json.loads((data / "index.json").read_text())
    results = []
    for i, entry in enumerate(index["sequences"]):
        seq = json.loads((data / f"{entry['name']}.json").read_text())
        if "frames" in seq:
            frames = np.asarray(seq["frames"], dtype=np.float64)  # F x P x 2, pixels
            x1, x2 = frames[0], frames[-1]
        else:
            x1, x2 = np.asarray(seq["x1"], dtype=np.float64), np.asarray(seq["x2"], dtype=np.float64)
        truth = np.asarray(seq["labels"])
        cv2.setRNGSeed(0)  # per sequence, so each result does not depend on the others
        np.random.seed(0)
        start = time.perf_counter()
        method = cv2.USAC_MAGSAC if args.method == "magsac" else cv2.FM_RANSAC
        pred = segment(x1, x2, int(entry["motions"]), args.threshold, method, args.outliers)
        seconds = time.perf_counter() - start
        results.append({"name": entry["name"], "category": entry.get("category", ""), "motions": entry["motions"],
                        "error": misclassification(pred, truth), "seconds": seconds})
        print(f"\r{i + 1}/{len(index['sequences'])} {entry['name']:<24}", end="", file=sys.stderr)
    print(file=sys.stderr)

    print(f"method two-view sequential {args.method} (OpenCV {cv2.__version__}, threshold {args.threshold:g} px, "
          f"outliers {'-1' if args.outliers else 'nearest F'})\n")
    print(format_table(results))
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
