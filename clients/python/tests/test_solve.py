"""Happy paths against the real service: both endpoints, the labels, the pictures, the keyword fields."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

import multibody
from conftest import BIN, Fake, Service, example, synth


def test_two_view_finds_the_true_motions(service: Service) -> None:
    request, truth = example("two_view.json"), example("two_view.truth.json")
    x1, x2 = np.array(request["x1"]), np.array(request["x2"])
    result = multibody.Client(service.url).two_view(x1, x2, motions=2)
    assert result.motions == 2
    np.testing.assert_array_equal(result.labels, truth["labels"])
    assert result.labels.dtype.kind == "i"
    # Exact correspondences: the true fundamental matrices (same unit norm and sign convention).
    np.testing.assert_allclose(result.fundamental_matrices, truth["fundamental_matrices"], atol=1e-9)
    assert result.epipoles.shape == (2, 2, 3)
    for F, (e1, e2) in zip(result.fundamental_matrices, result.epipoles):
        np.testing.assert_allclose(F @ e1, 0, atol=1e-9)
        np.testing.assert_allclose(e2 @ F, 0, atol=1e-9)
    assert result.residuals_px.shape == (300,) and result.residuals_px.max() < 1e-6
    assert result.essential_matrices is None
    assert result.multibody["matrix"].shape == (6, 6)
    assert result.model_selection["estimated"] is False
    assert result.refinement is not None and result.refinement["iterations"] >= 0
    assert result.raw["labels"] == truth["labels"]


def test_intrinsics_give_the_essential_matrices(service: Service, tmp_path: Path) -> None:
    truth_file = tmp_path / "truth.json"
    request = synth("two-view", "--motions", "2", "--points", "300", "--seed", "1", "--give-motions",
                    "--intrinsics", "--truth", str(truth_file))
    truth = json.loads(truth_file.read_text())
    K1, K2 = np.array(request["intrinsics"]["K1"]), np.array(request["intrinsics"]["K2"])
    result = multibody.Client(service.url).two_view(
        np.array(request["x1"]), np.array(request["x2"]), 2, intrinsics=(K1, K2)
    )
    np.testing.assert_array_equal(result.labels, truth["labels"])
    np.testing.assert_allclose(result.essential_matrices, truth["essential_matrices"], atol=1e-9)


def test_labels_follow_scikit_learn(service: Service) -> None:
    """Outliers are -1 in `labels_`, as in scikit-learn's clusterers; the options pass through."""
    request, truth = example("two_view.json"), example("two_view.truth.json")
    rng = np.random.default_rng(0)
    wrong = rng.uniform([0, 0], [640, 480], size=(2, 20, 2))  # 20 random "matches"
    x1 = np.vstack([request["x1"], wrong[0]])
    x2 = np.vstack([request["x2"], wrong[1]])
    result = multibody.Client(service.url).two_view(x1, x2, motions=2, outlier_threshold_px=1.0)
    labels = result.labels_
    assert labels is result.labels
    np.testing.assert_array_equal(labels[:300], truth["labels"])
    # A random match is an outlier unless it happens to lie within 1 px of a motion.
    extra = labels[300:]
    assert np.all((extra == -1) | (result.residuals_px[300:] < 1.0))
    assert np.count_nonzero(extra == -1) >= 15
    assert set(np.unique(labels)) <= {-1, 0, 1}


def test_multi_frame_finds_the_true_motions(service: Service) -> None:
    request, truth = example("multi_frame.json"), example("multi_frame.truth.json")
    frames = np.array(request["frames"])  # (8, 120, 2)
    result = multibody.Client(service.url).multi_frame(frames, 2, "seginit-lsa", return_depths=True)
    assert result.motions == 2 and result.method == "seginit-lsa" and result.converged
    np.testing.assert_array_equal(result.labels, truth["labels"])
    np.testing.assert_array_equal(result.points, np.bincount(result.labels))
    assert result.cameras.shape == (2, 8, 3, 4)
    assert result.fundamental_matrices.shape == (2, 7, 3, 3)
    assert result.rank4_residual.shape == (2,) and result.rank4_residual.max() < 1e-9
    assert result.depths is not None and result.depths.shape == (8, 120)
    assert np.isfinite(result.depths).all()
    assert np.array_equal(result.labels_, result.labels)


def test_without_depths_there_are_none(service: Service) -> None:
    frames = np.array(example("multi_frame.json")["frames"])
    assert multibody.Client(service.url).multi_frame(frames, 2).depths is None


def _plot(request: dict, response: dict, tmp_path: Path) -> str:
    """The picture `multibody plot` draws for a request and its response."""
    (tmp_path / "request.json").write_text(json.dumps(request))
    (tmp_path / "response.json").write_text(json.dumps(response))
    out = tmp_path / "out.svg"
    subprocess.run([BIN, "plot", str(tmp_path / "request.json"), str(tmp_path / "response.json"),
                    "-o", str(out)], check=True, capture_output=True)
    return out.read_text()


def test_two_view_svg_is_the_plot(service: Service, tmp_path: Path) -> None:
    request = example("two_view.json")
    client = multibody.Client(service.url)
    args = (np.array(request["x1"]), np.array(request["x2"]), 2)
    svg = client.two_view_svg(*args, image_sizes=request["image_sizes"])
    assert svg.lstrip().startswith("<svg") or svg.lstrip().startswith("<?xml")
    response = client.two_view(*args, image_sizes=request["image_sizes"]).raw
    assert svg == _plot(request, response, tmp_path)


def test_multi_frame_svg_is_the_plot(service: Service, tmp_path: Path) -> None:
    request = example("multi_frame.json")
    client = multibody.Client(service.url)
    frames = np.array(request["frames"])
    svg = client.multi_frame_svg(frames, 2, image_size=request["image_size"])
    response = client.multi_frame(frames, 2, image_size=request["image_size"]).raw
    assert "<svg" in svg and svg == _plot(request, response, tmp_path)


def test_missing_entries_are_sent_as_null(fake: Fake) -> None:
    fake.answer(200, example("multi_frame.response.json"))
    frames = np.array(example("multi_frame.json")["frames"])
    frames[1, 3] = np.nan
    frames[5, 0, 1] = np.nan  # one NaN coordinate is enough
    result = multibody.Client(fake.url).multi_frame(frames)
    (path, headers, body), = fake.requests
    assert path == "/v1/multi-frame" and body == {"frames": body["frames"]}
    assert body["frames"][1][3] is None and body["frames"][5][0] is None
    missing = {(f, p) for f, frame in enumerate(body["frames"]) for p, x in enumerate(frame) if x is None}
    assert missing == {(1, 3), (5, 0)}
    assert body["frames"][1][4] == frames[1, 4].tolist()
    assert result.labels.shape == (120,)


def test_missing_entries_on_the_service(service: Service) -> None:
    """The default method (fused-lsa) takes missing entries and still finds the truth; a method that
    needs complete tracks answers 422 at the first missing entry."""
    frames = np.array(example("multi_frame.json")["frames"])
    frames[1, 3] = np.nan
    client = multibody.Client(service.url)
    result = client.multi_frame(frames, 2)
    assert result.method == "fused-lsa"
    np.testing.assert_array_equal(result.labels, example("multi_frame.truth.json")["labels"])
    with pytest.raises(multibody.InvalidInputError) as caught:
        client.multi_frame(frames, 2, "seginit-lsa")
    error = caught.value
    assert (error.status, error.code, error.path) == (422, "invalid_input", "frames[1][3]")
    assert "needs complete trajectories" in error.message


def test_unknown_response_fields_are_kept_in_raw(fake: Fake) -> None:
    response = example("two_view.response.json")
    del response["refinement"]  # optional in the contract
    response.update(noise_scale_px=0.25, outliers=3, new_section={"anything": [1, 2]})
    fake.answer(200, response)
    request = example("two_view.json")
    result = multibody.Client(fake.url).two_view(request["x1"], request["x2"])
    np.testing.assert_array_equal(result.labels, response["labels"])
    assert result.refinement is None
    assert result.raw["noise_scale_px"] == 0.25 and result.raw["outliers"] == 3


def test_requests_carry_only_the_given_fields(fake: Fake) -> None:
    fake.answer(200, example("two_view.response.json"))
    x = np.arange(20.0).reshape(10, 2)
    multibody.Client(fake.url, token="t0k").two_view(x, x + 1, seed=np.int64(7), refine=False)
    (path, headers, body), = fake.requests
    assert body == {"x1": x.tolist(), "x2": (x + 1).tolist(), "options": {"seed": 7, "refine": False}}
    assert headers["Authorization"] == "Bearer t0k" and headers["Accept"] == "application/json"


@pytest.mark.parametrize("bad", [np.zeros((4, 3)), np.zeros(4), np.zeros((2, 4, 2))])
def test_wrong_shapes_are_refused_before_sending(bad: np.ndarray) -> None:
    with pytest.raises(ValueError, match=r"x1 must have shape \(N, 2\)"):
        multibody.Client("http://127.0.0.1:9").two_view(bad, np.zeros((4, 2)))


def test_infinite_coordinates_are_refused_before_sending() -> None:
    x = np.zeros((4, 2))
    x[2, 0] = np.inf
    with pytest.raises(ValueError, match="x2 has infinite coordinates"):
        multibody.Client("http://127.0.0.1:9").two_view(np.zeros((4, 2)), x)

