"""report.html as a person sees it: rendered by a real browser (headless Chromium) at a laptop's width.

Needs the ``chromium`` binary (Debian: ``apt-get install -y chromium``); skipped with that reason
without it. The report of a small concealed-effect case (tests/reference/truth_sim.py) is loaded
with a probe script appended; the probe reports, in the page title that ``--dump-dom`` prints,
whether the page scrolls sideways, whether every plot loaded and fits the width, and which
sections are there. A screenshot at 1366 x 900 must show text (not a blank page).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reference.headless_browser import LAPTOP, needs_chromium, probe_title, run_chromium
from reference.truth_sim import make_case

pytestmark = needs_chromium("the browser-rendered report check")
PROBE = """<script>
const imgs = Array.from(document.images);
const fits = imgs.filter(i => i.complete && i.naturalWidth > 0 && \
i.getBoundingClientRect().right <= window.innerWidth + 1).length;
const heads = Array.from(document.querySelectorAll('h2')).map(h => h.textContent).join('|');
document.title = ['PROBE', document.documentElement.scrollWidth, window.innerWidth, imgs.length, fits, \
document.querySelectorAll('table').length, heads].join(';');
</script>"""


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    from escooter_rs.diagnosis import diagnose, write_report

    root = tmp_path_factory.mktemp("browser")
    case = root / "case"
    make_case(case, "tire_liftoff", seed=4242, n_runs=2)
    return write_report(diagnose(case), root / "out")["html"]


def test_report_reads_at_laptop_width(report: Path, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    title = probe_title(report, PROBE, tmp_path)
    _, scroll_w, inner_w, n_img, n_fit, n_tables, heads = title.split(";", 6)
    # No sideways scrolling at a laptop's width: wide tables scroll inside their own box.
    assert int(scroll_w) <= int(inner_w), (scroll_w, inner_w)
    assert int(n_img) >= 2 and int(n_fit) == int(n_img), (n_img, n_fit)
    assert int(n_tables) >= 6
    for section in (
        "What is left",
        "Candidates",
        "Validation on the held-out run",
        "Fitted parameters of the final model",
        "Time base of each run",
        "NRMSE per run and channel",
        "Stages and their times",
    ):
        assert section in heads, (section, heads)


def test_report_screenshot_shows_text(report: Path, tmp_path: Path) -> None:
    import matplotlib.image as mpimg

    shot = tmp_path / "report.png"
    res = run_chromium(f"--screenshot={shot}", report.as_uri(), profile=tmp_path / "profile2")
    assert res.returncode == 0 and shot.exists(), res.stderr[-2000:]
    img = mpimg.imread(shot)
    assert img.shape[1] == LAPTOP[0], img.shape
    grey = img[..., :3].mean(axis=2)
    # The first screen holds the title, the answer and the explanation: dark text on a light page.
    top = grey[: LAPTOP[1] // 3]
    assert float(np.mean(top > 0.9)) > 0.6, "page not light"
    assert float(np.mean(top < 0.3)) > 0.01, "no text in the first third of the screen"
