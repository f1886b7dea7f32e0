"""Bridges from OpenCV's feature matching to the (N, 2) arrays the client takes (no OpenCV import)."""

from __future__ import annotations

from typing import Any, Iterable, Sequence, Tuple

import numpy as np


def from_opencv(
    keypoints1: Sequence[Any], keypoints2: Sequence[Any], matches: Iterable[Any]
) -> Tuple[np.ndarray, np.ndarray]:
    """The matched pixel coordinates ``(x1, x2)``, each (N, 2), one row per match, in order.

    Args:
        keypoints1: the keypoints of view 1 (``cv2.KeyPoint``-like: a ``.pt`` of (x, y)).
        keypoints2: the keypoints of view 2.
        matches: ``cv2.DMatch``-likes (``.queryIdx`` into ``keypoints1``, ``.trainIdx`` into
            ``keypoints2``), as from ``matcher.match(descriptors1, descriptors2)``; after
            ``knnMatch`` pass the kept best matches, e.g.
            ``[m for m, n in knn if m.distance < 0.8 * n.distance]``.
    """
    pairs = [(keypoints1[m.queryIdx].pt, keypoints2[m.trainIdx].pt) for m in matches]
    x = np.array(pairs, dtype=float).reshape(-1, 2, 2)
    return x[:, 0].copy(), x[:, 1].copy()
