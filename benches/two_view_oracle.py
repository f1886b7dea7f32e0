#!/usr/bin/env python3
"""The floor of two-view labelling by fixed thresholds: every motion's F fitted to its true inliers.

For each pair of a folder written by `multibody eval DIR --two-view [--repair F] --write-pairs OUT`
(labels 0 for a wrong match, 1..n for the motions), each motion's F is the normalised 8-point fit to
that motion's true points (rank 2 enforced). A point goes to the motion of the smallest Sampson
distance if it is within the threshold T, else it is a wrong match. Printed: the mean misclassification
(wrong matches a class of their own, as in src/eval.rs; the labels are the true ones, so no matching
of labels is needed) for each T, and the mean of each pair's best T. No solver can be expected to do
much better with one threshold for all pairs, since its F's are estimated, not known.

    python3 benches/two_view_oracle.py OUT
"""

import glob
import json
import sys

import numpy as np

THRESHOLDS_PX = [0.5, 1, 1.5, 2, 3, 4, 5, 7, 10]


def normalising(x):
    m = x.mean(0)
    s = np.sqrt(2) / np.mean(np.linalg.norm(x - m, axis=1))
    return np.array([[s, 0, -s * m[0]], [0, s, -s * m[1]], [0, 0, 1]])


def eight_point(x1, x2):
    t1, t2 = normalising(x1), normalising(x2)
    h1 = np.c_[x1, np.ones(len(x1))] @ t1.T
    h2 = np.c_[x2, np.ones(len(x2))] @ t2.T
    a = np.einsum("ni,nj->nij", h2, h1).reshape(len(x1), 9)
    f = np.linalg.svd(a)[2][-1].reshape(3, 3)
    u, s, v = np.linalg.svd(f)
    return t2.T @ (u @ np.diag([s[0], s[1], 0]) @ v) @ t1


def sampson(f, x1, x2):
    h1, h2 = np.c_[x1, np.ones(len(x1))], np.c_[x2, np.ones(len(x2))]
    l2, l1 = h1 @ f.T, h2 @ f
    e = np.sum(h2 * l2, 1)
    return np.abs(e) / np.sqrt(l2[:, 0] ** 2 + l2[:, 1] ** 2 + l1[:, 0] ** 2 + l1[:, 1] ** 2)


def main():
    folder = sys.argv[1]
    errors = {t: [] for t in THRESHOLDS_PX}
    best = []
    for path in sorted(glob.glob(folder + "/*.json")):
        if path.endswith("index.json"):
            continue
        pair = json.load(open(path))
        x1, x2 = np.array(pair["x1"]), np.array(pair["x2"])
        labels = np.array(pair["labels"])
        d = np.stack(
            [sampson(eight_point(x1[labels == k], x2[labels == k]), x1, x2) for k in range(1, int(pair["motions"]) + 1)],
            1,
        )
        nearest, distance = d.argmin(1) + 1, d.min(1)
        mine = []
        for t in THRESHOLDS_PX:
            e = 100 * np.mean(np.where(distance < t, nearest, 0) != labels)
            errors[t].append(e)
            mine.append(e)
        best.append(min(mine))
    for t in THRESHOLDS_PX:
        print(f"threshold {t:g} px: mean {np.mean(errors[t]):.2f} %")
    print(f"each pair at its best threshold: mean {np.mean(best):.2f} %")


if __name__ == "__main__":
    main()
