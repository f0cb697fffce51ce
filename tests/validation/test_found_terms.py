"""Physics outside the library, end to end: a case whose answer is a term of the dictionary.

* A parameter-only truth case (tests/reference/truth_sim.py) whose deck sensor sits ``DX_M`` forward of
  where its baseline says: the recording of a sensor at x + dx reads z'' + (x + dx) theta'', i.e. the
  recorded deck channel plus dx times the recorded pitch acceleration (the hubs' difference over the
  wheelbase: the truth's wheels are fixed to its frame). The oracles are that offset and, for the fit,
  the same recordings with the sensor in place.
* Its report.html rendered by headless Chromium: the found term's section, its plots, a headline that
  names it.
* A front wheel out of round whose angle at each run's start is its own (truth_sim ``front_runout1``,
  a fresh seed): found at the front wheel with the truth's amplitude.
* The shared examples ex10 and ex11 against their accepted answers (examples/answers.json).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from reference.headless_browser import needs_chromium, probe_title
from reference.paths import SHARED
from reference.truth_sim import make_case

pytestmark = pytest.mark.slow
DX_M = 0.18


@pytest.fixture(scope="module")
def misplaced(tmp_path_factory) -> tuple[dict, Path]:
    from escooter_rs.diagnosis import diagnose, write_report

    root = tmp_path_factory.mktemp("found")
    case = root / "case"
    make_case(case, "none", seed=8123, n_runs=3)
    spec = json.loads((case / "case.json").read_text())
    base = spec["baseline"]
    wheelbase = base["front_wheel"]["x_m"] - base["rear_wheel"]["x_m"]
    # The oracle for the fit: the same recordings with the sensor where the baseline says, diagnosed alike.
    in_place = diagnose(case).to_json()["fit"]["validation"]["final_nrmse"]
    for f in sorted(case.glob("run?.csv")):
        d = pd.read_csv(f)
        d["deck_az"] = d["deck_az"] + DX_M * (d["front_hub_az"] - d["rear_hub_az"]) / wheelbase
        d.to_csv(f, index=False, float_format="%.6g")
    diag = diagnose(case)
    paths = write_report(diag, root / "out")
    return dict(json.loads(paths["json"].read_text()), sensor_in_place_held_out_nrmse=in_place), paths["html"]


def test_misplaced_sensor_is_found_at_its_sensor(misplaced) -> None:
    j, _ = misplaced
    assert j["effects"] == ["unexplained"], (j["effects"], j["explanation"])
    hits = [
        f
        for f in j["found"]
        if f["where"] == "sensor:deck_az" and f["depends_on"] in ("pitch_acceleration", "fore_aft_acceleration")
    ]
    assert hits, j["found"]
    f = hits[0]
    assert f["name"] == "misplaced_sensor"
    assert f["parameters"]["offset_m"] == pytest.approx(DX_M, rel=0.15)
    # With the term the held-out run is fitted as well as the same recordings with the sensor in place: the
    # misplacement is all explained (what is left is the case's own, not the sensor's).
    without, with_ = f["fit"]["held_out_nrmse"]
    assert with_ < without
    assert with_ <= 1.1 * j["sensor_in_place_held_out_nrmse"], (with_, j["sensor_in_place_held_out_nrmse"])
    assert set(f) >= {"where", "depends_on", "law", "parameters", "sigma", "fit", "name"}


@needs_chromium("the browser-rendered report check")
def test_found_term_report_renders(misplaced, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    _, html_path = misplaced
    script = """<script>
const imgs = Array.from(document.images);
const ok = imgs.filter(i => i.complete && i.naturalWidth > 0 && \
i.getBoundingClientRect().right <= window.innerWidth + 1).length;
const heads = Array.from(document.querySelectorAll('h2')).map(h => h.textContent).join('|');
document.title = ['PROBE', document.documentElement.scrollWidth, window.innerWidth, imgs.length, ok, \
document.querySelector('.answer').textContent, heads].join(';');
</script>"""
    title = probe_title(html_path, script, tmp_path)
    _, scroll_w, inner_w, n_img, n_ok, answer, heads = title.split(";", 6)
    assert int(scroll_w) <= int(inner_w)
    assert (
        int(n_img) == int(n_ok) and int(n_img) >= 8
    )  # per run time and spectrum, the term's law, the fit with and without
    assert "misplaced_sensor" in answer and "sensor:deck_az" in answer, answer
    assert "Found outside the library (1): misplaced_sensor at sensor:deck_az" in heads, heads


EXAMPLES = SHARED / "recordings" / "examples"


@pytest.mark.parametrize("name", ["ex10", "ex11"])
def test_shared_outside_physics_examples(name: str, tmp_path: Path) -> None:
    if not (EXAMPLES / name).is_dir():
        pytest.skip(f"shared example {name} not present ({EXAMPLES})")
    from escooter_rs.diagnosis import diagnose

    answer = json.loads((EXAMPLES / "answers.json").read_text())[name]
    j = diagnose(EXAMPLES / name).to_json()
    assert j["effects"] == answer["effects"], (j["effects"], j["explanation"])
    ok = [
        f
        for f in j["found"]
        if f["where"] in answer["found"]["where"] and f["depends_on"] in answer["found"]["depends_on"]
    ]
    assert ok, (j["found"], answer["found"])
    assert all(np.isfinite(v) for f in ok for v in f["fit"]["held_out_nrmse"])


def test_a_runout_whose_wheel_angle_differs_per_run_is_found(tmp_path: Path) -> None:
    """The wheel's angle at each run's start is drawn per run: one phase for all runs cannot fit it, a per-run angle
    can."""
    from escooter_rs.diagnosis import diagnose

    case = tmp_path / "case"
    make_case(case, "front_runout1", seed=41_771, n_runs=3)
    truth = json.loads((case / "truth.json").read_text())["effect_params"]["front_runout1"]
    j = diagnose(case).to_json()
    assert j["effects"] == ["unexplained"], (j["effects"], j["explanation"])
    hits = [
        f for f in j["found"] if f["where"] in ("front_wheel", "front_tyre") and f["depends_on"] == "wheel_rotation"
    ]
    assert hits, j["found"]
    assert hits[0]["parameters"]["runout1_m"] == pytest.approx(truth["amplitude_m"], rel=0.2)
    assert set(hits[0]["wheel_angle_per_run_rad"]) == {"run1", "run2", "run3"}
    without, with_ = hits[0]["fit"]["held_out_nrmse"]
    assert with_ < 0.7 * without


#: Outside-physics classes of the concealed suite (truth_sim.FOUND) on seeds of their own, each with how its
#: truth's parameter reads in the found term: (class, seed, found parameter, truth parameter, scale to SI).
#: Each is one mechanism the search had missed: a vibration on every metre read as noise (the twice-per-
#: revolution runout), a sensor term whose gain over every channel stays under the rule (the deck sensor),
#: a drift whose response the recalibrated stiffness already shares (the softening tyre), and a runout so
#: large a part of the signal that the recalibrated model, which lacks it, held a run's speed at its bound,
#: where neither the candidate's fit nor its validation brought it back (front_runout1 of the seed-3700
#: held-out run, seen since; seed base 3900 showed the same on a fit run).
OUTSIDE_CASES = [
    ("rear_runout2", 61_203, "runout2_m", "amplitude_m"),
    ("front_runout1", 41_700, "runout1_m", "amplitude_m"),
    ("deck_sensor_offset", 61_417, "offset_m", "dx_m"),
    ("rear_tire_softening", 61_529, "stiffness_drift_per_s", "rate_per_s"),
]


@pytest.mark.parametrize("effect,seed,found_param,truth_param", OUTSIDE_CASES)
def test_outside_physics_classes_are_found(
    effect: str, seed: int, found_param: str, truth_param: str, tmp_path
) -> None:
    from escooter_rs.diagnosis import diagnose
    from reference.truth_sim import found_of

    case = tmp_path / "case"
    make_case(case, effect, seed=seed, n_runs=3)
    truth = json.loads((case / "truth.json").read_text())["effect_params"][effect][truth_param]
    j = diagnose(case).to_json()
    assert j["effects"] == ["unexplained"], (j["effects"], j["explanation"])
    accepted = found_of(effect)
    hits = [f for f in j["found"] if f["where"] in accepted["where"] and f["depends_on"] in accepted["depends_on"]]
    assert hits, j["found"]
    assert hits[0]["parameters"][found_param] == pytest.approx(truth, rel=0.25), (hits[0]["parameters"], truth)
    without, with_ = hits[0]["fit"]["held_out_nrmse"]
    assert with_ < 0.9 * without
