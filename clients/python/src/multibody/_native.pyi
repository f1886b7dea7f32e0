"""Types of the native module (clients/python/rust/src/lib.rs); call it through ``multibody``."""

from typing import Optional

import numpy as np

class NativeError(Exception):
    """A contract error: ``args`` are ``(code, message, path)``."""

def solve_two_view(
    request: bytes, x1: np.ndarray, x2: np.ndarray, deadline_ms: Optional[float] = None
) -> str:
    """Solve a two-view request (JSON without the points, and the points); the response JSON."""

def solve_multi_frame(request: bytes, frames: np.ndarray, deadline_ms: Optional[float] = None) -> str:
    """Solve a multi-frame request (JSON without the trajectories, and the trajectories)."""

def plot_two_view(request: bytes, x1: np.ndarray, x2: np.ndarray, response: bytes) -> str:
    """The ``multibody plot`` picture of a two-view request and its response (SVG text)."""

def plot_multi_frame(request: bytes, frames: np.ndarray, response: bytes) -> str:
    """The ``multibody plot`` picture of a multi-frame request and its response (SVG text)."""

def take_peak_solves() -> int:
    """The most solves that ran at once without the GIL since the last call."""

__version__: str
