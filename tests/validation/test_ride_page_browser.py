"""ride.html and city.html as a person sees them: rendered by headless Chromium, offline.

Needs the ``chromium`` binary (Debian: ``apt-get install -y chromium``); skipped with that reason
without it. A probe appended to the page reports, in the title ``--dump-dom`` prints, what the
page's own script drew (map items, scatter points, bars, SVG elements) and whether the page
scrolls sideways at a laptop's width; a screenshot must show the comfort colours of the track.
Chromium runs with networking off: a page that needed the network would draw nothing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from escooter_rs.cli.main import main
from escooter_rs.ride.outputs import COLOUR_HEX
from escooter_rs.ride.synthetic import write_simulated_ride
from reference.headless_browser import LAPTOP, needs_chromium, probe_title, run_chromium

pytestmark = needs_chromium("the browser-rendered page check")
#: A laptop's width, tall enough for the whole ride page.
WINDOW = (LAPTOP[0], 1300)
PROBE = """<script>
document.title = ['PROBE', document.body.getAttribute('data-drawn'), \
document.querySelectorAll('svg path, svg rect, svg circle').length,
  document.documentElement.scrollWidth, window.innerWidth].join(';');
</script>"""


@pytest.fixture(scope="module")
def pages(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("pages")
    # Two streets (different headings from one corner), one smooth, one rough.
    for k, (c, heading) in enumerate((("A", 30.0), ("C", 120.0))):
        write_simulated_ride(
            root / "rides" / f"ride{k}", road_class=c, speeds_kmh=(6.0, 8.0), leg_m=80.0, seed=k, heading_deg=heading
        )
    assert main(["-q", "ride", str(root / "rides" / "ride1"), "--out", str(root / "one")]) == 0
    assert main(["-q", "rides", str(root / "rides"), "--out", str(root / "city"), "--jobs", "1"]) == 0
    return {"ride": root / "one" / "ride.html", "city": root / "city" / "city.html"}


@pytest.mark.parametrize("which", ["ride", "city"])
def test_page_draws_its_data_offline_at_laptop_width(pages, which, tmp_path):
    title = probe_title(pages[which], PROBE, tmp_path, window=WINDOW, offline=True)
    _, drawn, n_svg, scroll_w, inner_w = title.split(";")
    n_map, n_scatter, n_bars = (int(x) for x in drawn.split(","))
    assert n_map >= 5 and n_scatter >= 5 and n_bars >= 2, drawn
    assert int(n_svg) >= n_map + n_scatter + n_bars
    assert int(scroll_w) <= int(inner_w), (scroll_w, inner_w)


def test_ride_screenshot_shows_the_track_in_comfort_colours(pages, tmp_path):
    import matplotlib.image as mpimg

    shot = tmp_path / "ride.png"
    res = run_chromium(
        f"--screenshot={shot}", pages["ride"].as_uri(), profile=tmp_path / "p", window=WINDOW, offline=True
    )
    assert res.returncode == 0 and shot.exists(), res.stderr[-2000:]
    img = mpimg.imread(shot)[..., :3]
    assert img.shape[1] == LAPTOP[0]
    # Pixels of the comfort colours the segments have (a class C road at 6-8 km/h: orange and red).
    found = {}
    for name in ("green", "orange", "red"):
        rgb = np.array([int(COLOUR_HEX[name][i : i + 2], 16) / 255 for i in (1, 3, 5)])
        found[name] = int(np.sum(np.all(np.abs(img - rgb) < 0.03, axis=2)))
    assert found["orange"] + found["red"] > 2000, found
    grey = img.mean(axis=2)
    assert float(np.mean(grey > 0.9)) > 0.5, "page not light"
    assert float(np.mean(grey[:200] < 0.3)) > 0.005, "no title text"
