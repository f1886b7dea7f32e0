"""Each error class from the real service, the mapping of the other answers, and the 503 retry."""

from __future__ import annotations

import threading
import time
from typing import Callable, Dict, List

import numpy as np
import pytest

import multibody
from conftest import Fake, Service, example, synth

TWO_VIEW = example("two_view.json")
X1, X2 = np.array(TWO_VIEW["x1"]), np.array(TWO_VIEW["x2"])
TRUTH = example("two_view.truth.json")["labels"]


def test_invalid_input_names_the_field(service: Service) -> None:
    with pytest.raises(multibody.InvalidInputError) as caught:
        multibody.Client(service.url).two_view(X1[:3], X2[:2])
    error = caught.value
    assert (error.status, error.code, error.path) == (422, "invalid_input", "x2")
    assert error.message == "x1 has 3 points but x2 has 2"
    assert error.request_id and isinstance(error, multibody.MultibodyError)
    assert "invalid_input" in str(error) and "x2" in str(error)


def test_too_few_points_is_invalid_input(service: Service) -> None:
    with pytest.raises(multibody.InvalidInputError) as caught:
        multibody.Client(service.url).two_view(X1[:12], X2[:12], motions=2)
    assert (caught.value.status, caught.value.code) == (422, "too_few_points")


def test_unknown_option_is_invalid_input(service: Service) -> None:
    with pytest.raises(multibody.InvalidInputError) as caught:
        multibody.Client(service.url).two_view(X1, X2, no_such_option=1)
    assert (caught.value.status, caught.value.code) == (422, "invalid_input")
    assert "no_such_option" in caught.value.message


def test_unauthorized_without_the_token(start_service: Callable[..., Service]) -> None:
    service = start_service("--api-token", "s3cret")
    for token in (None, "wrong"):
        with pytest.raises(multibody.UnauthorizedError) as caught:
            multibody.Client(service.url, token=token).two_view(X1, X2, 2)
        assert (caught.value.status, caught.value.code) == (401, "unauthorized")
    result = multibody.Client(service.url, token="s3cret").two_view(X1, X2, 2)
    np.testing.assert_array_equal(result.labels, TRUTH)


def test_deadline_exceeded(start_service: Callable[..., Service]) -> None:
    service = start_service("--deadline-ms", "1")
    big = synth("two-view", "--motions", "3", "--points", "1000", "--seed", "2", "--give-motions")
    with pytest.raises(multibody.DeadlineExceededError) as caught:
        multibody.Client(service.url).two_view(big["x1"], big["x2"], big["motions"])
    assert (caught.value.status, caught.value.code) == (504, "deadline_exceeded")
    assert service.metric(
        'multibody_http_requests_total{method="POST",route="/v1/two-view",status="504"}') == 1


def test_overloaded_is_retried_after_retry_after(start_service: Callable[..., Service]) -> None:
    """One worker, no queue: while a slow solve runs, a client without retries gets 503 at once, and a
    client with retries waits the server's Retry-After (1 s) and gets its answer."""
    service = start_service("--workers", "1", "--queue", "0")
    slow = synth("two-view", "--motions", "5", "--points", "8000", "--seed", "2", "--give-motions")
    done: List[multibody.TwoViewResult] = []
    worker = threading.Thread(
        target=lambda: done.append(multibody.Client(service.url, retries=0).two_view(
            slow["x1"], slow["x2"], slow["motions"])))
    worker.start()
    try:
        deadline = time.monotonic() + 30
        while service.metric("multibody_solves_in_flight") != 1:
            assert time.monotonic() < deadline, "the slow solve never started"
            time.sleep(0.01)
        with pytest.raises(multibody.OverloadedError) as caught:
            multibody.Client(service.url, retries=0).two_view(X1, X2, 2)
        assert (caught.value.status, caught.value.code, caught.value.retry_after) == (503, "overloaded", 1.0)
        start = time.monotonic()
        result = multibody.Client(service.url, retries=10).two_view(X1, X2, 2)
        waited = time.monotonic() - start
    finally:
        worker.join()
    np.testing.assert_array_equal(result.labels, TRUTH)
    assert waited >= 1.0
    assert len(done) == 1 and done[0].motions == 5
    answered_503 = service.metric(
        'multibody_http_requests_total{method="POST",route="/v1/two-view",status="503"}')
    assert answered_503 is not None and answered_503 >= 2


OVERLOADED = {"error": {"code": "overloaded", "message": "the solve queue is full"}}


def test_retry_honours_retry_after(fake: Fake) -> None:
    """One 503 with Retry-After: 1, then the answer: the client waits at least that second and sends
    the same request exactly twice (the work is bounded by the count, not by a clock)."""
    fake.answer(503, OVERLOADED, {"Retry-After": "1"})
    fake.answer(200, example("two_view.response.json"))
    start = time.monotonic()
    result = multibody.Client(fake.url, retries=3).two_view(X1, X2, 2)
    assert time.monotonic() - start >= 1.0
    assert len(fake.requests) == 2 and fake.requests[0][2] == fake.requests[1][2]
    np.testing.assert_array_equal(result.labels, TRUTH)


def test_retries_are_bounded(fake: Fake) -> None:
    fake.answer(503, OVERLOADED, {"Retry-After": "0"})
    with pytest.raises(multibody.OverloadedError) as caught:
        multibody.Client(fake.url, retries=2).two_view(X1, X2)
    assert len(fake.requests) == 3
    assert (caught.value.code, caught.value.retry_after) == ("overloaded", 0.0)


@pytest.mark.parametrize(
    "status, body, cls",
    [
        (400, {"error": {"code": "malformed_json", "message": "m"}}, multibody.InvalidInputError),
        (413, {"error": {"code": "payload_too_large", "message": "m"}}, multibody.InvalidInputError),
        (422, {"error": {"code": "degenerate_input", "message": "m", "path": "x1"}}, multibody.InvalidInputError),
        (504, {"error": {"code": "deadline_exceeded", "message": "m"}}, multibody.DeadlineExceededError),
        (503, {"error": {"code": "deadline_exceeded", "message": "m"}}, multibody.DeadlineExceededError),
        (500, {"error": {"code": "internal", "message": "m"}}, multibody.MultibodyError),
        (502, b"<html>bad gateway</html>", multibody.MultibodyError),
    ],
)
def test_answers_map_to_classes_and_are_not_retried(
    fake: Fake, status: int, body: object, cls: type
) -> None:
    fake.answer(status, body, {"Retry-After": "0"})
    with pytest.raises(multibody.MultibodyError) as caught:
        multibody.Client(fake.url, retries=3).two_view(X1, X2)
    error = caught.value
    assert type(error) is cls and error.status == status and len(fake.requests) == 1
    if isinstance(body, dict):
        expected: Dict[str, object] = body["error"]
        assert (error.code, error.message, error.path) == (expected["code"], "m", expected.get("path"))
    else:
        assert error.code is None and "bad gateway" in error.message
