"""The HTTP client of a multibody service: numpy arrays in, result objects (or the SVG picture) out,
errors as exceptions; the same requests, results and errors as the in-process ``multibody.two_view``."""

from __future__ import annotations

import gzip
import json
import time
import urllib.error
import urllib.request
from typing import Any, Dict, Optional, Sequence, Tuple

from numpy.typing import ArrayLike

from ._request import multi_frame_request, two_view_request
from .errors import MultibodyError, OverloadedError, error_from_response
from .results import MultiFrameResult, TwoViewResult

JSON = "application/json"
SVG = "image/svg+xml"


class Client:
    """A client of one multibody service.

    Args:
        url: the service's base URL, e.g. ``"http://localhost:8080"``.
        token: the API token when the service runs with ``--api-token`` (sent as a Bearer token).
        timeout: seconds to wait for each answer (socket timeout; ``TimeoutError`` past it).
        retries: how many times a 503 ``overloaded`` answer is retried, each after the server's
            ``Retry-After`` (1 s when it sends none); then ``OverloadedError`` is raised.

    Errors of the service raise ``MultibodyError`` subclasses (see ``multibody.errors``), arrays of a
    wrong shape ``InvalidInputError`` before sending; network failures raise the standard library's
    ``urllib.error.URLError`` / ``TimeoutError``. To solve without a service, see ``multibody.two_view``.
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
        request = two_view_request(x1, x2, motions, intrinsics, image_sizes, options)
        answer = self._post("/v1/two-view", request.body(), JSON)
        return TwoViewResult.from_json(json.loads(answer), request)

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
        request = two_view_request(x1, x2, motions, intrinsics, image_sizes, options)
        return self._post("/v1/two-view", request.body(), SVG).decode("utf-8")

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
                missing entry, sent as ``null`` (methods that need complete tracks answer 422).
            motions: the number of motions; ``None`` lets the service estimate it.
            method: ``"fused-lsa"`` (the service's default), ``"seginit-lsa"``, ``"siminit-lsa"``,
                ``"seginit-gpca"``, ``"depthinit-lsa"``, ``"depthinit-gpca"``, ``"lsa"``, ``"gpca"``
                or ``"pairwise"``.
            image_size: ``(w, h)``, only to frame the picture.
            **options: the request's ``options`` object, e.g. ``return_depths=True``, ``seed=1``.
        """
        request = multi_frame_request(frames, motions, method, image_size, options)
        answer = self._post("/v1/multi-frame", request.body(), JSON)
        return MultiFrameResult.from_json(json.loads(answer), request)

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
        request = multi_frame_request(frames, motions, method, image_size, options)
        return self._post("/v1/multi-frame", request.body(), SVG).decode("utf-8")

    def _post(self, path: str, body: Dict[str, Any], accept: str) -> bytes:
        """POST ``body`` as JSON and return the answer's (decompressed) bytes; retries ``overloaded``."""
        data = json.dumps(body, allow_nan=False).encode("utf-8")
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
