"""The in-process solver: ``two_view`` and ``multi_frame`` call the library through the native module
``multibody._native`` (built from the Rust crate by ``pip install``), with the GIL released during the
solve, and return the same result objects and raise the same errors as ``multibody.Client``."""

from __future__ import annotations

import json
from typing import Any, Optional, Sequence, Tuple

from numpy.typing import ArrayLike

from . import _native
from ._request import json_value, multi_frame_request, two_view_request
from .errors import error_from_code, error_from_native
from .results import MultiFrameResult, TwoViewResult


def _deadline(deadline_ms: Optional[float]) -> Optional[float]:
    """``deadline_ms`` as a float (its checks are the native module's)."""
    if deadline_ms is None:
        return None
    value = json_value(deadline_ms, "deadline_ms")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise error_from_code("invalid_input", "deadline_ms must be a number of milliseconds", "deadline_ms")
    return float(value)


def two_view(
    x1: ArrayLike,
    x2: ArrayLike,
    motions: Optional[int] = None,
    *,
    intrinsics: Optional[Tuple[ArrayLike, ArrayLike]] = None,
    image_sizes: Optional[Sequence[Sequence[float]]] = None,
    deadline_ms: Optional[float] = None,
    **options: Any,
) -> TwoViewResult:
    """Segment two-view correspondences ``x1[j] <-> x2[j]`` into rigid motions, in this process.

    Args:
        x1, x2: (N, 2) pixel coordinates in view 1 and view 2 (float32, float64 or integers).
        motions: the number of motions; ``None`` estimates it.
        intrinsics: ``(K1, K2)``, 3x3 calibration matrices; the result then has essential matrices.
        image_sizes: ``((w1, h1), (w2, h2))``, only to frame the picture (``svg()``).
        deadline_ms: stop the solve after this many milliseconds with ``DeadlineExceededError``.
        **options: the contract's two-view options, e.g. ``seed=1``, ``max_motions=3``,
            ``outlier_threshold_px=1.0``, ``refine=False`` (the names of the JSON ``options``).

    Returns:
        The ``TwoViewResult`` (``labels``, ``fundamental_matrices``, ``epipoles``, ..., ``raw``).

    Raises:
        InvalidInputError: bad arrays or options (``code`` and ``path`` name what and where), too few
            points, degenerate points.
        DeadlineExceededError: the solve outran ``deadline_ms``.
        MultibodyError: ``internal``, a bug.
    """
    request = two_view_request(x1, x2, motions, intrinsics, image_sizes, options)
    deadline = _deadline(deadline_ms)
    try:
        text = _native.solve_two_view(
            request.small_json(), request.arrays["x1"], request.arrays["x2"], deadline
        )
    except _native.NativeError as error:
        raise error_from_native(error) from None
    return TwoViewResult.from_json(json.loads(text), request)


def multi_frame(
    frames: ArrayLike,
    motions: Optional[int] = None,
    method: Optional[str] = None,
    *,
    image_size: Optional[Sequence[float]] = None,
    deadline_ms: Optional[float] = None,
    **options: Any,
) -> MultiFrameResult:
    """Segment trajectories over many frames into rigid motions, in this process.

    Args:
        frames: (F, P, 2), ``frames[f, p]`` track p's pixel coordinates in frame f (float32, float64
            or integers); NaN marks a missing entry (the default method, ``fused-lsa``, and
            ``pairwise`` take them).
        motions: the number of motions; ``None`` estimates it.
        method: ``"fused-lsa"`` (the default), ``"seginit-lsa"``, ``"siminit-lsa"``,
            ``"seginit-gpca"``, ``"depthinit-lsa"``, ``"depthinit-gpca"``, ``"lsa"``, ``"gpca"`` or
            ``"pairwise"``.
        image_size: ``(w, h)``, only to frame the picture (``svg()``).
        deadline_ms: stop the solve after this many milliseconds with ``DeadlineExceededError``.
        **options: the contract's multi-frame options, e.g. ``return_depths=True``, ``seed=1``,
            ``max_iterations=20``, ``reject_outliers=True``.

    Returns:
        The ``MultiFrameResult`` (``labels``, ``cameras``, ``fundamental_matrices``, ..., ``raw``).

    Raises:
        InvalidInputError: bad arrays or options (``code`` and ``path`` name what and where), too few
            points, degenerate points.
        DeadlineExceededError: the solve outran ``deadline_ms``.
        MultibodyError: ``internal``, a bug.
    """
    request = multi_frame_request(frames, motions, method, image_size, options)
    deadline = _deadline(deadline_ms)
    try:
        text = _native.solve_multi_frame(request.small_json(), request.arrays["frames"], deadline)
    except _native.NativeError as error:
        raise error_from_native(error) from None
    return MultiFrameResult.from_json(json.loads(text), request)
