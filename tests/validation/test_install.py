"""What a new user meets: the built wheel in a fresh virtual environment, installed the way the
README says (no Rust toolchain on PATH), every README command run from an empty folder outside
the checkout. Nothing may fail, print a traceback, or write into the environment.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from reference.paths import ROOT

README = ROOT / "README.md"
#: Enough for the slowest README command on a loaded 2-core machine.
COMMAND_TIMEOUT_S = 600


def readme_install_extras() -> str:
    line = re.search(r"pip install [^`\n]*", README.read_text())
    assert line, "the README has no pip install line"
    extras = re.search(r"\[[a-z0-9_,-]+\]", line.group(0))
    return extras.group(0) if extras else ""


def readme_commands() -> list[str]:
    """Every ``escooter ...`` / ``python -m escooter_rs ...`` line of the README's code blocks (continuations
    joined)."""
    out = []
    for block in re.findall(r"```[a-z]*\n(.*?)```", README.read_text(), re.S):
        cmd = ""
        for raw in block.splitlines():
            s = raw.strip()
            if not cmd and not (s.startswith("escooter ") or s.startswith("python -m escooter_rs")):
                continue
            cmd += " " + s.rstrip("\\").strip()
            if not s.endswith("\\"):
                out.append(re.sub(r"\s+#\s.*$", "", cmd).strip())
                cmd = ""
    return out


def test_readme_lists_commands_and_an_install_line() -> None:
    cmds = readme_commands()
    assert len(cmds) >= 10
    assert readme_install_extras() == "[all]"


@pytest.mark.slow
# Longer than the tier's limit: the release build alone may take its full hour, then every command runs.
@pytest.mark.timeout(5400)
def test_the_wheel_installed_as_the_readme_says_runs_every_readme_command(tmp_path: Path) -> None:
    maturin = Path(sys.executable).with_name("maturin")
    if not maturin.exists() or shutil.which("cargo") is None:
        pytest.skip("needs maturin and cargo to build the wheel (the dev environment of scripts/dev.sh)")
    wheels = tmp_path / "wheels"
    build = subprocess.run(
        [str(maturin), "build", "--release", "--locked", "-q", "--out", str(wheels)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=3600,
    )
    assert build.returncode == 0, build.stderr[-2000:]
    wheel = next(wheels.glob("escooter_rs-*.whl"))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    # No Rust toolchain from here on: only the venv and the system's basic tools.
    path = f"{venv / 'bin'}:/usr/local/bin:/usr/bin:/bin"
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH", "CARGO_HOME", "RUSTUP_HOME")}
    env["PATH"] = path
    pip = subprocess.run(
        [str(venv / "bin" / "python"), "-m", "pip", "install", "-q", f"{wheel}{readme_install_extras()}"],
        env=env,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert pip.returncode == 0, pip.stderr[-2000:]
    marker = tmp_path / "installed.mark"
    marker.write_text("")
    time.sleep(0.01)
    user = tmp_path / "user"
    user.mkdir()
    failures = []
    for cmd in readme_commands():
        r = subprocess.run(
            ["bash", "-c", cmd], cwd=user, env=env, capture_output=True, text=True, timeout=COMMAND_TIMEOUT_S
        )
        if r.returncode != 0 or "Traceback (most recent call last)" in r.stdout + r.stderr:
            failures.append(f"{cmd}\n  rc={r.returncode}: {(r.stderr or r.stdout).strip()[-600:]}")
    assert not failures, "README commands that fail for a new user:\n" + "\n".join(failures)
    written = [
        p
        for p in venv.rglob("*")
        if p.is_file()
        and p.stat().st_mtime > marker.stat().st_mtime
        and "__pycache__" not in p.parts
        and p.suffix != ".pyc"
    ]
    assert not written, f"commands wrote into the virtual environment: {written[:5]}"
