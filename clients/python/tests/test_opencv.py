"""from_opencv on stand-ins with OpenCV's attribute names (cv2.KeyPoint.pt, cv2.DMatch.queryIdx/trainIdx)."""

from __future__ import annotations

from typing import NamedTuple, Tuple

import numpy as np

import multibody
from conftest import Service, example


class KeyPoint(NamedTuple):
    pt: Tuple[float, float]


class DMatch(NamedTuple):
    queryIdx: int
    trainIdx: int
    distance: float = 0.0


def test_matches_pick_rows_in_their_order() -> None:
    keypoints1 = [KeyPoint((float(i), 10.0 + i)) for i in range(5)]
    keypoints2 = (KeyPoint((100.0 + i, 200.0 + i)) for i in range(4))  # any sequence, e.g. cv2's tuple
    matches = [DMatch(4, 0), DMatch(0, 3), DMatch(2, 2)]
    x1, x2 = multibody.from_opencv(keypoints1, tuple(keypoints2), matches)
    np.testing.assert_array_equal(x1, [[4, 14], [0, 10], [2, 12]])
    np.testing.assert_array_equal(x2, [[100, 200], [103, 203], [102, 202]])
    assert x1.dtype == np.float64 and x1.flags.c_contiguous


def test_no_matches_give_empty_arrays() -> None:
    x1, x2 = multibody.from_opencv([KeyPoint((1.0, 2.0))], [KeyPoint((3.0, 4.0))], [])
    assert x1.shape == (0, 2) and x2.shape == (0, 2)


def test_shuffled_keypoints_solve_like_the_arrays(service: Service) -> None:
    """Keypoints in different orders in the two views, tied by matches, give the example's answer."""
    request, truth = example("two_view.json"), example("two_view.truth.json")
    n = len(request["x1"])
    order2 = np.random.default_rng(1).permutation(n)  # keypoint k of view 2 is point order2[k]
    keypoints1 = [KeyPoint(tuple(p)) for p in request["x1"]]
    keypoints2 = [KeyPoint(tuple(request["x2"][j])) for j in order2]
    where2 = np.argsort(order2)
    matches = [DMatch(j, int(where2[j])) for j in range(n)]
    x1, x2 = multibody.from_opencv(keypoints1, keypoints2, matches)
    result = multibody.Client(service.url).two_view(x1, x2, motions=2)
    np.testing.assert_array_equal(result.labels, truth["labels"])
