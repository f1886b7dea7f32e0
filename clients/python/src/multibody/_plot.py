"""The ``multibody plot`` pictures of a request and its response, drawn in process by the native module
(``multibody._native``): what ``TwoViewResult.svg()`` and ``MultiFrameResult.svg()`` return."""

from __future__ import annotations

import json
from typing import Any, Dict

from . import _native
from ._request import Request
from .errors import error_from_native


def plot_two_view(request: Request, raw: Dict[str, Any]) -> str:
    """The ``multibody plot`` picture (SVG text) of a two-view request and its response."""
    try:
        return _native.plot_two_view(
            request.small_json(), request.arrays["x1"], request.arrays["x2"], json.dumps(raw).encode()
        )
    except _native.NativeError as error:
        raise error_from_native(error) from None


def plot_multi_frame(request: Request, raw: Dict[str, Any]) -> str:
    """The ``multibody plot`` picture (SVG text) of a multi-frame request and its response."""
    try:
        return _native.plot_multi_frame(
            request.small_json(), request.arrays["frames"], json.dumps(raw).encode()
        )
    except _native.NativeError as error:
        raise error_from_native(error) from None
