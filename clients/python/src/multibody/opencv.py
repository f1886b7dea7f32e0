"""From images to correspondences: ``match_images`` (SIFT with OpenCV, the ``opencv`` extra) and
``from_opencv``, the bridge from OpenCV's own matching (no OpenCV import) to the (N, 2) arrays that
``two_view`` takes."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

Image = Union[np.ndarray, str, Path]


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


def _gray(cv2: Any, image: Image, name: str) -> np.ndarray:
    """An 8-bit grayscale image from an array (gray, BGR or BGRA; any integer or float dtype, floats
    in 0..1 or 0..255) or a file path."""
    from .errors import InvalidInputError

    if isinstance(image, (str, Path)):
        read: Optional[np.ndarray] = cv2.imread(str(image), cv2.IMREAD_GRAYSCALE)
        if read is None:
            raise InvalidInputError(422, "invalid_input", f"{name}: cannot read the image {image}", name)
        return read
    array = np.asarray(image)
    if array.ndim == 3 and array.shape[2] in (3, 4):
        array = cv2.cvtColor(array, cv2.COLOR_BGR2GRAY if array.shape[2] == 3 else cv2.COLOR_BGRA2GRAY)
    if array.ndim != 2 or min(array.shape) < 16 or array.dtype.kind not in "fiu":
        raise InvalidInputError(
            422, "invalid_input",
            f"{name} must be a grayscale (H, W) or colour (H, W, 3) image of numbers, at least 16 px a "
            f"side, not {array.dtype} {array.shape}", name)
    if array.dtype != np.uint8:
        scale = 255.0 if array.dtype.kind == "f" and float(np.nanmax(array)) <= 1.0 else 1.0
        array = np.clip(np.nan_to_num(array.astype(np.float64) * scale), 0, 255).astype(np.uint8)
    return array


def match_images(
    image1: Image,
    image2: Image,
    *,
    ratio: float = 0.8,
    mutual: bool = True,
    max_features: int = 0,
) -> Tuple[np.ndarray, np.ndarray]:
    """Match two images into correspondences ``(x1, x2)``, each (N, 2) pixels, ready for ``two_view``:
    SIFT keypoints and descriptors (OpenCV), each keypoint's two nearest descriptors in the other
    image, Lowe's ratio test, a mutual check, one match per pair of positions. Deterministic; rows in
    the order of view 1's keypoints.

    Args:
        image1, image2: the two images: numpy arrays (grayscale, or colour in OpenCV's BGR order) or
            file paths.
        ratio: keep a match when its distance is below ``ratio`` times the second nearest's (Lowe's
            test; lower keeps fewer, surer matches).
        mutual: keep only matches that are also each other's best match from view 2 to view 1.
        max_features: at most this many SIFT keypoints per image (0: all).

    Raises:
        ImportError: OpenCV is not installed (``pip install "multibody[opencv]"``).
        InvalidInputError: an image that cannot be read or is not an image.
    """
    try:
        import cv2
    except ImportError as error:
        raise ImportError(
            'match_images needs OpenCV: pip install "multibody[opencv]" (opencv-python-headless)'
        ) from error
    if not 0.0 < ratio <= 1.0:
        raise ValueError(f"ratio must be in (0, 1], got {ratio}")
    sift = cv2.SIFT_create(nfeatures=max_features)  # type: ignore[attr-defined]
    keypoints1, descriptors1 = sift.detectAndCompute(_gray(cv2, image1, "image1"), None)
    keypoints2, descriptors2 = sift.detectAndCompute(_gray(cv2, image2, "image2"), None)
    empty = np.zeros((0, 2))
    if descriptors1 is None or descriptors2 is None or len(keypoints1) < 2 or len(keypoints2) < 2:
        return empty, empty.copy()
    matcher = cv2.BFMatcher(cv2.NORM_L2)
    forward = _ratio_kept(matcher.knnMatch(descriptors1, descriptors2, k=2), ratio)
    if mutual:
        backward = {m.queryIdx: m.trainIdx for m in matcher.match(descriptors2, descriptors1)}
        forward = [m for m in forward if backward.get(m.trainIdx) == m.queryIdx]
    forward.sort(key=lambda m: m.queryIdx)
    # SIFT gives a point one keypoint per dominant orientation: keep one match per pair of positions.
    seen = set()
    unique = []
    for m in forward:
        key = (keypoints1[m.queryIdx].pt, keypoints2[m.trainIdx].pt)
        if key not in seen:
            seen.add(key)
            unique.append(m)
    return from_opencv(keypoints1, keypoints2, unique)


def _ratio_kept(knn: Iterable[Sequence[Any]], ratio: float) -> List[Any]:
    """The best match of each query whose distance is below ``ratio`` times its second best's."""
    return [pair[0] for pair in knn if len(pair) == 2 and pair[0].distance < ratio * pair[1].distance]
