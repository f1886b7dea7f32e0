"""Python client of the multibody service: segment point correspondences (numpy arrays) into
independently moving rigid bodies.

    import multibody
    client = multibody.Client("http://localhost:8080")
    result = client.two_view(x1, x2, motions=2)  # x1, x2: (N, 2) pixels
    result.labels, result.fundamental_matrices    # (N,), (2, 3, 3)
"""

from .client import Client
from .errors import (
    DeadlineExceededError,
    InvalidInputError,
    MultibodyError,
    OverloadedError,
    UnauthorizedError,
)
from .opencv import from_opencv
from .results import MultiFrameResult, TwoViewResult

__all__ = [
    "Client",
    "DeadlineExceededError",
    "InvalidInputError",
    "MultiFrameResult",
    "MultibodyError",
    "OverloadedError",
    "TwoViewResult",
    "UnauthorizedError",
    "from_opencv",
]
__version__ = "0.1.0"
