#!/usr/bin/env python3
"""The multi-frame speed peer: Local Subspace Affinity (Yan and Pollefeys, ECCV 2006) in numpy and
scikit-learn, on every sequence of a data folder of complete trajectories (e.g. Hopkins155).

Per sequence, as the paper has it: the 2F x P trajectory matrix projected on its first r = 4n
singular vectors (whitened: the rows of V^T), each trajectory scaled to unit length; each one's local
subspace (dimension 4) fitted to it and its k = 7 nearest neighbours by angle (ours, `lsa`, takes the
same 4n, 4 and 7); the affinity exp(-sum sin^2 theta) of the
principal angles between two trajectories' local subspaces; scikit-learn's spectral clustering
(precomputed affinity, seeded). n is given. One thread (BLAS too), timed around the method alone
(no file reading); prints the mean misclassification and the total time, as `multibody eval` does.

    python3 benches/lsa_peer.py ../shared/data/hopkins155 [--json OUT]
"""

import argparse
import itertools
import json
import os
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"

import numpy as np
from sklearn.cluster import SpectralClustering

SUBSPACE = 4
NEIGHBOURS = 7


def lsa(x, n, seed=0):
    """Labels 0..n-1 of the columns of x (2F x P) by LSA."""
    u, s, vt = np.linalg.svd(x, full_matrices=False)
    r = min(SUBSPACE * n, len(s))
    y = vt[:r].copy()
    y /= np.maximum(np.linalg.norm(y, axis=0), 1e-300)
    cos = np.abs(y.T @ y)
    k = min(NEIGHBOURS, y.shape[1] - 1)
    near = np.argsort(-cos, axis=1)[:, : k + 1]
    d = min(SUBSPACE, r)
    bases = np.empty((y.shape[1], r, d))
    for p in range(y.shape[1]):
        q, _, _ = np.linalg.svd(y[:, near[p]], full_matrices=False)
        bases[p] = q[:, :d]
    # cos^2 of the principal angles are the squared singular values of B_i^T B_j.
    sv = np.linalg.svd(np.einsum("ird,jre->ijde", bases, bases), compute_uv=False)
    affinity = np.exp(-np.sum(1.0 - np.minimum(sv, 1.0) ** 2, axis=2))
    return SpectralClustering(
        n_clusters=n, affinity="precomputed", random_state=seed, assign_labels="kmeans"
    ).fit_predict(affinity)


def misclassification(found, truth):
    """Fraction of points wrong under the best one-to-one matching of found to true motions."""
    kinds = sorted(set(truth))
    best = 0
    for perm in itertools.permutations(range(max(len(kinds), max(found) + 1))):
        right = sum(1 for f, t in zip(found, truth) if f < len(perm) and perm[f] < len(kinds) and kinds[perm[f]] == t)
        best = max(best, right)
    return 1.0 - best / len(truth)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--json")
    a = ap.parse_args()
    index = json.load(open(os.path.join(a.dir, "index.json")))["sequences"]
    rows, total = [], 0.0
    for entry in index:
        seq = json.load(open(os.path.join(a.dir, entry["name"] + ".json")))
        frames = np.asarray(seq["frames"], dtype=float)  # F x P x 2
        x = frames.transpose(0, 2, 1).reshape(-1, frames.shape[1])
        start = time.perf_counter()
        labels = lsa(x, seq["motions"])
        seconds = time.perf_counter() - start
        total += seconds
        rows.append({"name": entry["name"], "motions": seq["motions"],
                     "error": misclassification(list(labels), seq["labels"]), "seconds": seconds})
    mean = 100 * sum(r["error"] for r in rows) / len(rows)
    print(f"scikit-learn LSA: {len(rows)} sequences, mean misclassification {mean:.2f} %, "
          f"time {total:.2f} s in all, {1000 * total / len(rows):.1f} ms per sequence")
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
