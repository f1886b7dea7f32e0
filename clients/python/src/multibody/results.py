"""The answers of a solve as small objects with numpy fields; the whole JSON stays in ``raw``. The same
classes come from the in-process solver (``multibody.two_view``) and from the HTTP client.

Only the fields named here are read, so fields the service adds later do not break the client: they
are in ``raw``. A result keeps its request, so it can draw itself (``svg()``, and in Jupyter
``_repr_svg_``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Optional

import numpy as np

from ._request import Request


def _array(value: Any, dtype: Any = float) -> np.ndarray:
    """A JSON array as a numpy array (``null`` becomes NaN in float arrays)."""
    return np.array(value, dtype=dtype)


def _request_of(result: Any) -> Request:
    """The request a result answers; ``ValueError`` when it was built without one."""
    request: Optional[Request] = result.request
    if request is None:
        raise ValueError("this result was built from JSON alone: pass request= to from_json to draw it")
    return request


@dataclass(frozen=True, eq=False)
class TwoViewResult:
    """The answer of a two-view solve, ``POST /v1/two-view`` (n motions, N correspondences).

    Attributes:
        motions: n, the number of motions (given or estimated).
        labels: (N,) int, the motion of each correspondence, 0..n-1 by first appearance; -1 an outlier.
        fundamental_matrices: (n, 3, 3), F_i with x2^T F_i x1 = 0 in pixels, rank 2, unit Frobenius norm.
        epipoles: (n, 2, 3), ``epipoles[i, 0]`` the epipole of motion i in view 1 (F_i e = 0) and
            ``epipoles[i, 1]`` in view 2 (e^T F_i = 0), homogeneous, unit norm.
        residuals_px: (N,), each correspondence's Sampson distance to its own motion, pixels.
        essential_matrices: (n, 3, 3) when the request gave intrinsics, else ``None``.
        multibody: the multibody fundamental matrix: ``{"matrix": (M, M), "T1": (3, 3), "T2": (3, 3)}``.
        model_selection: how n was chosen (JSON object as a dict).
        refinement: the refinement's iterations and costs (dict), ``None`` when it did not run.
        timings_ms: the solver's timings (dict; ``total`` is the solve's milliseconds).
        raw: the whole JSON response.
        request: the request it answers (``None`` when built from JSON alone, e.g. ``from_json(raw)``).
    """

    motions: int
    labels: np.ndarray
    fundamental_matrices: np.ndarray
    epipoles: np.ndarray
    residuals_px: np.ndarray
    essential_matrices: Optional[np.ndarray]
    multibody: Dict[str, np.ndarray]
    model_selection: Dict[str, Any]
    refinement: Optional[Dict[str, Any]]
    timings_ms: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False)
    request: Optional[Request] = field(default=None, repr=False)

    @property
    def labels_(self) -> np.ndarray:
        """The labels under scikit-learn's naming (as ``DBSCAN.labels_``): 0..n-1, -1 for outliers."""
        return self.labels

    def svg(self) -> str:
        """The picture of this segmentation as SVG text, the one ``multibody plot`` draws: both views
        side by side, each point coloured by its motion (outliers grey), epipolar lines and a legend."""
        from ._plot import plot_two_view

        return plot_two_view(_request_of(self), self.raw)

    def _repr_svg_(self) -> str:
        """Jupyter's rich display: the picture of ``svg()``."""
        return self.svg()

    @classmethod
    def from_json(cls, raw: Dict[str, Any], request: Optional[Request] = None) -> "TwoViewResult":
        """Read a two-view response (a parsed JSON object) that answers ``request``."""
        essential = raw.get("essential_matrices")
        return cls(
            motions=int(raw["motions"]),
            labels=_array(raw["labels"], np.int64),
            fundamental_matrices=_array(raw["fundamental_matrices"]).reshape(-1, 3, 3),
            epipoles=_array([[e["view1"], e["view2"]] for e in raw["epipoles"]]).reshape(-1, 2, 3),
            residuals_px=_array(raw["residuals_px"]),
            essential_matrices=None if essential is None else _array(essential).reshape(-1, 3, 3),
            multibody={k: _array(v) for k, v in raw.get("multibody", {}).items()},
            model_selection=raw.get("model_selection", {}),
            refinement=raw.get("refinement"),
            timings_ms=raw.get("timings_ms", {}),
            raw=raw,
            request=request,
        )


@dataclass(frozen=True, eq=False)
class MultiFrameResult:
    """The answer of a multi-frame solve, ``POST /v1/multi-frame`` (n motions, F frames, P trajectories).

    Attributes:
        motions: n, the number of motions (given or estimated).
        labels: (P,) int, the motion of each trajectory, 0..n-1 by first appearance; -1 an outlier or a
            short track (seen in fewer than 2 frames).
        method: the method that ran (e.g. ``"seginit-lsa"``).
        iterations: iterations of the alternation.
        converged: whether the labels stopped changing.
        points: (n,) int, trajectories per motion.
        cameras: (n, F, 3, 4), each motion's projective cameras (pixels).
        fundamental_matrices: (n, F - 1, 3, 3), each motion's F from frame 0 to frame f >= 1.
        rank4_residual: (n,), each motion's relative rank-4 residual.
        depths: (F, P) projective depths when the request asked (``return_depths=True``), else ``None``.
        model_selection: how n was chosen (dict).
        outliers: with ``reject_outliers=True``, ``{"count", "thresholds_px"}``, else ``None``.
        short_tracks: the number of tracks seen in fewer than 2 frames (left out, labelled -1).
        timings_ms: the solver's timings (dict; ``total`` is the solve's milliseconds).
        raw: the whole JSON response.
        request: the request it answers (``None`` when built from JSON alone, e.g. ``from_json(raw)``).
    """

    motions: int
    labels: np.ndarray
    method: str
    iterations: int
    converged: bool
    points: np.ndarray
    cameras: np.ndarray
    fundamental_matrices: np.ndarray
    rank4_residual: np.ndarray
    depths: Optional[np.ndarray]
    model_selection: Dict[str, Any]
    outliers: Optional[Dict[str, Any]]
    short_tracks: int
    timings_ms: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False)
    request: Optional[Request] = field(default=None, repr=False)

    @property
    def labels_(self) -> np.ndarray:
        """The labels under scikit-learn's naming (as ``DBSCAN.labels_``): 0..n-1, -1 for outliers."""
        return self.labels

    def svg(self) -> str:
        """The picture of this segmentation as SVG text, the one ``multibody plot`` draws: every
        trajectory over the first frame, coloured by its motion, with a legend."""
        from ._plot import plot_multi_frame

        return plot_multi_frame(_request_of(self), self.raw)

    def _repr_svg_(self) -> str:
        """Jupyter's rich display: the picture of ``svg()``."""
        return self.svg()

    @classmethod
    def from_json(cls, raw: Dict[str, Any], request: Optional[Request] = None) -> "MultiFrameResult":
        """Read a multi-frame response (a parsed JSON object) that answers ``request``."""
        detail = raw["motions_detail"]
        depths = raw.get("depths")
        return cls(
            motions=int(raw["motions"]),
            labels=_array(raw["labels"], np.int64),
            method=raw["method"],
            iterations=int(raw["iterations"]),
            converged=bool(raw["converged"]),
            points=_array([m["points"] for m in detail], np.int64),
            cameras=_array([m["cameras"] for m in detail]).reshape(len(detail), -1, 3, 4),
            fundamental_matrices=_array([m["fundamental_matrices"] for m in detail]).reshape(
                len(detail), -1, 3, 3
            ),
            rank4_residual=_array([m["rank4_residual"] for m in detail]),
            depths=None if depths is None else _array(depths),
            model_selection=raw.get("model_selection", {}),
            outliers=raw.get("outliers"),
            short_tracks=int(raw.get("short_tracks", 0)),
            timings_ms=raw.get("timings_ms", {}),
            raw=raw,
            request=request,
        )
