"""multibody: segment point correspondences (numpy arrays) into independently moving rigid bodies.

In-process (the solver is a native module of this package; no service needed)::

    import multibody
    result = multibody.two_view(x1, x2, motions=2)  # x1, x2: (N, 2) pixels
    result.labels, result.fundamental_matrices       # (N,), (2, 3, 3)
    result.svg()                                     # the picture (Jupyter shows it by itself)

``multibody.multi_frame(frames)`` takes (F, P, 2) trajectories, ``multibody.match_images(img1, img2)``
(the ``opencv`` extra) matches two images into ``x1, x2``, and ``multibody.Client(url)`` asks a remote
multibody service the same questions with the same results and errors.
"""

from ._solve import multi_frame, two_view
from .client import Client
from .errors import (
    DeadlineExceededError,
    InvalidInputError,
    MultibodyError,
    OverloadedError,
    UnauthorizedError,
)
from .opencv import from_opencv, match_images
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
    "match_images",
    "multi_frame",
    "two_view",
]
__version__ = "0.1.0"
