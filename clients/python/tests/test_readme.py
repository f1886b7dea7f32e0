"""The examples of clients/python/README.md run and print what it shows."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from conftest import REPO

README = (REPO / "clients" / "python" / "README.md").read_text()


def run(code: str) -> str:
    """What ``code`` prints, run by this Python from the repository root."""
    done = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True,
                          check=True, timeout=300)
    return done.stdout


def test_the_in_process_example_prints_what_readme_shows(tmp_path: Path) -> None:
    match = re.search(r"## In-process\n\n```python\n(.*?)```\n\nprints[^\n]*\n\n```\n(.*?)```", README, re.S)
    assert match, "the README's in-process example and its output"
    code, shown = match.groups()
    code = code.replace('open("two_view.svg", "w")', f'open({str(tmp_path / "two_view.svg")!r}, "w")')
    assert run(code) == shown
    assert (tmp_path / "two_view.svg").read_text().lstrip().startswith("<svg")


def test_the_multi_frame_example_prints_what_readme_shows() -> None:
    match = re.search(r"```python\n(import json\nimport numpy as np\n.*?)```\n\nprints `([^`]*)`", README, re.S)
    assert match, "the README's multi-frame example and its output"
    code, shown = match.groups()
    assert run(code) == shown + "\n"


def test_the_top_level_readme_shows_the_same_in_process_example_and_output() -> None:
    top = (REPO / "README.md").read_text()
    match = re.search(r"## Python\n.*?```python\n(.*?)```\n\nprints\n\n```\n(.*?)```", top, re.S)
    assert match, "README.md's Python example and its output"
    guide = re.search(r"## In-process\n\n```python\n(.*?)```\n\nprints[^\n]*\n\n```\n(.*?)```", README, re.S)
    assert guide
    assert match.groups() == guide.groups()
