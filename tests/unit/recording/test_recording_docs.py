"""docs/recordings.md: its Python examples run and its figures exist."""

from __future__ import annotations

import re

from reference.paths import ROOT


def test_recordings_doc_python_examples_run() -> None:
    text = (ROOT / "docs" / "recordings.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "docs/recordings.md", "exec"), {})


def test_recordings_doc_figures_exist() -> None:
    text = (ROOT / "docs" / "recordings.md").read_text()
    names = re.findall(r"\(img/([a-zA-Z_]+\.png)\)", text)
    assert names
    for name in names:
        assert (ROOT / "docs" / "img" / name).is_file(), name
