"""Exceptions for the contract's errors (``{"error": {"code", "message", "path"?}}``), raised alike by
the in-process solver (``multibody.two_view``) and the HTTP client (``multibody.Client``)."""

from __future__ import annotations

import json
from typing import Optional


class MultibodyError(Exception):
    """An error of a solve: the service's error answer, or the same error raised in-process.

    Attributes:
        status: the HTTP status (e.g. 422); in-process, the status the service gives that code.
        code: the service's stable error code (e.g. ``"invalid_input"``), or ``None`` when the body was
            not the service's JSON error (e.g. a proxy's page).
        message: the service's message (or the start of the body).
        path: the offending request field (e.g. ``"x2[17][0]"``), when the service names one.
        request_id: the response's ``x-request-id``, which the service's logs also show (``None``
            in-process).
    """

    def __init__(
        self,
        status: int,
        code: Optional[str],
        message: str,
        path: Optional[str] = None,
        request_id: Optional[str] = None,
    ) -> None:
        super().__init__(status, code, message, path)
        self.status = status
        self.code = code
        self.message = message
        self.path = path
        self.request_id = request_id

    def __str__(self) -> str:
        where = f" (at {self.path})" if self.path else ""
        return f"{self.code or 'error'} [{self.status}]: {self.message}{where}"


class InvalidInputError(MultibodyError, ValueError):
    """The request is wrong and resending it will not help: 400 ``malformed_json``, 413
    ``payload_too_large``, ``too_costly``, 422 ``invalid_input``, ``too_few_points``,
    ``degenerate_input``. Also a ``ValueError``: arrays of a wrong shape or type raise it before any
    solve, with ``path`` the argument's name."""


class UnauthorizedError(MultibodyError):
    """401 ``unauthorized``: the service wants ``Authorization: Bearer <token>`` (``Client(token=...)``)."""


class OverloadedError(MultibodyError):
    """503 ``overloaded``: the solve queue was full on every try (the client retries it first).

    Attributes:
        retry_after: the seconds the service's last ``Retry-After`` header asked to wait, if any.
    """

    def __init__(
        self,
        status: int,
        code: Optional[str],
        message: str,
        path: Optional[str] = None,
        request_id: Optional[str] = None,
        retry_after: Optional[float] = None,
    ) -> None:
        super().__init__(status, code, message, path, request_id)
        self.retry_after = retry_after


class DeadlineExceededError(MultibodyError):
    """504 ``deadline_exceeded``: the solve outran the compute deadline (the service's
    ``--deadline-ms``, or in-process the call's ``deadline_ms``); resending the same request will not
    help: send fewer points or motions, or allow more time."""


_BY_CODE = {
    "malformed_json": InvalidInputError,
    "payload_too_large": InvalidInputError,
    "too_costly": InvalidInputError,
    "invalid_input": InvalidInputError,
    "too_few_points": InvalidInputError,
    "degenerate_input": InvalidInputError,
    "unauthorized": UnauthorizedError,
    "overloaded": OverloadedError,
    "deadline_exceeded": DeadlineExceededError,
}

_BY_STATUS = {
    400: InvalidInputError,
    401: UnauthorizedError,
    413: InvalidInputError,
    422: InvalidInputError,
    503: OverloadedError,
    504: DeadlineExceededError,
}


# The HTTP status the service answers each code with (src/server/error.rs), for in-process errors.
_STATUS = {
    "malformed_json": 400,
    "unauthorized": 401,
    "payload_too_large": 413,
    "too_costly": 413,
    "invalid_input": 422,
    "too_few_points": 422,
    "degenerate_input": 422,
    "overloaded": 503,
    "deadline_exceeded": 504,
    "internal": 500,
}


def error_from_code(code: str, message: str, path: Optional[str] = None) -> MultibodyError:
    """The exception for a contract error raised in-process (no HTTP answer): its class by the code,
    its ``status`` the one the service would answer."""
    status = _STATUS.get(code, 500)
    cls = _BY_CODE.get(code) or _BY_STATUS.get(status, MultibodyError)
    return cls(status, code, message, path)


def error_from_native(error: Exception) -> MultibodyError:
    """The ``MultibodyError`` for a native module's ``NativeError`` (args: code, message, path)."""
    code, message, path = error.args
    return error_from_code(code, message, path)


def parse_retry_after(value: Optional[str]) -> Optional[float]:
    """The seconds of a ``Retry-After`` header given in seconds; ``None`` when absent or an HTTP date."""
    try:
        return max(0.0, float(value)) if value is not None else None
    except ValueError:
        return None


def error_from_response(
    status: int, body: bytes, request_id: Optional[str], retry_after: Optional[str]
) -> MultibodyError:
    """The exception for an error answer: its class by the error code (else by the HTTP status)."""
    code = path = None
    message = body[:300].decode("utf-8", "replace").strip() or f"HTTP {status}"
    try:
        error = json.loads(body)["error"]
        code, message, path = error["code"], error["message"], error.get("path")
    except (ValueError, KeyError, TypeError):
        pass
    cls = _BY_CODE.get(code or "") or _BY_STATUS.get(status, MultibodyError)
    if cls is OverloadedError:
        return OverloadedError(
            status, code, message, path, request_id, retry_after=parse_retry_after(retry_after)
        )
    return cls(status, code, message, path, request_id)
