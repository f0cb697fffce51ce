"""The wheel builds, installs into a fresh virtual environment and works
from outside the source tree (nothing leaks in from the checkout)."""

from __future__ import annotations

import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from reference.paths import ROOT


@pytest.mark.slow
def test_release_wheel_installs_and_imports_in_a_fresh_venv(tmp_path: Path) -> None:
    maturin = Path(sys.executable).with_name("maturin")
    dist = tmp_path / "dist"
    subprocess.run(
        [str(maturin), "build", "--release", "--locked", "-q", "-o", str(dist)], cwd=ROOT, check=True, timeout=1800
    )
    wheels = list(dist.glob("escooter_rs-*.whl"))
    assert len(wheels) == 1, wheels
    env_dir = tmp_path / "fresh"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    subprocess.run(
        [str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check", str(wheels[0])], check=True, timeout=900
    )
    code = (
        "import escooter_rs as es, pathlib;"
        "assert 'site-packages' in pathlib.Path(es.__file__).as_posix(), es.__file__;"
        "assert es._core.build_profile == 'release';"
        "r = es.simulate(es.preset('cano2024'), es.obstacle('A'), speed_kmh=19, duration_s=1.0);"
        "print(float(abs(r['deck_az']).max()))"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    out = subprocess.run(
        [str(py), "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True, env=env, timeout=300
    )
    assert float(out.stdout.strip()) > 1.0
    stubs = list((env_dir / "lib").glob("python3*/site-packages/escooter_rs/_core.pyi"))
    typed = list((env_dir / "lib").glob("python3*/site-packages/escooter_rs/py.typed"))
    assert stubs and typed
    cli = subprocess.run(
        [
            str(env_dir / "bin" / "escooter"),
            "simulate",
            "--speed-kmh",
            "19",
            "--road",
            "obstacle:A",
            "--duration-s",
            "1",
            "--json",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert cli.returncode == 0, cli.stderr
