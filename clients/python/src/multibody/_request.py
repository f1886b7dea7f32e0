"""The requests of the contract, built from Python arguments once for both ways of solving: the
in-process solver takes the small fields as JSON and the points as float64 arrays; the HTTP client
sends the whole request as JSON. Bad arguments raise ``InvalidInputError`` (also a ``ValueError``)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from .errors import InvalidInputError


def invalid(path: str, message: str) -> InvalidInputError:
    """An ``invalid_input`` error at ``path``, as the service would answer it (422)."""
    return InvalidInputError(422, "invalid_input", message, path)


def points(name: str, value: ArrayLike, ndim: int) -> np.ndarray:
    """A (N, 2) or (F, P, 2) array of float32, float64 or integer numbers as C-contiguous float64
    (no copy when it already is one). Raises ``InvalidInputError`` at ``name`` for another shape or
    type, or an infinite coordinate (NaN is left: a missing entry in multi-frame)."""
    want = "(N, 2)" if ndim == 2 else "(F, P, 2)"
    try:
        array = np.asarray(value)
    except (TypeError, ValueError) as error:  # ragged nested lists
        raise invalid(name, f"{name} must be an array of shape {want}: {error}") from None
    if array.dtype.kind not in "fiu":
        raise invalid(name, f"{name} must hold float or integer numbers, not {array.dtype}")
    if array.size == 0:
        array = array.reshape((0,) * (ndim - 1) + (2,))
    if array.ndim != ndim or array.shape[-1] != 2:
        raise invalid(name, f"{name} must have shape {want}, not {array.shape}")
    array = np.ascontiguousarray(array, dtype=np.float64)
    infinite = np.argwhere(np.isinf(array))
    if len(infinite):
        where = "".join(f"[{i}]" for i in infinite[0])
        raise invalid(name + where, f"{name} has infinite coordinates (first at {name}{where})")
    return array


def json_value(value: Any, path: str) -> Any:
    """``value`` as plain JSON data (numpy scalars and arrays as numbers and lists, tuples as lists);
    ``InvalidInputError`` at ``path`` for a non-finite number or a value JSON cannot hold."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, (bool, str, int)):
        return value
    if isinstance(value, float):
        if not np.isfinite(value):
            raise invalid(path, f"{path} must be a finite number, got {value}")
        return value
    if isinstance(value, Mapping):
        return {str(k): json_value(v, f"{path}.{k}") for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_value(v, f"{path}[{i}]") for i, v in enumerate(value)]
    raise invalid(path, f"{path} cannot be sent as JSON ({type(value).__name__})")


def _nested(array: np.ndarray) -> List[Any]:
    """Points as nested lists for JSON; a point with a NaN coordinate becomes ``null``."""
    nested: List[Any] = array.tolist()
    for index in np.argwhere(np.isnan(array).any(axis=-1)):
        *outer, last = index
        row = nested
        for i in outer:
            row = row[i]
        row[last] = None
    return nested


@dataclass(frozen=True, eq=False)
class Request:
    """One request: ``fields`` the JSON fields but the points, ``arrays`` the points by field name
    (``x1``, ``x2`` or ``frames``), float64."""

    fields: Dict[str, Any]
    arrays: Dict[str, np.ndarray]

    def small_json(self) -> bytes:
        """The request's JSON with each points field empty (``[]``): the in-process solver fills them."""
        return json.dumps({**{k: [] for k in self.arrays}, **self.fields}).encode()

    def body(self) -> Dict[str, Any]:
        """The whole request as JSON data (NaN points as ``null``), for the HTTP service."""
        return {**{k: _nested(v) for k, v in self.arrays.items()}, **self.fields}


def two_view_request(
    x1: ArrayLike,
    x2: ArrayLike,
    motions: Optional[int],
    intrinsics: Optional[Tuple[ArrayLike, ArrayLike]],
    image_sizes: Optional[Sequence[Sequence[float]]],
    options: Mapping[str, Any],
) -> Request:
    """The two-view request; absent arguments are left out (the contract's defaults apply)."""
    arrays = {"x1": points("x1", x1, 2), "x2": points("x2", x2, 2)}
    fields: Dict[str, Any] = {}
    if motions is not None:
        fields["motions"] = json_value(motions, "motions")
    if options:
        fields["options"] = json_value(dict(options), "options")
    if intrinsics is not None:
        k1, k2 = intrinsics
        fields["intrinsics"] = {"K1": json_value(np.asarray(k1, dtype=float), "intrinsics.K1"),
                                "K2": json_value(np.asarray(k2, dtype=float), "intrinsics.K2")}
    if image_sizes is not None:
        fields["image_sizes"] = json_value(np.asarray(image_sizes, dtype=float), "image_sizes")
    return Request(fields, arrays)


def multi_frame_request(
    frames: ArrayLike,
    motions: Optional[int],
    method: Optional[str],
    image_size: Optional[Sequence[float]],
    options: Mapping[str, Any],
) -> Request:
    """The multi-frame request; absent arguments are left out (the contract's defaults apply)."""
    arrays = {"frames": points("frames", frames, 3)}
    fields: Dict[str, Any] = {}
    if motions is not None:
        fields["motions"] = json_value(motions, "motions")
    if method is not None:
        fields["method"] = json_value(method, "method")
    if options:
        fields["options"] = json_value(dict(options), "options")
    if image_size is not None:
        fields["image_size"] = json_value(np.asarray(image_size, dtype=float), "image_size")
    return Request(fields, arrays)
