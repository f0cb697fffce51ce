"""The answer's words: the per-channel excess that opens the dictionary, and a headline that never names
less than the page shows is missing."""

from __future__ import annotations

import math
from types import SimpleNamespace

from escooter_rs.diagnosis.report import headline
from escooter_rs.diagnosis.time_method import channel_excess

RUNS = [SimpleNamespace(id="run1"), SimpleNamespace(id="run2")]


def test_channel_excess_removes_both_floors() -> None:
    """sqrt(NRMSE^2 - noise^2 - numerics^2) per run, RMS over runs: a 3-4-5 triangle gives exactly the remainder."""
    nrmse = {"run1": {"deck_az": 0.13, "front_hub_az": 0.05}, "run2": {"deck_az": 0.13, "front_hub_az": 0.01}}
    noise = {"run1": {"deck_az": 0.03, "front_hub_az": 0.05}, "run2": {"deck_az": 0.03, "front_hub_az": 0.02}}
    numerics = {"run1": {"deck_az": 0.04}, "run2": {"deck_az": 0.04}}
    ex = channel_excess(nrmse, noise, numerics, RUNS)
    assert math.isclose(ex["deck_az"], math.sqrt(0.13**2 - 0.03**2 - 0.04**2))
    assert ex["front_hub_az"] == 0.0


def _d(effects, found=(), library=()):
    return SimpleNamespace(effects=list(effects), found=list(found), library_in_model=list(library))


def test_headline_names_every_found_term_and_the_library_effect_beside_them() -> None:
    found = [
        {"name": "dry_friction", "family": "tire_dry_friction", "where": "front_tyre", "depends_on": "deflection_rate"}
    ]
    text = headline(_d(["unexplained"], found, ["hand_arm_coupling"]), "numerics")
    assert "dry_friction at front_tyre" in text and "hand_arm_coupling" in text and "unexplained" in text


def test_headline_says_more_is_missing_when_the_residual_is_above_the_floors() -> None:
    assert "more" in headline(_d(["frame_flex"]), "above")
    assert headline(_d(["frame_flex"]), "numerics") == "frame_flex"
    assert "recalibration" in headline(_d([]), "noise")


def test_one_channel_well_above_its_floors_opens_the_dictionary() -> None:
    from escooter_rs.diagnosis.rules import DEFAULT_RULES
    from escooter_rs.diagnosis.time_method import _channel_well_above

    noise = {r.id: {"deck_az": 0.005, "handlebar_az": 0.005} for r in RUNS}
    numerics = {r.id: {"deck_az": 0.01, "handlebar_az": 0.01} for r in RUNS}
    quiet = {r.id: {"deck_az": 0.02, "handlebar_az": 0.02} for r in RUNS}
    assert not _channel_well_above(quiet, noise, numerics, RUNS, DEFAULT_RULES)
    one = {r.id: {"deck_az": 0.02, "handlebar_az": 0.09} for r in RUNS}
    assert _channel_well_above(one, noise, numerics, RUNS, DEFAULT_RULES)
