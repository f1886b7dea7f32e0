"""The in-process solver (multibody.two_view / multi_frame, the native module): the true answers, the
same results and errors as the service, numpy dtypes, missing entries, deadlines, pictures, threads."""

from __future__ import annotations

import json
import os
import subprocess
import threading
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Tuple

import numpy as np
import pytest

import multibody
from multibody import _native
from conftest import BIN, Service, example, synth

TWO_VIEW = example("two_view.json")
X1, X2 = np.array(TWO_VIEW["x1"]), np.array(TWO_VIEW["x2"])
TRUTH = example("two_view.truth.json")
MULTI_FRAME = example("multi_frame.json")
FRAMES = np.array(MULTI_FRAME["frames"])


def without_timings(raw: Dict[str, Any]) -> Dict[str, Any]:
    """A response without its timings (the one field that differs between two runs)."""
    return {k: v for k, v in raw.items() if k != "timings_ms"}


def test_two_view_finds_the_true_motions() -> None:
    result = multibody.two_view(X1, X2, motions=2)
    assert isinstance(result, multibody.TwoViewResult) and result.motions == 2
    np.testing.assert_array_equal(result.labels, TRUTH["labels"])
    assert result.labels.dtype.kind == "i" and result.labels_ is result.labels
    np.testing.assert_allclose(result.fundamental_matrices, TRUTH["fundamental_matrices"], atol=1e-9)
    for F, (e1, e2) in zip(result.fundamental_matrices, result.epipoles):
        np.testing.assert_allclose(F @ e1, 0, atol=1e-9)
        np.testing.assert_allclose(e2 @ F, 0, atol=1e-9)
    assert result.residuals_px.shape == (300,) and result.residuals_px.max() < 1e-6
    assert result.timings_ms["total"] > 0


def test_two_view_answers_as_the_service(service: Service) -> None:
    """Every field of the in-process answer equals the service's (timings aside), as the same classes;
    the example's n is estimated here, and its options are the JSON's."""
    options = dict(seed=3, max_hypotheses=32)
    local = multibody.two_view(X1, X2, **options)
    remote = multibody.Client(service.url).two_view(X1, X2, **options)
    assert type(local) is type(remote)
    assert without_timings(local.raw) == without_timings(remote.raw)
    assert local.model_selection["estimated"] is True and local.motions == 2


def test_the_stored_example_response() -> None:
    """examples/two_view.json solved in-process gives examples/two_view.response.json (timings aside)."""
    request = dict(TWO_VIEW)
    x1, x2 = request.pop("x1"), request.pop("x2")
    result = multibody.two_view(x1, x2, request.pop("motions", None), **request.pop("options"),
                                **request)
    assert without_timings(result.raw) == without_timings(example("two_view.response.json"))


def test_multi_frame_answers_as_the_service(service: Service) -> None:
    local = multibody.multi_frame(FRAMES, 2, "seginit-lsa", return_depths=True)
    np.testing.assert_array_equal(local.labels, example("multi_frame.truth.json")["labels"])
    assert local.method == "seginit-lsa" and local.depths is not None and local.depths.shape == (8, 120)
    remote = multibody.Client(service.url).multi_frame(FRAMES, 2, "seginit-lsa", return_depths=True)
    assert without_timings(local.raw) == without_timings(remote.raw)
    default = multibody.multi_frame(FRAMES)
    assert default.method == "fused-lsa" and default.motions == 2


@pytest.mark.parametrize("dtype", [np.float32, np.int32, np.int64, np.uint16])
def test_numpy_dtypes_solve_as_their_float64_values(dtype: Any) -> None:
    """float32 and integer arrays are read as the float64 of their values (the same answer exactly)."""
    scale = 1.0 if np.dtype(dtype).kind == "f" else 4.0  # integers: quarter pixels, kept non-negative
    x1, x2 = (np.asarray(x * scale, dtype=dtype) for x in (X1, X2))
    assert np.dtype(dtype).kind == "f" or (X1.min() >= 0 and X2.min() >= 0)
    typed = multibody.two_view(x1, x2, motions=2)
    as_float = multibody.two_view(x1.astype(np.float64), x2.astype(np.float64), motions=2)
    assert without_timings(typed.raw) == without_timings(as_float.raw)
    assert np.count_nonzero(typed.labels == np.array(TRUTH["labels"])) >= 290


def test_lists_and_non_contiguous_arrays() -> None:
    wide = np.hstack([X1, X2])  # (N, 4): x1 and x2 as strided column views
    views = multibody.two_view(wide[:, :2], wide[:, 2:], motions=2)
    lists = multibody.two_view(X1.tolist(), X2.tolist(), motions=2)
    assert without_timings(views.raw) == without_timings(lists.raw)
    np.testing.assert_array_equal(lists.labels, TRUTH["labels"])


def test_missing_entries_are_nan() -> None:
    """A NaN coordinate marks a missing entry: the default method takes it; one needing complete
    tracks refuses it at its path, as the service does."""
    frames = FRAMES.copy()
    frames[1, 3] = np.nan
    frames[5, 0, 1] = np.nan
    result = multibody.multi_frame(frames, 2)
    assert result.method == "fused-lsa" and result.labels.shape == (120,)
    np.testing.assert_array_equal(result.labels, example("multi_frame.truth.json")["labels"])
    with pytest.raises(multibody.InvalidInputError) as caught:
        multibody.multi_frame(frames, 2, "seginit-lsa")
    assert (caught.value.status, caught.value.code, caught.value.path) == (422, "invalid_input", "frames[1][3]")


def test_a_track_seen_in_fewer_than_two_frames_is_minus_one_and_counted() -> None:
    """A track seen in one frame is left out of the solve, labelled -1 and counted; the others keep the
    truth (and its depths are NaN when depths are asked for)."""
    frames = FRAMES.copy()
    frames[1:, 5] = np.nan
    result = multibody.multi_frame(frames, 2, return_depths=True)
    assert result.short_tracks == 1 and result.labels[5] == -1
    truth = np.array(example("multi_frame.truth.json")["labels"])
    keep = np.arange(len(truth)) != 5
    np.testing.assert_array_equal(result.labels[keep], truth[keep])
    assert np.isnan(result.depths[:, 5]).all() and np.isfinite(result.depths[:, keep]).all()


def error_of(call: Callable[[], Any]) -> Tuple[Any, ...]:
    """(class, status, code, message, path) of the error ``call`` raises."""
    with pytest.raises(multibody.MultibodyError) as caught:
        call()
    e = caught.value
    return type(e), e.status, e.code, e.message, e.path


BAD_TWO_VIEW = [
    ("lengths", (X1[:3], X2[:2]), {}),
    ("too few", (X1[:12], X2[:12], 2), {}),
    ("unknown option", (X1, X2), {"no_such_option": 1}),
    ("option type", (X1, X2), {"seed": "x"}),
    ("option range", (X1, X2), {"max_hypotheses": 0}),
    ("motions range", (X1, X2, 9), {}),
    ("bad enum", (X1, X2), {"init": "nope"}),
    ("threshold", (X1, X2), {"outlier_threshold_px": 1e9}),
    ("degenerate", (np.zeros((40, 2)), np.zeros((40, 2)), 1), {}),
    ("intrinsics", (X1, X2, 2), {"intrinsics": (np.eye(3), -np.eye(3))}),
]


@pytest.mark.parametrize("case, args, kwargs", BAD_TWO_VIEW, ids=[c[0] for c in BAD_TWO_VIEW])
def test_errors_are_the_services(service: Service, case: str, args: Tuple[Any, ...],
                                 kwargs: Dict[str, Any]) -> None:
    """The same class, status, code, message and path in-process as from the service; serde's messages
    end with where in the JSON text the service read the field, which in-process has no meaning."""
    local = error_of(lambda: multibody.two_view(*args, **kwargs))
    remote = error_of(lambda: multibody.Client(service.url).two_view(*args, **kwargs))
    assert issubclass(local[0], multibody.InvalidInputError) and local[2] != "internal"
    assert " at line " not in local[3]
    assert local == remote[:3] + (remote[3].split(" at line ")[0],) + remote[4:]


def test_invalid_points_name_their_place() -> None:
    x = X2.copy()
    x[17, 0] = np.nan
    assert error_of(lambda: multibody.two_view(X1, x)) == (
        multibody.InvalidInputError, 422, "invalid_input", "x2[17][0] is not a finite number", "x2[17][0]")
    x[17, 0] = np.inf
    assert error_of(lambda: multibody.two_view(X1, x))[2:] == (
        "invalid_input", "x2 has infinite coordinates (first at x2[17][0])", "x2[17][0]")


@pytest.mark.parametrize("bad, path", [
    (np.zeros((4, 3)), "x1"), (np.zeros(4), "x1"), (np.zeros((2, 4, 2)), "x1"),
    (np.array([["a", "b"]] * 4), "x1"), (np.zeros((4, 2), dtype=bool), "x1"),
    (np.zeros((4, 2), dtype=complex), "x1"), ([[1, 2], [3]], "x1"),
])
def test_wrong_arrays_raise_invalid_input(bad: Any, path: str) -> None:
    with pytest.raises(multibody.InvalidInputError) as caught:
        multibody.two_view(bad, np.zeros((4, 2)))
    assert (caught.value.status, caught.value.code, caught.value.path) == (422, "invalid_input", path)
    assert isinstance(caught.value, ValueError)


def test_non_finite_options_are_refused_at_their_path() -> None:
    with pytest.raises(multibody.InvalidInputError) as caught:
        multibody.two_view(X1, X2, smoothing=float("nan"))
    assert (caught.value.code, caught.value.path) == ("invalid_input", "options.smoothing")
    result = multibody.two_view(X1, X2, np.int64(2), seed=np.uint64(1), smoothing=np.float32(0.5))
    assert result.motions == 2  # numpy scalars are their values


def test_deadline_bounds_a_call() -> None:
    big = synth("two-view", "--motions", "3", "--points", "1000", "--seed", "2", "--give-motions")
    with pytest.raises(multibody.DeadlineExceededError) as caught:
        multibody.two_view(big["x1"], big["x2"], big["motions"], deadline_ms=1)
    assert (caught.value.status, caught.value.code) == (504, "deadline_exceeded")
    # A generous deadline changes nothing.
    assert multibody.two_view(X1, X2, 2, deadline_ms=60_000).labels.tolist() == TRUTH["labels"]
    with pytest.raises(multibody.DeadlineExceededError):
        multibody.multi_frame(FRAMES, 2, deadline_ms=1e-3)


@pytest.mark.parametrize("bad", [0, -5, float("nan"), float("inf"), "10", True])
def test_bad_deadlines_are_invalid_input(bad: Any) -> None:
    with pytest.raises(multibody.InvalidInputError) as caught:
        multibody.two_view(X1, X2, deadline_ms=bad)
    assert (caught.value.code, caught.value.path) == ("invalid_input", "deadline_ms")


def plot(request: Dict[str, Any], response: Dict[str, Any], tmp_path: Path) -> str:
    """The picture `multibody plot` draws for a request and its response."""
    (tmp_path / "request.json").write_text(json.dumps(request))
    (tmp_path / "response.json").write_text(json.dumps(response))
    out = tmp_path / "out.svg"
    subprocess.run([BIN, "plot", str(tmp_path / "request.json"), str(tmp_path / "response.json"),
                    "-o", str(out)], check=True, capture_output=True)
    return out.read_text()


def test_two_view_pictures_are_the_plot(service: Service, tmp_path: Path) -> None:
    sizes = TWO_VIEW["image_sizes"]
    result = multibody.two_view(X1, X2, 2, image_sizes=sizes)
    svg = result.svg()
    assert svg.lstrip().startswith("<svg") and result._repr_svg_() == svg
    assert svg == plot({"x1": X1.tolist(), "x2": X2.tolist(), "motions": 2, "image_sizes": sizes},
                       result.raw, tmp_path)
    # A result from the service draws itself too, and as the service draws it.
    client = multibody.Client(service.url)
    remote = client.two_view(X1, X2, 2, image_sizes=sizes)
    assert remote.svg() == client.two_view_svg(X1, X2, 2, image_sizes=sizes)


def test_multi_frame_pictures_are_the_plot(service: Service, tmp_path: Path) -> None:
    size = MULTI_FRAME["image_size"]
    frames = FRAMES.copy()
    frames[2, 7] = np.nan
    result = multibody.multi_frame(frames, 2, image_size=size)
    request = {"frames": [[None if np.isnan(p).any() else p.tolist() for p in f] for f in frames],
               "motions": 2, "image_size": size}
    assert result.svg() == plot(request, result.raw, tmp_path) and "<svg" in result._repr_svg_()
    assert multibody.Client(service.url).multi_frame(frames, 2, image_size=size).svg() == result.svg()


def test_a_result_without_its_request_cannot_draw() -> None:
    result = multibody.TwoViewResult.from_json(example("two_view.response.json"))
    with pytest.raises(ValueError, match="from JSON alone"):
        result.svg()


def test_the_package_is_typed() -> None:
    package = Path(multibody.__file__).parent
    assert (package / "py.typed").exists() and (package / "_native.pyi").exists()
    for name in multibody.__all__:
        assert getattr(multibody, name).__doc__, f"{name} has no docstring"


def cpus() -> int:
    """The CPUs this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def test_two_threads_solve_at_once() -> None:
    """The GIL is released during a solve: two threads are inside the solver at the same time, counted
    by the native module itself, so that timing cannot fake it (in one of up to 10 rounds: load can hide
    it in one). And two threads finish two solves faster than one thread solves them one after the
    other: best of three rounds each, asked for only 10 % less time (an idle 2-core machine gives
    about 50 %, a held GIL none).
    The timing needs two cores for this process; where other sessions' work leaves it less (Linux
    shares the CPUs between sessions, so a busy machine gives any number of threads about one core),
    the CPU time this process got during the rounds shows it, and only the concurrency is asserted."""
    pair = synth("two-view", "--motions", "3", "--points", "600", "--seed", "4", "--give-motions")
    x1, x2, n = np.array(pair["x1"]), np.array(pair["x2"]), pair["motions"]
    expected = multibody.two_view(x1, x2, n).labels

    def solve(out: List[np.ndarray]) -> None:
        out.append(multibody.two_view(x1, x2, n).labels)

    def at_once() -> Tuple[float, float, int]:
        """Two threads solve at once: (wall s, CPU s of the process, most solves inside at a time)."""
        _native.take_peak_solves()
        answers: List[np.ndarray] = []
        threads = [threading.Thread(target=solve, args=(answers,)) for _ in range(2)]
        start, cpu = time.perf_counter(), time.process_time()
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        assert len(answers) == 2 and all(np.array_equal(a, expected) for a in answers)
        return wall, cpu, _native.take_peak_solves()

    serial: List[float] = []
    parallel: List[Tuple[float, float]] = []  # (wall s, CPU s of the process)
    peaks: List[int] = []
    for _ in range(3):
        start = time.perf_counter()
        for _ in range(2):
            solve([])
        serial.append(time.perf_counter() - start)
        wall, cpu, peak = at_once()
        parallel.append((wall, cpu))
        peaks.append(peak)
    # A held GIL never lets two in. A loaded machine can run one thread's whole solve before it
    # schedules the other (seen once, with four other solver processes on the 2 cores): so the
    # concurrency must be seen in one of up to 10 rounds, not in each.
    while 2 not in peaks and len(peaks) < 10:
        peaks.append(at_once()[2])
    assert 2 in peaks, f"the two solves never ran at the same time in {len(peaks)} rounds"
    wall, cpu = min(parallel)
    if cpus() >= 2 and cpu > 1.5 * wall:  # the process had two cores in its best round
        assert wall < 0.9 * min(serial), f"2 threads {parallel} (wall, CPU) s, one after the other {serial} s"
    else:
        print(f"two-thread timing not asserted: {cpus()} CPUs, {cpu / wall:.2f} cores got")
