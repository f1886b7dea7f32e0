"""Fixtures: the real service (the binary in MULTIBODY_BIN, each instance on a free loopback port) and a
scripted fake HTTP server for answers the real one cannot be made to give on cue."""

from __future__ import annotations

import json
import os
import re
import subprocess
import threading
import time
import urllib.request
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any, Callable, Dict, Iterator, List, Optional, Tuple

import pytest

REPO = Path(__file__).resolve().parents[3]
BIN = os.environ.get("MULTIBODY_BIN", str(REPO / "target" / "release" / "multibody"))


def example(name: str) -> Any:
    """A JSON file of the repository's examples/ folder."""
    return json.loads((REPO / "examples" / name).read_text())


def synth(*args: str) -> Any:
    """The JSON that `multibody synth ARGS` prints."""
    return json.loads(subprocess.run([BIN, "synth", *args], check=True, capture_output=True).stdout)


class Service:
    """One `multibody serve` process on a free loopback port; `url` is its base URL."""

    def __init__(self, log: Path, flags: Tuple[str, ...]) -> None:
        env = {k: v for k, v in os.environ.items() if not k.startswith("MULTIBODY_")}
        self.log = log
        with open(log, "wb") as sink:
            self.process = subprocess.Popen(
                [BIN, "serve", "--addr", "127.0.0.1:0", *flags], stderr=sink, env=env
            )
        deadline = time.monotonic() + 30
        while not (match := re.search(r"listening addr=(\S+)", log.read_text())):
            assert self.process.poll() is None, f"multibody serve exited: {log.read_text()}"
            assert time.monotonic() < deadline, f"multibody serve did not start: {log.read_text()}"
            time.sleep(0.02)
        self.url = f"http://{match.group(1)}"

    def metric(self, name: str) -> Optional[float]:
        """The value of the /metrics line that starts with `name` followed by a space."""
        text = urllib.request.urlopen(self.url + "/metrics", timeout=10).read().decode()
        for line in text.splitlines():
            if line.startswith(name + " "):
                return float(line.split()[-1])
        return None

    def stop(self) -> None:
        """SIGTERM; the service must exit 0."""
        self.process.terminate()
        try:
            status = self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            raise
        assert status == 0, f"multibody serve exited {status}: {self.log.read_text()}"


@pytest.fixture(scope="session")
def start_service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Callable[..., Service]]:
    """A function that starts `multibody serve FLAGS...`; every service started is stopped at the end."""
    started: List[Service] = []

    def start(*flags: str) -> Service:
        started.append(Service(tmp_path_factory.mktemp("service") / "log", flags))
        return started[-1]

    yield start
    for service in started:
        service.stop()


@pytest.fixture(scope="session")
def service(start_service: Callable[..., Service]) -> Service:
    """A service with the default flags."""
    return start_service()


class Fake:
    """A scripted HTTP server: each POST gets the next of `answers` (the last one repeats once the
    others are used) and is recorded in `requests` as (path, headers, JSON body)."""

    def __init__(self) -> None:
        self.answers: List[Tuple[int, Dict[str, str], bytes]] = []
        self.requests: List[Tuple[str, Dict[str, str], Any]] = []
        fake = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self) -> None:  # noqa: N802 (the http.server name)
                body = self.rfile.read(int(self.headers["Content-Length"]))
                fake.requests.append((self.path, dict(self.headers), json.loads(body)))
                status, headers, payload = fake.answers[min(len(fake.requests), len(fake.answers)) - 1]
                self.send_response(status)
                for key, value in {"Content-Length": str(len(payload)), **headers}.items():
                    self.send_header(key, value)
                self.end_headers()
                self.wfile.write(payload)

            def log_message(self, *args: Any) -> None:
                pass

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}"
        threading.Thread(target=self.server.serve_forever, args=(0.01,), daemon=True).start()

    def answer(self, status: int, body: Any, headers: Optional[Dict[str, str]] = None) -> None:
        """Script the next answer: `body` as JSON (or bytes as they are), with extra headers."""
        payload = body if isinstance(body, bytes) else json.dumps(body).encode()
        self.answers.append((status, {"Content-Type": "application/json", **(headers or {})}, payload))


@pytest.fixture
def fake() -> Iterator[Fake]:
    """A fresh scripted fake server."""
    server = Fake()
    yield server
    server.server.shutdown()
    server.server.server_close()
