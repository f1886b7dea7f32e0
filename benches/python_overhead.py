"""The Python package's overhead over the Rust solve, in-process and over HTTP.

Solves examples/two_view.json (or --request) --runs times each way and compares each call's wall time,
seen from Python, with the solve time the library reports in the same answer (``timings_ms.total``):
in-process (``multibody.two_view``, the native module) and through ``multibody.Client`` against a
``multibody serve`` started here on a loopback port. The overhead of a call is its wall time less its
solve time: converting the arrays, building and reading the JSON, and for HTTP the round trip.

    pip install ./clients/python
    python benches/python_overhead.py --bin target/release/multibody

Prints medians over the runs (after --warmup calls each way); the in-process overhead should be at most
10 % of the solve time (issue 34).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Tuple

import numpy as np

import multibody

REPO = Path(__file__).resolve().parents[1]


def measure(call: Callable[[], multibody.TwoViewResult], runs: int, warmup: int) -> Tuple[List[float], List[float]]:
    """Wall times and reported solve times (ms) of ``runs`` calls, after ``warmup`` unmeasured ones."""
    for _ in range(warmup):
        call()
    walls, solves = [], []
    for _ in range(runs):
        start = time.perf_counter()
        result = call()
        walls.append((time.perf_counter() - start) * 1e3)
        solves.append(float(result.timings_ms["total"]))
    return walls, solves


def summary(name: str, walls: List[float], solves: List[float]) -> str:
    """One table row: medians of the wall time, the solve time and the overhead (wall - solve)."""
    overhead = [w - s for w, s in zip(walls, solves)]
    wall, solve, extra = (statistics.median(v) for v in (walls, solves, overhead))
    return f"| {name} | {wall:.2f} | {solve:.2f} | {extra:.3f} | {100 * extra / solve:.1f} % |"


def serve(binary: str) -> Tuple[subprocess.Popen, str, Any]:
    """A `multibody serve` on a free loopback port: the process, its URL and its log file."""
    log = tempfile.NamedTemporaryFile(prefix="multibody-serve-", suffix=".log")
    env = {k: v for k, v in os.environ.items() if not k.startswith("MULTIBODY_")}
    process = subprocess.Popen([binary, "serve", "--addr", "127.0.0.1:0"], stderr=log, env=env)
    deadline = time.monotonic() + 30
    while not (match := re.search(r"listening addr=(\S+)", Path(log.name).read_text())):
        if process.poll() is not None or time.monotonic() > deadline:
            raise SystemExit(f"multibody serve did not start: {Path(log.name).read_text()}")
        time.sleep(0.02)
    return process, f"http://{match.group(1)}", log


def main() -> None:
    """Measure both ways and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--request", type=Path, default=REPO / "examples" / "two_view.json")
    parser.add_argument("--bin", default=str(REPO / "target" / "release" / "multibody"),
                        help="the multibody binary, for the HTTP service")
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--warmup", type=int, default=5)
    args = parser.parse_args()
    request: Dict[str, Any] = json.loads(args.request.read_text())
    x1, x2 = np.array(request.pop("x1")), np.array(request.pop("x2"))
    motions = request.pop("motions", None)
    options = request.pop("options", {})

    def local() -> multibody.TwoViewResult:
        return multibody.two_view(x1, x2, motions, **request, **options)

    rows = [summary("in-process `multibody.two_view`", *measure(local, args.runs, args.warmup))]
    process, url, log = serve(args.bin)
    try:
        client = multibody.Client(url)

        def remote() -> multibody.TwoViewResult:
            return client.two_view(x1, x2, motions, **request, **options)

        rows.append(summary("HTTP `multibody.Client.two_view`", *measure(remote, args.runs, args.warmup)))
    finally:
        process.terminate()
        process.wait(timeout=30)
        log.close()
    print(f"{args.request.name}: {len(x1)} correspondences, {args.runs} runs each (medians, ms)\n")
    print("| way | wall | solve (`timings_ms.total`) | overhead | overhead / solve |")
    print("| --- | --- | --- | --- | --- |")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
