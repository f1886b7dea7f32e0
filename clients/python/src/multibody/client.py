"""The HTTP client: numpy arrays in, result objects (or the SVG picture) out, errors as exceptions."""

from __future__ import annotations

import gzip
import json
import time
import urllib.error
import urllib.request
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from .errors import MultibodyError, OverloadedError, error_from_response
from .results import MultiFrameResult, TwoViewResult

JSON = "application/json"
SVG = "image/svg+xml"


def _points(name: str, value: ArrayLike, ndim: int) -> List[Any]:
    """A (N, 2) or (F, P, 2) array as nested lists for JSON; a point with a NaN coordinate becomes
    ``null`` (a missing entry). Raises ``ValueError`` on another shape or an infinite coordinate."""
    array = np.asarray(value, dtype=float)
    if array.size == 0:
        array = array.reshape((0,) * (ndim - 1) + (2,))
    if array.ndim != ndim or array.shape[-1] != 2:
        want = "(N, 2)" if ndim == 2 else "(F, P, 2)"
        raise ValueError(f"{name} must have shape {want}, not {array.shape}")
    if np.isinf(array).any():
        raise ValueError(f"{name} has infinite coordinates")
    nested: List[Any] = array.tolist()
    for index in np.argwhere(np.isnan(array).any(axis=-1)):
        *outer, last = index
        row = nested
        for i in outer:
            row = row[i]
        row[last] = None
    return nested


def _matrix(value: ArrayLike) -> List[List[float]]:
    """A 3x3 matrix as nested lists."""
    return np.asarray(value, dtype=float).reshape(3, 3).tolist()


def _plain(value: Any) -> Any:
    """``json.dumps`` fallback: numpy scalars and arrays as Python numbers and lists."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


class Client:
    """A client of one multibody service.

    Args:
        url: the service's base URL, e.g. ``"http://localhost:8080"``.
        token: the API token when the service runs with ``--api-token`` (sent as a Bearer token).
        timeout: seconds to wait for each answer (socket timeout; ``TimeoutError`` past it).
        retries: how many times a 503 ``overloaded`` answer is retried, each after the server's
            ``Retry-After`` (1 s when it sends none); then ``OverloadedError`` is raised.

    Errors of the service raise ``MultibodyError`` subclasses (see ``multibody.errors``); network
    failures raise the standard library's ``urllib.error.URLError`` / ``TimeoutError``.
    """

    def __init__(
        self,
        url: str = "http://localhost:8080",
        token: Optional[str] = None,
        timeout: float = 60.0,
        retries: int = 3,
    ) -> None:
        self.url = url.rstrip("/")
        self.token = token
        self.timeout = timeout
        self.retries = retries

    def two_view(
        self,
        x1: ArrayLike,
        x2: ArrayLike,
        motions: Optional[int] = None,
        *,
        intrinsics: Optional[Tuple[ArrayLike, ArrayLike]] = None,
        image_sizes: Optional[Sequence[Sequence[float]]] = None,
        **options: Any,
    ) -> TwoViewResult:
        """Segment two-view correspondences ``x1[j] <-> x2[j]`` into rigid motions.

        Args:
            x1, x2: (N, 2) pixel coordinates in view 1 and view 2.
            motions: the number of motions; ``None`` lets the service estimate it.
            intrinsics: ``(K1, K2)``, 3x3 calibration matrices; the answer then has essential matrices.
            image_sizes: ``((w1, h1), (w2, h2))``, only to frame the picture.
            **options: the request's ``options`` object, e.g. ``seed=1``, ``max_motions=3``,
                ``outlier_threshold_px=1.0`` (see the service's README).
        """
        body = self._two_view_body(x1, x2, motions, intrinsics, image_sizes, options)
        return TwoViewResult.from_json(json.loads(self._post("/v1/two-view", body, JSON)))

    def two_view_svg(
        self,
        x1: ArrayLike,
        x2: ArrayLike,
        motions: Optional[int] = None,
        *,
        intrinsics: Optional[Tuple[ArrayLike, ArrayLike]] = None,
        image_sizes: Optional[Sequence[Sequence[float]]] = None,
        **options: Any,
    ) -> str:
        """The picture of the two-view segmentation (SVG text), for the same arguments as ``two_view``."""
        body = self._two_view_body(x1, x2, motions, intrinsics, image_sizes, options)
        return self._post("/v1/two-view", body, SVG).decode("utf-8")

    def multi_frame(
        self,
        frames: ArrayLike,
        motions: Optional[int] = None,
        method: Optional[str] = None,
        *,
        image_size: Optional[Sequence[float]] = None,
        **options: Any,
    ) -> MultiFrameResult:
        """Segment trajectories over many frames into rigid motions.

        Args:
            frames: (F, P, 2), ``frames[f, p]`` track p's pixel coordinates in frame f; NaN marks a
                missing entry, sent as ``null`` (services without missing-data support answer 422).
            motions: the number of motions; ``None`` lets the service estimate it.
            method: ``"seginit-lsa"`` (the service's default), ``"seginit-gpca"``, ``"depthinit-lsa"``,
                ``"depthinit-gpca"``, ``"siminit-lsa"``, ``"lsa"`` or ``"gpca"``.
            image_size: ``(w, h)``, only to frame the picture.
            **options: the request's ``options`` object, e.g. ``return_depths=True``, ``seed=1``.
        """
        body = self._multi_frame_body(frames, motions, method, image_size, options)
        return MultiFrameResult.from_json(json.loads(self._post("/v1/multi-frame", body, JSON)))

    def multi_frame_svg(
        self,
        frames: ArrayLike,
        motions: Optional[int] = None,
        method: Optional[str] = None,
        *,
        image_size: Optional[Sequence[float]] = None,
        **options: Any,
    ) -> str:
        """The picture of the multi-frame segmentation (SVG text), for the arguments of ``multi_frame``."""
        body = self._multi_frame_body(frames, motions, method, image_size, options)
        return self._post("/v1/multi-frame", body, SVG).decode("utf-8")

    @staticmethod
    def _two_view_body(
        x1: ArrayLike,
        x2: ArrayLike,
        motions: Optional[int],
        intrinsics: Optional[Tuple[ArrayLike, ArrayLike]],
        image_sizes: Optional[Sequence[Sequence[float]]],
        options: Mapping[str, Any],
    ) -> Dict[str, Any]:
        """The two-view request object; absent arguments are left out."""
        body: Dict[str, Any] = {"x1": _points("x1", x1, 2), "x2": _points("x2", x2, 2)}
        if motions is not None:
            body["motions"] = motions
        if options:
            body["options"] = dict(options)
        if intrinsics is not None:
            k1, k2 = intrinsics
            body["intrinsics"] = {"K1": _matrix(k1), "K2": _matrix(k2)}
        if image_sizes is not None:
            body["image_sizes"] = np.asarray(image_sizes, dtype=float).tolist()
        return body

    @staticmethod
    def _multi_frame_body(
        frames: ArrayLike,
        motions: Optional[int],
        method: Optional[str],
        image_size: Optional[Sequence[float]],
        options: Mapping[str, Any],
    ) -> Dict[str, Any]:
        """The multi-frame request object; absent arguments are left out."""
        body: Dict[str, Any] = {"frames": _points("frames", frames, 3)}
        if motions is not None:
            body["motions"] = motions
        if method is not None:
            body["method"] = method
        if options:
            body["options"] = dict(options)
        if image_size is not None:
            body["image_size"] = np.asarray(image_size, dtype=float).tolist()
        return body

    def _post(self, path: str, body: Dict[str, Any], accept: str) -> bytes:
        """POST ``body`` as JSON and return the answer's (decompressed) bytes; retries ``overloaded``."""
        data = json.dumps(body, allow_nan=False, default=_plain).encode("utf-8")
        headers = {"Content-Type": JSON, "Accept": accept, "Accept-Encoding": "gzip"}
        if self.token is not None:
            headers["Authorization"] = f"Bearer {self.token}"
        retried = 0
        while True:
            request = urllib.request.Request(self.url + path, data, headers, method="POST")
            try:
                with urllib.request.urlopen(request, timeout=self.timeout) as response:
                    return _decoded(response.read(), response.headers.get("Content-Encoding"))
            except urllib.error.HTTPError as answer:
                error = _error(answer)
            if not isinstance(error, OverloadedError) or retried == self.retries:
                raise error
            retried += 1
            time.sleep(1.0 if error.retry_after is None else error.retry_after)


def _decoded(data: bytes, encoding: Optional[str]) -> bytes:
    """A body without its gzip content encoding."""
    return gzip.decompress(data) if encoding == "gzip" else data


def _error(answer: urllib.error.HTTPError) -> MultibodyError:
    """The exception for a non-2xx answer."""
    with answer:
        body = _decoded(answer.read(), answer.headers.get("Content-Encoding"))
    return error_from_response(
        answer.code, body, answer.headers.get("x-request-id"), answer.headers.get("Retry-After")
    )
