"""Headless Chromium for the tests that check how a written page renders in a browser.

The page is opened with a probe script appended to its body; the probe writes what it measured
into the document title, which ``--dump-dom`` prints. Where Chromium is not installed the tests
are skipped (:func:`needs_chromium`).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser", "google-chrome") if shutil.which(n)), None)
#: A laptop's window, px (width, height).
LAPTOP = (1366, 900)


def needs_chromium(what: str) -> pytest.MarkDecorator:
    """Skip where Chromium is not installed, saying ``what`` needs it."""
    return pytest.mark.skipif(
        CHROMIUM is None, reason=f"chromium not installed (Debian: apt-get install -y chromium): {what} needs it"
    )


def run_chromium(
    *args: str, profile: Path, window: tuple[int, int] = LAPTOP, offline: bool = False
) -> subprocess.CompletedProcess:
    """Headless Chromium with its own profile folder, at ``window``; ``offline``: no network but loopback."""
    assert CHROMIUM is not None, "run_chromium needs the needs_chromium mark on its test"
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        f"--user-data-dir={profile}",
        f"--window-size={window[0]},{window[1]}",
    ]
    if offline:
        flags += ["--proxy-server=127.0.0.1:9", "--proxy-bypass-list=<-loopback>"]
    return subprocess.run([CHROMIUM, *flags, *args], capture_output=True, text=True, timeout=120)


def probe_title(page: Path, probe: str, tmp: Path, *, window: tuple[int, int] = LAPTOP, offline: bool = False) -> str:
    """The title the ``probe`` script (a ``<script>`` setting ``document.title`` to ``PROBE;...``) leaves on
    ``page`` once Chromium has rendered it."""
    probed = tmp / "probe.html"
    probed.write_text(page.read_text().replace("</body>", probe + "</body>"))
    res = run_chromium("--dump-dom", probed.as_uri(), profile=tmp / "probe_profile", window=window, offline=offline)
    assert res.returncode == 0, res.stderr[-2000:]
    title = res.stdout.split("<title>", 1)[1].split("</title>", 1)[0]
    assert title.startswith("PROBE;"), title
    return title
