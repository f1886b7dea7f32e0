"""Exceptions for the service's JSON errors (``{"error": {"code", "message", "path"?}}``)."""

from __future__ import annotations

import json
from typing import Optional


class MultibodyError(Exception):
    """An error answer of the service.

    Attributes:
        status: the HTTP status (e.g. 422).
        code: the service's stable error code (e.g. ``"invalid_input"``), or ``None`` when the body was
            not the service's JSON error (e.g. a proxy's page).
        message: the service's message (or the start of the body).
        path: the offending request field (e.g. ``"x2[17][0]"``), when the service names one.
        request_id: the response's ``x-request-id``, which the service's logs also show.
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


class InvalidInputError(MultibodyError):
    """The request is wrong and resending it will not help: 400 ``malformed_json``, 413
    ``payload_too_large``, 422 ``invalid_input``, ``too_few_points``, ``degenerate_input``."""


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
    """504 ``deadline_exceeded``: the solve outran the service's compute deadline (resending the same
    request will not help; send fewer points or motions, or raise ``--deadline-ms``)."""


_BY_CODE = {
    "malformed_json": InvalidInputError,
    "payload_too_large": InvalidInputError,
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
