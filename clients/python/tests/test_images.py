"""From two images to a segmentation: match_images on a synthetic pair rendered with OpenCV
(examples/image_pair.py: a textured background and two textured boxes, each moving rigidly on its
own), then two_view, measured against the rendered truth. Needs the `opencv` extra (the suite's
install has it)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import cv2
import numpy as np
import pytest

import multibody
from conftest import REPO


def load_example() -> ModuleType:
    """examples/image_pair.py as a module."""
    spec = importlib.util.spec_from_file_location("image_pair", REPO / "examples" / "image_pair.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["image_pair"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


PAIR = load_example()


@pytest.fixture(scope="module")
def rendered() -> tuple:
    """The scene, both views and their maps of which quad each pixel shows."""
    quads = PAIR.scene()
    image1, index1 = PAIR.render(quads, 0)
    image2, index2 = PAIR.render(quads, 1)
    return quads, image1, index1, image2, index2


def test_the_pair_is_segmented_as_rendered(rendered: tuple) -> None:
    """Measured on the commit that wrote it (opencv-python-headless 5.1.0.95, which
    tests/python_client.rs installs): 2941 matches, 2935 of them within 2 px of the truth, 3 motions,
    1.33 % (39) of the correct matches in the wrong motion, and the true positions 0.0020 px (median
    Sampson distance) from the epipolar geometry found. The bounds sit just above."""
    quads, image1, index1, image2, index2 = rendered
    x1, x2 = multibody.match_images(image1, image2)
    bodies, truth_x2 = PAIR.true_positions(quads, index1, index2, x1)
    result = multibody.two_view(x1, x2)
    evaluation = PAIR.evaluate(result, x1, x2, bodies, truth_x2)
    assert evaluation.motions == 3
    assert evaluation.correct >= 2900
    assert evaluation.misclassified <= 0.014
    assert evaluation.sampson_px <= 0.0025
    # Each motion's fundamental matrix is its body's: the truth's correspondences of that body fit it.
    for body, motion in enumerate(PAIR.MOTIONS):
        true_F = PAIR.true_fundamental(motion)
        on_body = bodies == body
        assert PAIR.sampson(true_F, x1[on_body], truth_x2[on_body]).max() < 1e-6  # the truth is exact
    assert "<svg" in result.svg()


def test_matches_are_the_truth(rendered: tuple) -> None:
    """Nearly every SIFT match lands within 2 px of where its surface point truly is."""
    quads, image1, index1, image2, index2 = rendered
    x1, x2 = multibody.match_images(image1, image2)
    bodies, truth_x2 = PAIR.true_positions(quads, index1, index2, x1)
    good = (bodies >= 0) & (np.linalg.norm(x2 - np.nan_to_num(truth_x2, nan=1e9), axis=1) < 2.0)
    assert good.mean() >= 0.997 and set(bodies[good]) == {0, 1, 2}  # measured: 2935 of 2941
    assert x1.dtype == np.float64 and x1.shape == x2.shape and x1.shape[1] == 2


def test_matching_is_deterministic_and_reads_files(rendered: tuple, tmp_path: Path) -> None:
    _, image1, _, image2, _ = rendered
    cv2.imwrite(str(tmp_path / "1.png"), image1)
    cv2.imwrite(str(tmp_path / "2.png"), cv2.cvtColor(image2, cv2.COLOR_GRAY2BGR))
    arrays = multibody.match_images(image1, image2)
    files = multibody.match_images(tmp_path / "1.png", str(tmp_path / "2.png"))
    for a, f in zip(arrays, files):
        np.testing.assert_array_equal(a, f)
    # Floats in 0..1 are read as 0..255.
    floats = multibody.match_images(image1 / 255.0, image2.astype(np.float32) / 255)
    np.testing.assert_array_equal(floats[0], arrays[0])
    # No duplicate pairs; the mutual check and a stricter ratio keep fewer.
    assert len(np.unique(np.hstack(arrays), axis=0)) == len(arrays[0])
    loose = multibody.match_images(image1, image2, mutual=False, ratio=0.9)
    strict = multibody.match_images(image1, image2, ratio=0.5)
    assert len(strict[0]) < len(arrays[0]) < len(loose[0])


def test_images_without_texture_give_no_matches() -> None:
    flat = np.full((64, 64), 128, np.uint8)
    x1, x2 = multibody.match_images(flat, flat)
    assert x1.shape == (0, 2) and x2.shape == (0, 2)


@pytest.mark.parametrize("bad", [np.zeros((8, 8)), np.zeros((32, 32, 2)), np.array([["a"] * 32] * 32)])
def test_not_an_image_is_invalid_input(bad: np.ndarray) -> None:
    with pytest.raises(multibody.InvalidInputError) as caught:
        multibody.match_images(bad, np.zeros((32, 32), np.uint8))
    assert (caught.value.code, caught.value.path) == ("invalid_input", "image1")


def test_an_unreadable_file_is_invalid_input(tmp_path: Path) -> None:
    with pytest.raises(multibody.InvalidInputError) as caught:
        multibody.match_images(np.zeros((32, 32), np.uint8), tmp_path / "missing.png")
    assert (caught.value.code, caught.value.path) == ("invalid_input", "image2")
