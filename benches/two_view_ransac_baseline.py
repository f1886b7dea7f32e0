#!/usr/bin/env python3
"""Sequential two-view motion-segmentation baselines: OpenCV, GC-RANSAC and MAGSAC++ fitted one motion at a time.

For each sequence, only the first and the last frame are used (or the pair itself, for two-view files
with x1, x2, such as ../shared/data/adelaide_static or the folders `multibody eval --write-pairs`
writes). With n = the given number of motions, fit a fundamental matrix n times, each time taking the
inliers as one motion and removing them. Then every point goes to the motion whose F gives the
smallest Sampson distance; with --outliers, a point that no fit took as an inlier gets -1 instead.
The error is the fraction of points mislabelled under the best one-to-one matching of predicted to
true labels, true label 0 (a wrong match) being a class of its own that only -1 matches, as in the
Rust tool (src/eval.rs). The table printed to stdout has the same form as the Rust `eval` tool's
(`format_table`), so the two can be compared line by line.

Estimators (--method), all on pixel coordinates, all with confidence 0.999, at most 2000 iterations
per fit for OpenCV and 10000 (pygcransac's default) for the other two, and all falling back to the
8-point F on all remaining points (every one an inlier) when they give no F or fewer than 8 inliers
(the count of such fallbacks is printed):

- ransac: OpenCV findFundamentalMat FM_RANSAC, threshold T px.
- magsac: OpenCV findFundamentalMat USAC_MAGSAC, threshold T px.
- gcransac: Graph-Cut RANSAC (pygcransac, Barath & Matas), threshold T px on the Sampson distance,
  with its spatial-coherence term ON: weight 0.14 (the C++ library's Settings default; the wheel's
  own Python default 0.0 turns the term off) on the FLANN neighbourhood graph of radius 20 px in the
  4-D correspondence space (the wheel's defaults, neighborhood=1, neighborhood_size=20); uniform
  sampling (the wheel's default, PROSAC, needs the matches sorted by quality, which these are not);
  SPRT off (the library advises against it at low inlier ratios, as one motion among several has:
  with it on, a fit on clean synthetic two-motion data often returned an F mixing both motions).
  When no two points are within the radius the wheel returns no F (its graph has no edge, so the
  term would vanish anyway): that fit is redone with weight 0 and counted (printed, and per sequence
  as `empty_graph` in --json). The wheel's inlier mask is unusable (all True or all False, whatever
  F it returns; pygcransac 0.1.1, also reported upstream as graph-cut-ransac issue 54), so the
  inliers are taken as the points within T px (Sampson) of the F it returns; an identity F (what it
  returns with under 8 inliers) counts as no F.
- pymagsac: MAGSAC++ by its authors (pymagsac), maximum noise scale sigma_max = T px, uniform
  sampling (the wheel's default, the AR-sampler, needs per-match probabilities); its inliers are the
  points within sigma_max of its F (Sampson), as the wheel computes them.

The image sizes GC-RANSAC and MAGSAC++ ask for are the file's `image_size` if it has one, otherwise
the points' bounding box from the origin (ceil of the largest x and y over both views, plus one).
Neither wheel exposes a random seed (no argument or function for one; cv2.setRNGSeed and the C
library's srand do not reach them), so their results vary from run to run; OpenCV is seeded per
sequence (cv2.setRNGSeed(0)) and repeats exactly.

Run it from the repository root:

    python3 -m pip install -r benches/requirements-baseline.txt && \
        python3 benches/two_view_ransac_baseline.py ../shared/data/hopkins155

Options: --threshold T (inlier threshold in pixels, default 1.0),
--method ransac|magsac|gcransac|pymagsac, --outliers, --json OUT (per-sequence results: name,
category, motions, error, seconds, fallbacks, empty_graph).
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
CONFIDENCE = 0.999  # every estimator: required confidence
MAX_ITERS = 2000  # iteration cap per fit, OpenCV
PEER_MAX_ITERS = 10000  # iteration cap per fit, pygcransac and pymagsac (pygcransac's default)
GC_SPATIAL_WEIGHT = 0.14  # GC-RANSAC spatial-coherence weight: the C++ library's Settings default
GC_NEIGHBOURHOOD = 1  # pygcransac: 1 = FLANN radius graph (its default), 0 = grid
GC_NEIGHBOURHOOD_SIZE = 20.0  # FLANN radius, px in the 4-D (x1, y1, x2, y2) space (its default)
UNIFORM_SAMPLER = 0  # pygcransac and pymagsac: 0 = uniform sampling
GC_EMPTY_GRAPH = [0]  # GC-RANSAC fits redone without the spatial term: the graph had no edge


def fit_opencv(x1, x2, threshold, method):
    """OpenCV findFundamentalMat (FM_RANSAC or USAC_MAGSAC): (F, inlier mask), F None on failure."""
    F, mask = cv2.findFundamentalMat(x1, x2, method, ransacReprojThreshold=threshold,
                                     confidence=CONFIDENCE, maxIters=MAX_ITERS)
    # Several candidate F's (stacked 3k x 3, from 7 points) count as no F.
    if F is None or F.shape != (3, 3) or mask is None:
        return None, None
    return F, mask.ravel().astype(bool)


def fit_gcransac(x1, x2, threshold, size):
    """Graph-Cut RANSAC (pygcransac) with the spatial-coherence term on: (F, inlier mask).

    `size` = (w1, h1, w2, h2) px. The wheel's own mask is unusable (all True or all False), so the
    inliers are the points within `threshold` px (Sampson) of the F it returns. Below 8 inliers the
    wheel returns the identity (or None), which counts as no F."""
    import pygcransac
    corrs = np.ascontiguousarray(np.column_stack([x1, x2]), dtype=np.float64)  # N x 4: x1 y1 x2 y2
    w1, h1, w2, h2 = (int(v) for v in size)

    def run(weight):
        F, _ = pygcransac.findFundamentalMatrix(
            corrs, h1, w1, h2, w2, np.zeros(0),  # heights first; probabilities unused by the uniform sampler
            threshold=threshold, conf=CONFIDENCE, max_iters=PEER_MAX_ITERS, use_sprt=False,
            spatial_coherence_weight=weight, neighborhood=GC_NEIGHBOURHOOD,
            neighborhood_size=GC_NEIGHBOURHOOD_SIZE, sampler=UNIFORM_SAMPLER)
        return F

    F = run(GC_SPATIAL_WEIGHT)
    if F is None and GC_SPATIAL_WEIGHT > 0:
        # The wheel gives up (None, "The neighborhood graph is not initialized successfully") when no
        # two points are within the radius. A graph without edges makes the spatial term vanish, so
        # the same fit without it is what GC-RANSAC would do; counted in GC_EMPTY_GRAPH.
        GC_EMPTY_GRAPH[0] += 1
        F = run(0.0)
    if F is None or not np.all(np.isfinite(F)) or np.allclose(F, np.eye(3)):
        return None, None
    return F, sampson(F, x1, x2) <= threshold


def fit_pymagsac(x1, x2, threshold, size):
    """MAGSAC++ (pymagsac), maximum noise scale sigma_max = `threshold` px: (F, inlier mask).

    `size` = (w1, h1, w2, h2) px. The mask is the wheel's: Sampson distance <= sigma_max. A failed
    run gives None or an all-zero F."""
    import pymagsac
    corrs = np.ascontiguousarray(np.column_stack([x1, x2]), dtype=np.float64)  # N x 4: x1 y1 x2 y2
    w1, h1, w2, h2 = (float(v) for v in size)
    F, mask = pymagsac.findFundamentalMatrix(
        corrs, w1, h1, w2, h2, np.zeros(0),  # widths first; probabilities unused by the uniform sampler
        sampler=UNIFORM_SAMPLER, use_magsac_plus_plus=True, sigma_th=threshold,
        conf=CONFIDENCE, max_iters=PEER_MAX_ITERS)
    if F is None or mask is None or not np.all(np.isfinite(F)) or not np.any(F):
        return None, None
    return F, np.asarray(mask).ravel().astype(bool)


def fit_fundamental(x1, x2, fit):
    """(F, inlier mask, fell_back) from `fit(x1, x2)`; the 8-point F on all points, every one an
    inlier, if the estimator gives no F or fewer than MIN_POINTS inliers.

    Returns (None, all-False mask, False) when there are too few points for any F."""
    m = len(x1)
    if m < MIN_POINTS:
        return None, np.zeros(m, dtype=bool), False
    F, mask = fit(x1, x2)
    if F is not None and mask.sum() >= MIN_POINTS:
        return F, mask, False
    F, _ = cv2.findFundamentalMat(x1, x2, cv2.FM_8POINT)
    if F is None or F.shape != (3, 3):
        return None, np.zeros(m, dtype=bool), True
    return F, np.ones(m, dtype=bool), True


def sampson(F, x1, x2):
    """Sampson distance (pixels) of each correspondence x1[i] <-> x2[i] to F (x2^T F x1 = 0)."""
    h1 = np.column_stack([x1, np.ones(len(x1))])
    h2 = np.column_stack([x2, np.ones(len(x2))])
    Fx1 = h1 @ F.T          # rows: F x1
    Ftx2 = h2 @ F           # rows: F^T x2
    num = np.einsum("ij,ij->i", h2, Fx1) ** 2
    den = Fx1[:, 0] ** 2 + Fx1[:, 1] ** 2 + Ftx2[:, 0] ** 2 + Ftx2[:, 1] ** 2
    return np.sqrt(num / np.maximum(den, 1e-300))


def segment(x1, x2, n, fit, outliers=False):
    """(labels, fallbacks): labels 0..n-1 for every point (-1: in no fit's consensus, with
    `outliers`), by sequential fitting with `fit(x1, x2) -> (F, mask)` then nearest-F (Sampson)
    assignment; fallbacks = how many of the fits fell back to the 8-point F."""
    remaining = np.arange(len(x1))
    models = []
    taken = np.zeros(len(x1), dtype=bool)
    fallbacks = 0
    for _ in range(n):
        F, inl, fell_back = fit_fundamental(x1[remaining], x2[remaining], fit)
        fallbacks += fell_back
        if F is None:
            break  # too few points left: fewer models than motions
        models.append(F)
        taken[remaining[inl]] = True
        remaining = remaining[~inl]
    if not models:
        return np.zeros(len(x1), dtype=int), fallbacks
    dist = np.stack([sampson(F, x1, x2) for F in models])  # models x points
    labels = dist.argmin(axis=0)
    if outliers:
        labels[~taken] = -1
    return labels, fallbacks


def misclassification(pred, truth):
    """Fraction mislabelled under the best one-to-one matching of predicted to true labels.

    True label 0 (a wrong match) is right only when predicted -1, and -1 only on a true 0. All
    permutations are tried (n <= 5 here)."""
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
                lines.append(f"| {'all' if cat is None else cat} | {motions or 'all'} | {len(errs)} | "
                             f"{statistics.mean(errs):.2f} | {statistics.median(errs):.2f} |")
    total = sum(r["seconds"] for r in results)
    per = total / len(results) if results else 0.0
    return "\n".join(lines) + f"\n\ntime: {total:.2f} s in all, {per * 1e3:.1f} ms per sequence"


def image_sizes(seq, x1, x2):
    """(w1, h1, w2, h2) px: the file's `image_size` [w, h] if it has one, else the points' bounding
    box from the origin (ceil of the largest coordinate over both views, plus one)."""
    if "image_size" in seq:
        w, h = seq["image_size"]
    else:
        both = np.vstack([x1, x2])
        w, h = (int(np.ceil(max(v, 0.0))) + 1 for v in both.max(axis=0))
    return w, h, w, h


def make_fit(method, threshold, size):
    """The estimator `fit(x1, x2) -> (F, mask)` for --method."""
    if method == "ransac":
        return lambda a, b: fit_opencv(a, b, threshold, cv2.FM_RANSAC)
    if method == "magsac":
        return lambda a, b: fit_opencv(a, b, threshold, cv2.USAC_MAGSAC)
    if method == "gcransac":
        return lambda a, b: fit_gcransac(a, b, threshold, size)
    if method == "pymagsac":
        return lambda a, b: fit_pymagsac(a, b, threshold, size)
    raise ValueError(method)


def describe(method):
    """Estimator and library version, for the table's heading."""
    if method in ("ransac", "magsac"):
        return f"OpenCV {cv2.__version__}"
    from importlib.metadata import version
    if method == "gcransac":
        return (f"pygcransac {version('pygcransac')}, spatial coherence {GC_SPATIAL_WEIGHT:g}, "
                f"FLANN radius {GC_NEIGHBOURHOOD_SIZE:g} px, uniform sampler")
    return f"pymagsac {version('pymagsac')}, MAGSAC++, uniform sampler"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data", nargs="?", default="../shared/data/hopkins155",
                    help="folder with index.json and NAME.json per sequence")
    ap.add_argument("--threshold", type=float, default=1.0,
                    help="inlier threshold, pixels (pymagsac: the maximum noise scale sigma_max)")
    ap.add_argument("--json", type=Path, help="write per-sequence results here")
    ap.add_argument("--method", choices=["ransac", "magsac", "gcransac", "pymagsac"], default="ransac",
                    help="OpenCV FM_RANSAC or USAC_MAGSAC, pygcransac GC-RANSAC, pymagsac MAGSAC++")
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
        cv2.setRNGSeed(0)  # per sequence, so each result does not depend on the others (OpenCV only)
        np.random.seed(0)
        fit = make_fit(args.method, args.threshold, image_sizes(seq, x1, x2))
        empty_before = GC_EMPTY_GRAPH[0]
        start = time.perf_counter()
        pred, fallbacks = segment(x1, x2, int(entry["motions"]), fit, args.outliers)
        seconds = time.perf_counter() - start
        results.append({"name": entry["name"], "category": entry.get("category", ""), "motions": entry["motions"],
                        "error": misclassification(pred, truth), "seconds": seconds, "fallbacks": fallbacks,
                        "empty_graph": GC_EMPTY_GRAPH[0] - empty_before})
        print(f"\r{i + 1}/{len(index['sequences'])} {entry['name']:<24}", end="", file=sys.stderr)
    print(file=sys.stderr)

    print(f"method two-view sequential {args.method} ({describe(args.method)}, threshold {args.threshold:g} px, "
          f"outliers {'-1' if args.outliers else 'nearest F'})\n")
    print(format_table(results))
    fits = sum(int(r["motions"]) for r in results)
    print(f"\n8-point fallbacks (no F or < {MIN_POINTS} inliers): {sum(r['fallbacks'] for r in results)} "
          f"in {len(results)} sequences (at most {fits} fits)")
    if args.method == "gcransac":
        print(f"GC-RANSAC fits redone without the spatial term (no two points within "
              f"{GC_NEIGHBOURHOOD_SIZE:g} px, so no graph edge): {GC_EMPTY_GRAPH[0]}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
