#!/usr/bin/env python3
"""Outlier trajectories on synthetic scenes: `multibody synth multi-frame --switched` (a tracker that
jumps to another feature) solved with and without `options.reject_outliers`, n given.

Prints one row per (motions, noise, missing) cell, averaged over seeds: misclassification with the
outliers as a class (a wrong track is right only when labelled -1), the same over the true inliers
alone, and the outliers' precision and recall (pooled over seeds).

    python3 benches/multi_frame_outliers.py [--binary target/release/multibody] [--seeds 5]
"""

import argparse
import itertools
import json
import subprocess
import tempfile
from pathlib import Path


def misclassification(predicted, truth):
    """Fraction wrong under the best one-to-one matching of labels (-1 a class of its own)."""
    classes = sorted(set(truth) - {-1})
    found = sorted(set(predicted) - {-1})
    best = 0
    for perm in itertools.permutations(found, min(len(found), len(classes))):
        mapping = dict(zip(perm, classes))
        right = sum(
            1
            for p, t in zip(predicted, truth)
            if (p == -1 and t == -1) or (p != -1 and mapping.get(p) == t)
        )
        best = max(best, right)
    if not found:
        best = sum(1 for p, t in zip(predicted, truth) if p == -1 and t == -1)
    return 1.0 - best / len(truth)


def solve(binary, request, reject):
    request = dict(request, options={"reject_outliers": reject})
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(request, f)
    out = subprocess.run([binary, "multi-frame", f.name], capture_output=True, text=True, check=True)
    Path(f.name).unlink()
    return json.loads(out.stdout)["labels"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", default="target/release/multibody")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--switched", type=float, default=0.1)
    ap.add_argument("--frames", type=int, default=15)
    ap.add_argument("--points", type=int, default=60)
    args = ap.parse_args()
    print(f"switched {args.switched}, {args.points} points per motion, {args.frames} frames, "
          f"focal 500 px, seeds 0..{args.seeds - 1}")
    print("| motions | noise px | missing | error % off / on | inlier error % off / on "
          "| outlier precision / recall % (on) |")
    print("|---|---|---|---|---|---|")
    for motions, noise, missing in itertools.product([2, 3], [0.0, 0.5, 1.0], [0.0, 0.3]):
        err = {False: [], True: []}
        inl = {False: [], True: []}
        flagged = right = outliers = 0
        for seed in range(args.seeds):
            with tempfile.TemporaryDirectory() as tmp:
                truth_path = Path(tmp) / "truth.json"
                synth = subprocess.run(
                    [args.binary, "synth", "multi-frame", "--motions", str(motions),
                     "--points", str(args.points), "--frames", str(args.frames),
                     "--noise", str(noise), "--seed", str(seed), "--give-motions",
                     "--missing", str(missing), "--switched", str(args.switched),
                     "--truth", str(truth_path)],
                    capture_output=True, text=True, check=True)
                request = json.loads(synth.stdout)
                truth = json.loads(truth_path.read_text())["labels"]
            for reject in (False, True):
                labels = solve(args.binary, request, reject)
                err[reject].append(misclassification(labels, truth))
                keep = [j for j, t in enumerate(truth) if t != -1 and labels[j] != -1]
                inl[reject].append(
                    misclassification([labels[j] for j in keep], [truth[j] for j in keep]))
                if reject:
                    flagged += sum(1 for l in labels if l == -1)
                    right += sum(1 for l, t in zip(labels, truth) if l == -1 and t == -1)
                    outliers += sum(1 for t in truth if t == -1)
        mean = lambda v: 100.0 * sum(v) / len(v)
        precision = f"{100.0 * right / flagged:.1f}" if flagged else "-"
        recall = f"{100.0 * right / outliers:.1f}" if outliers else "-"
        print(f"| {motions} | {noise} | {missing} | {mean(err[False]):.2f} / {mean(err[True]):.2f} "
              f"| {mean(inl[False]):.2f} / {mean(inl[True]):.2f} | {precision} / {recall} |",
              flush=True)


if __name__ == "__main__":
    main()
