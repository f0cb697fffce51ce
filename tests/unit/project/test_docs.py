"""The README's Quick start and Python examples stay true."""

from __future__ import annotations

import re

from reference.paths import ROOT


def _blocks(text: str, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S)


def test_quick_start_holds_exactly_two_commands() -> None:
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Quick start", 1)[1]
    first = _blocks(section, "bash")[0]
    commands = [line for line in first.splitlines() if line.strip() and not line.strip().startswith("#")]
    assert commands == ["bash scripts/dev.sh main", "bash scripts/dev.sh test"]
    assert "bash scripts/dev.sh test" in (ROOT / ".ci" / "run").read_text()


def test_readme_python_examples_run() -> None:
    readme = (ROOT / "README.md").read_text()
    for block in _blocks(readme, "python"):
        exec(compile(block, "README.md", "exec"), {})
