"""The README's ```python examples run, in order, in one namespace (as a reader would paste them)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"^```python\n(.*?)^```", README.read_text(), flags=re.S | re.M)


def test_readme_has_examples():
    assert len(BLOCKS) >= 5


def test_readme_examples_run(tmp_path, scenes, monkeypatch):
    (tmp_path / "scenes").symlink_to(scenes)
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__readme__"}
    for i, block in enumerate(BLOCKS):
        try:
            exec(compile(block, f"README.md python block {i}", "exec"), namespace)
        except Exception as e:  # noqa: BLE001
            pytest.fail(f"README python block {i} failed: {type(e).__name__}: {e}\n{block}")
    assert (tmp_path / "teapot.png").exists() and (tmp_path / "copy.toml").exists()
    assert os.path.getsize(tmp_path / "teapot-pillow.png") > 0
