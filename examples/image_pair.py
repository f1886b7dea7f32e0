"""From two images to a segmentation, on a synthetic pair with known motions.

Renders two 640x480 views (OpenCV) of a textured background (two walls meeting in a corner) and two
textured boxes, each of the three moving rigidly on its own between the views; matches the images
with ``multibody.match_images`` (SIFT, ratio test, mutual check), segments the matches with
``multibody.two_view``, measures the segmentation against the rendered truth, and writes the picture.

    pip install "./clients/python[opencv]"
    python examples/image_pair.py            # prints the errors, writes target/image_pair.svg

The scene is made of planar textured quads, each drawn into each view by the homography its plane
induces (painter's order, far to near), so the truth of every pixel is exact: which quad it shows, and
where that surface point lands in the other view. The test clients/python/tests/test_images.py
renders the same pair and bounds the same errors.
"""

from __future__ import annotations

import argparse
import itertools
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Sequence, Tuple

import cv2
import numpy as np

import multibody

WIDTH, HEIGHT = 640, 480
K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])
TEXTURE = 384  # texture side, pixels


def rotation(axis: Sequence[float], degrees: float) -> np.ndarray:
    """The rotation by ``degrees`` about ``axis`` (Rodrigues)."""
    vector = np.asarray(axis, dtype=float)
    vector = vector / np.linalg.norm(vector) * np.radians(degrees)
    return cv2.Rodrigues(vector)[0]


@dataclass(frozen=True)
class Quad:
    """A textured planar rectangle ``origin + a * u + b * v`` (a, b in 0..1), camera-1 coordinates,
    carried by body ``body``, seen from the side its ``normal`` points to."""

    origin: np.ndarray
    u: np.ndarray
    v: np.ndarray
    normal: np.ndarray
    body: int
    texture: np.ndarray


@dataclass(frozen=True)
class Motion:
    """A rigid motion from camera-1 coordinates to camera-2 coordinates: X2 = R X1 + t."""

    R: np.ndarray
    t: np.ndarray


def about(centre: Sequence[float], R: np.ndarray, shift: Sequence[float]) -> Motion:
    """The motion that turns a body by R about its ``centre`` and then shifts it by ``shift``."""
    c = np.asarray(centre, dtype=float)
    return Motion(R, c - R @ c + np.asarray(shift, dtype=float))


BOX1, BOX2 = (-1.3, 0.3, 6.5), (1.6, -0.2, 7.5)
# Body 0 the background (the camera's own motion), bodies 1 and 2 the boxes.
MOTIONS = (
    Motion(rotation([0, 1, 0], 2.0), np.array([0.45, 0.05, 0.10])),
    about(BOX1, rotation([1, 2, 0], 12.0), [0.05, 0.20, 0.30]),
    about(BOX2, rotation([0, 1, 1], -10.0), [0.35, -0.10, -0.25]),
)


def texture(seed: int, size: int = TEXTURE) -> np.ndarray:
    """A blobby grayscale texture, sums of blurred noise at three scales, stretched to 0..255."""
    rng = np.random.default_rng(seed)
    image = np.zeros((size, size))
    for sigma, weight in ((1.5, 1.0), (4.0, 1.5), (10.0, 2.0)):
        noise = rng.standard_normal((size, size))
        image += weight * cv2.GaussianBlur(noise, (0, 0), sigma) * sigma
    image = (image - image.min()) / (image.max() - image.min())
    return np.clip(255 * image, 0, 255).astype(np.uint8)


def box(centre: Sequence[float], side: float, yaw: float, body: int, seed: int) -> List[Quad]:
    """The six faces of a cube (side ``side``, turned ``yaw`` degrees about the vertical), each with
    its own texture; a view draws those that face it."""
    R = rotation([0, 1, 0], yaw)
    c = np.asarray(centre, dtype=float)
    half = side / 2
    faces = []
    for k, (axis, sign) in enumerate(itertools.product(range(3), (-1.0, 1.0))):
        normal = sign * R[:, axis]
        a, b = (R[:, i] * half for i in range(3) if i != axis)
        faces.append(Quad(c + normal * half - a - b, 2 * a, 2 * b, normal, body, texture(seed + k)))
    return faces


def wall(origin: Sequence[float], u: Sequence[float], v: Sequence[float], seed: int) -> Quad:
    """A background wall (body 0) facing camera 1."""
    o, du, dv = (np.asarray(w, dtype=float) for w in (origin, u, v))
    normal = np.cross(du, dv)
    if normal @ (o + (du + dv) / 2) > 0:
        normal = -normal
    return Quad(o, du, dv, normal / np.linalg.norm(normal), 0, texture(seed, 2 * TEXTURE))


def scene() -> List[Quad]:
    """The background corner (body 0) and the two boxes (bodies 1 and 2)."""
    left = wall([-9.0, -6.0, 11.0], [9.0, 0.0, 3.0], [0.0, 12.0, 0.0], 1)
    right = wall([0.0, -6.0, 14.0], [9.0, 0.0, -3.0], [0.0, 12.0, 0.0], 2)
    return [left, right, *box(BOX1, 1.6, 35.0, 1, 10), *box(BOX2, 1.8, 30.0, 2, 20)]


def _homography(quad: Quad, motion: Motion) -> np.ndarray:
    """Texture pixel (s, t) -> image pixel of ``quad`` after ``motion``."""
    size = quad.texture.shape[0]
    columns = np.column_stack([motion.R @ quad.u / size, motion.R @ quad.v / size,
                               motion.R @ quad.origin + motion.t])
    return K @ columns


def render(quads: Sequence[Quad], view: int) -> Tuple[np.ndarray, np.ndarray]:
    """View 0 (camera 1) or 1 (camera 2): the image (uint8) and the index of the quad each pixel shows
    (-1: none), far quads drawn first."""
    identity = Motion(np.eye(3), np.zeros(3))
    motion = [identity if view == 0 else MOTIONS[q.body] for q in quads]
    centre = [m.R @ (q.origin + (q.u + q.v) / 2) + m.t for q, m in zip(quads, motion)]
    facing = [(m.R @ q.normal) @ -c > 0 for q, m, c in zip(quads, motion, centre)]
    image = np.full((HEIGHT, WIDTH), 128, np.uint8)
    index = np.full((HEIGHT, WIDTH), -1, np.int32)
    for i in np.argsort([c[2] for c in centre])[::-1]:
        if not facing[i]:
            continue
        H = _homography(quads[i], motion[i])
        drawn = cv2.warpPerspective(quads[i].texture, H, (WIDTH, HEIGHT), flags=cv2.INTER_LINEAR)
        mask = cv2.warpPerspective(np.ones_like(quads[i].texture), H, (WIDTH, HEIGHT),
                                   flags=cv2.INTER_NEAREST)
        image[mask > 0] = drawn[mask > 0]
        index[mask > 0] = i
    return image, index


def true_positions(quads: Sequence[Quad], index1: np.ndarray, index2: np.ndarray,
                   x1: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """For each view-1 point: its body (-1 where the surface there is hidden in view 2, or off the
    scene) and where its surface point is in view 2 (NaN with body -1)."""
    bodies = np.full(len(x1), -1)
    x2 = np.full((len(x1), 2), np.nan)
    K_inv = np.linalg.inv(K)
    for j, (px, py) in enumerate(x1):
        q = index1[int(round(py)), int(round(px))]
        if q < 0:
            continue
        quad = quads[q]
        normal = np.cross(quad.u, quad.v)
        ray = K_inv @ np.array([px, py, 1.0])
        X = ray * (normal @ quad.origin) / (normal @ ray)
        motion = MOTIONS[quad.body]
        image = K @ (motion.R @ X + motion.t)
        p = image[:2] / image[2]
        col, row = int(round(p[0])), int(round(p[1]))
        if 0 <= col < WIDTH and 0 <= row < HEIGHT and index2[row, col] == q:
            bodies[j], x2[j] = quad.body, p
    return bodies, x2


def true_fundamental(motion: Motion) -> np.ndarray:
    """The fundamental matrix of a motion, x2^T F x1 = 0 in pixels."""
    t = motion.t
    skew = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
    K_inv = np.linalg.inv(K)
    return K_inv.T @ skew @ motion.R @ K_inv


def sampson(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Sampson distances (px) of correspondences under F."""
    h1 = np.column_stack([x1, np.ones(len(x1))])
    h2 = np.column_stack([x2, np.ones(len(x2))])
    Fx1, Ftx2 = h1 @ F.T, h2 @ F
    num = np.einsum("ij,ij->i", h2, Fx1)
    den = Fx1[:, 0] ** 2 + Fx1[:, 1] ** 2 + Ftx2[:, 0] ** 2 + Ftx2[:, 1] ** 2
    return np.abs(num) / np.sqrt(den)


@dataclass(frozen=True)
class Evaluation:
    """The segmentation of the matches against the rendered truth."""

    matches: int  # matches found
    correct: int  # matches within 2 px of the truth
    motions: int  # motions the solver found
    misclassified: float  # fraction of the correct matches not in their body's motion (best relabelling)
    outliers_kept: float  # fraction of the wrong matches given a motion
    sampson_px: float  # median over the correct matches of their true position's Sampson distance
    #                    under the fundamental matrix of the motion they were given


def evaluate(result: multibody.TwoViewResult, x1: np.ndarray, x2: np.ndarray,
             bodies: np.ndarray, truth_x2: np.ndarray) -> Evaluation:
    """Compare the solve with the truth: the best one-to-one pairing of motions with bodies decides
    which labels count as right."""
    correct = (bodies >= 0) & (np.linalg.norm(x2 - np.nan_to_num(truth_x2, nan=1e9), axis=1) < 2.0)
    labels = result.labels
    n = result.motions
    best = None
    for pairing in itertools.permutations(range(max(n, 3)), n):  # motion i -> body pairing[i]
        mapped = np.array([pairing[label] if label >= 0 else -1 for label in labels])
        wrong = int(np.count_nonzero(mapped[correct] != bodies[correct]))
        if best is None or wrong < best[0]:
            best = (wrong, mapped)
    wrong, _ = best
    given = labels[correct] >= 0
    distances = [sampson(result.fundamental_matrices[label], x1[j:j + 1], truth_x2[j:j + 1])[0]
                 for j, label in zip(np.flatnonzero(correct)[given], labels[correct][given])]
    outliers = ~correct
    return Evaluation(
        matches=len(x1),
        correct=int(correct.sum()),
        motions=n,
        misclassified=wrong / max(1, int(correct.sum())),
        outliers_kept=float(np.mean(labels[outliers] >= 0)) if outliers.any() else 0.0,
        sampson_px=float(np.median(distances)) if distances else float("nan"),
    )


def run() -> Tuple[Dict[str, np.ndarray], multibody.TwoViewResult, Evaluation]:
    """Render, match, segment, evaluate: the images, the result and its evaluation."""
    quads = scene()
    image1, index1 = render(quads, 0)
    image2, index2 = render(quads, 1)
    x1, x2 = multibody.match_images(image1, image2)
    bodies, truth_x2 = true_positions(quads, index1, index2, x1)
    result = multibody.two_view(x1, x2, image_sizes=[[WIDTH, HEIGHT], [WIDTH, HEIGHT]])
    images = {"image1": image1, "image2": image2}
    return images, result, evaluate(result, x1, x2, bodies, truth_x2)


def main() -> None:
    """Run the example and write its picture (and, with --images, the two rendered views)."""
    target = Path(__file__).resolve().parents[1] / "target"
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=target / "image_pair.svg", help="the SVG to write")
    parser.add_argument("--images", type=Path, help="also write view1.png and view2.png in this folder")
    args = parser.parse_args()
    images, result, evaluation = run()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(result.svg())
    if args.images:
        args.images.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(args.images / "view1.png"), images["image1"])
        cv2.imwrite(str(args.images / "view2.png"), images["image2"])
    print(f"{evaluation.matches} matches ({evaluation.correct} within 2 px of the truth), "
          f"{evaluation.motions} motions found")
    print(f"misclassified: {100 * evaluation.misclassified:.2f} % of the correct matches; "
          f"wrong matches given a motion: {100 * evaluation.outliers_kept:.1f} %")
    print(f"median Sampson distance of the true positions: {evaluation.sampson_px:.3f} px")
    print(f"wrote {os.path.relpath(args.out)}")


if __name__ == "__main__":
    main()
