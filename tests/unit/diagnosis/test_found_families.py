"""The dictionary of term families: each measurement reading against its analytic law, the runout's
(sine, cosine) parts against amplitude and phase, the screens on residuals of known make-up, the
found entries against FORMAT.md's keys, and a family added as data."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from escooter_rs.diagnosis.align import Alignment, Variant, simulate_many
from escooter_rs.diagnosis.case import Case, Run
from escooter_rs.diagnosis.families import (
    BY_FAMILY,
    FAMILIES,
    READINGS,
    Family,
    FamilyParam,
    Reading,
    pitch_acceleration,
)
from escooter_rs.diagnosis.found import (
    found_entries,
    geometry,
    model_values,
    screen,
    term_curve,
    terms,
    wheel_positions_m,
)
from escooter_rs.diagnosis.params import baseline_params
from escooter_rs.model import ScooterModel
from escooter_rs.road import Profile

X_FRONT, X_REAR = 0.399, -0.391
#: FORMAT.md, "Physics outside the library": the values `where` and `depends_on` may take.
FORMAT_WHERE = {
    "front_tyre",
    "rear_tyre",
    "front_wheel",
    "rear_wheel",
    "frame",
    "stem",
    "rider",
    "hands",
    "all_sensors",
}
FORMAT_DEPENDS = {
    "wheel_rotation",
    "deflection",
    "deflection_rate",
    "pitch_acceleration",
    "fore_aft_acceleration",
    "vertical_acceleration",
    "time",
    "other",
}


def _rigid_frame(n: int = 400, fs: float = 500.0):
    """Vertical and pitch accelerations of a rigid frame, and the hub channels they give (a point at x reads z'' + x
    theta'')."""
    t = np.arange(n) / fs
    zdd = 3.0 * np.sin(2 * np.pi * 7.0 * t)
    thdd = 20.0 * np.sin(2 * np.pi * 11.0 * t + 0.4)
    sim = {
        "front_hub_az": zdd + X_FRONT * thdd,
        "rear_hub_az": zdd + X_REAR * thdd,
        "deck_az": zdd,
        "handlebar_az": zdd + 0.45 * thdd,
    }
    return t, zdd, thdd, sim


def _case(channels: dict[str, np.ndarray], fs: float = 500.0, radius_m: float | None = 0.127) -> Case:
    model = ScooterModel.from_dict(
        {
            "frame": {"mass_kg": 6.7, "cog_x_m": 0.08, "cog_z_m": 0.18, "iyy_cog_kgm2": 1.07},
            "front_wheel": {"x_m": X_FRONT, "z_m": 0.06, "mass_kg": 3.5},
            "rear_wheel": {"x_m": X_REAR, "z_m": -0.06, "mass_kg": 1.0},
            "tire_front": {"law": "linear", "c_ns_per_m": 100.0, "contact": "unilateral", "k_n_per_m": 1.1e5},
            "tire_rear": {"law": "linear", "c_ns_per_m": 110.0, "contact": "unilateral", "k_n_per_m": 1.27e5},
            "rider": {"model": "rigid", "mass_kg": 74.0, "cog_x_m": 0.0, "cog_z_m": 0.72, "iyy_cog_kgm2": 13.6},
            "handlebar": {"x_m": 0.45, "z_m": 1.0},
        }
    )
    road = Profile(np.array([0.0, 100.0]), np.array([0.0, 0.0]))
    run = Run("run1", Path("run1.csv"), road, 18.0, fs, 5.0, channels)
    baseline = {
        "front_wheel": {"radius_m": radius_m},
        "rear_wheel": {"radius_m": 0.1},
        "sensors": {"handlebar_az": {"x_m": 0.45, "z_m": 1.0}},
    }
    return Case("synthetic", Path("."), baseline, model, [run])


def test_pitch_acceleration_is_the_rigid_frames() -> None:
    _, _, thdd, sim = _rigid_frame()
    assert np.allclose(pitch_acceleration(sim, X_FRONT, X_REAR), thdd, atol=1e-12)


def test_offset_reading_is_a_sensor_moved_fore_and_aft() -> None:
    """A deck sensor moved to x = dx reads z'' + dx theta'': the baseline's reading plus the family's term."""
    _, zdd, thdd, sim = _rigid_frame()
    dx = 0.23
    moved = zdd + dx * thdd
    extra = READINGS["pitch_offset"](sim, "deck_az", dx, (X_FRONT, X_REAR, 0.0))
    assert np.allclose(sim["deck_az"] + extra, moved, atol=1e-12)


def test_tilt_reading_is_the_fore_aft_acceleration_part() -> None:
    """A sensor tilted by alpha at height h reads sin(alpha) a_x on top, a_x = -h theta'' for a frame point at constant
    speed."""
    _, _, thdd, sim = _rigid_frame()
    alpha, h = math.radians(12.0), 1.0
    extra = READINGS["tilt"](sim, "handlebar_az", alpha, (X_FRONT, X_REAR, h))
    assert np.allclose(extra, math.sin(alpha) * (-h * thdd), atol=1e-12)


def test_gain_reading_scales_the_channel() -> None:
    _, _, _, sim = _rigid_frame()
    assert np.allclose(
        sim["deck_az"] + READINGS["gain"](sim, "deck_az", -0.07, (X_FRONT, X_REAR, 0.0)), 0.93 * sim["deck_az"]
    )


def test_measurement_terms_act_on_the_simulated_channel_only() -> None:
    """A Variant's readings change its channel as the reading says and leave the others (and the core's cache) alone."""
    t, _, _, _ = _rigid_frame()
    case = _case({c: np.zeros(1500) for c in ("front_hub_az", "rear_hub_az", "deck_az", "handlebar_az")})
    run = case.runs[0]
    run = Run(
        run.id,
        run.data_path,
        Profile(np.arange(0.0, 60.0, 0.002), 0.004 * np.sin(np.arange(0.0, 60.0, 0.002))),
        18.0,
        500.0,
        5.0,
        run.channels,
    )
    al = Alignment(5.0, 0.0)
    plain, read = simulate_many(
        [
            (Variant(case.model), run, al),
            (Variant(case.model, readings=(("deck_az", "pitch_offset", 0.2, (X_FRONT, X_REAR, 0.0)),)), run, al),
        ]
    )
    th = pitch_acceleration(plain, X_FRONT, X_REAR)
    assert np.allclose(read["deck_az"], plain["deck_az"] + 0.2 * th)
    for c in ("front_hub_az", "rear_hub_az", "handlebar_az"):
        assert np.array_equal(read[c], plain[c])
    assert np.abs(th).max() > 0.0


@pytest.mark.parametrize(("a1", "phi1", "a2", "phi2"), [(4e-4, 1.9, 0.0, 0.0), (1e-3, -2.5, 3e-4, 0.7)])
def test_runout_parts_give_amplitude_and_phase(a1: float, phi1: float, a2: float, phi2: float) -> None:
    """The fitted (sine, cosine) parts set the core's amplitude and phase keys so that both laws agree at every
    angle."""
    fam = BY_FAMILY["wheel_runout"]
    p = {
        "runout1_sin_m": a1 * math.cos(phi1),
        "runout1_cos_m": a1 * math.sin(phi1),
        "runout2_sin_m": a2 * math.cos(phi2),
        "runout2_cos_m": a2 * math.sin(phi2),
    }
    v = model_values(fam, "front_tyre", p)
    th = np.linspace(0, 2 * np.pi, 50)
    want = a1 * np.sin(th + phi1) + a2 * np.sin(2 * th + phi2)
    got = v["tire_front.runout1_m"] * np.sin(th + v["tire_front.runout1_phase_rad"]) + v[
        "tire_front.runout2_m"
    ] * np.sin(2 * th + v["tire_front.runout2_phase_rad"])
    assert np.allclose(got, want, atol=1e-15)
    x, y, _, _ = term_curve(
        fam, {"runout1_m": a1, "runout1_phase_rad": phi1, "runout2_m": a2, "runout2_phase_rad": phi2}
    )
    assert np.allclose(y, 1e3 * (a1 * np.sin(np.radians(x) + phi1) + a2 * np.sin(2 * np.radians(x) + phi2)))


def test_friction_sets_its_regularising_speed() -> None:
    v = model_values(BY_FAMILY["tire_dry_friction"], "rear_tyre", {"friction_n": 30.0})
    assert v == {"tire_rear.friction_n": 30.0, "tire_rear.friction_v0_mps": 0.01}


def test_regression_screen_finds_a_misplaced_sensor() -> None:
    """A recording whose deck sensor sits 0.15 m forward: the screen explains (nearly) all of the residual and starts at
    0.15 m."""
    _, zdd, thdd, sim = _rigid_frame(n=1500)
    rec = dict(sim, deck_az=zdd + 0.15 * thdd + 0.01 * np.random.default_rng(1).standard_normal(1500))
    case = _case(rec)
    t = next(t for t in terms(case) if t.name == "sensor_pitch_offset@sensor:deck_az")
    share, start = screen(t, case, case.runs, {"run1": sim}, {}, {"run1": Alignment(5.0, 0.0)}, ([], {}))
    assert share > 0.95
    assert start[t.effect.params[0].name] == pytest.approx(0.15, abs=0.005)
    # A term at another sensor explains nothing of it.
    other = next(t for t in terms(case) if t.name == "sensor_pitch_offset@sensor:handlebar_az")
    assert screen(other, case, case.runs, {"run1": sim}, {}, {"run1": Alignment(5.0, 0.0)}, ([], {}))[0] < 0.01


def test_wheel_rotation_screen_finds_a_residual_periodic_in_the_wheel_angle() -> None:
    """A residual at the front wheel's revolution (and not at the rear's) is screened to the front wheel."""
    _, _, _, sim = _rigid_frame(n=2500)
    case = _case(sim)
    al = {"run1": Alignment(5.0, 0.01)}
    x = wheel_positions_m(case.runs[0], al["run1"], "front_tyre", case.model.wheelbase_m)
    rec = {c: v + 2.0 * np.sin(x / 0.127 + 0.3) for c, v in sim.items()}
    case = _case(rec)
    by = {t.name: t for t in terms(case)}
    front = screen(by["wheel_runout@front_wheel"], case, case.runs, {"run1": sim}, {}, al, ([], {}))[0]
    rear = screen(by["wheel_runout@rear_wheel"], case, case.runs, {"run1": sim}, {}, al, ([], {}))[0]
    assert front > 0.95 and rear < 0.2


def test_runout_needs_the_wheel_radius() -> None:
    _, _, _, sim = _rigid_frame()
    names = {t.name for t in terms(_case(sim, radius_m=None))}
    assert "wheel_runout@front_wheel" not in names and "wheel_runout@rear_wheel" in names


def test_every_family_speaks_format_md() -> None:
    for fam in FAMILIES:
        assert fam.depends_on in FORMAT_DEPENDS, fam.name
        for place in fam.places:
            assert place in FORMAT_WHERE or place in ("tires", "sensor:*"), (fam.name, place)


def test_found_entries_have_format_md_keys() -> None:
    """A friction fitted on both tyres and resolved on one is reported at that tyre, in SI, with sigma and the fit
    numbers."""
    _, _, _, sim = _rigid_frame()
    case = _case(sim)
    t = next(t for t in terms(case) if t.name == "tire_dry_friction@tires")
    names = [q.name for q in t.effect.params]
    params = {names[0]: 42.0, names[1]: 0.5}
    sigma = {names[0]: 3.0, names[1]: 2.0}
    fit = {"fit_nrmse": [0.4, 0.06], "held_out_nrmse": [0.38, 0.07]}
    out = found_entries(t, params, sigma, fit, case)
    assert [e["where"] for e in out] == ["front_tyre"]
    e = out[0]
    assert set(e) >= {"where", "depends_on", "law", "parameters", "sigma", "fit", "name"}
    assert e["depends_on"] == "deflection_rate" and e["name"] == "dry_friction"
    assert e["parameters"]["friction_n"] == 42.0 and e["sigma"]["friction_n"] == 3.0
    assert e["fit"] == fit
    # Both tyres resolved: both reported.
    both = found_entries(t, {names[0]: 42.0, names[1]: 20.0}, sigma, fit, case)
    assert [e["where"] for e in both] == ["front_tyre", "rear_tyre"]


def test_geometry_reads_the_baselines_sensors() -> None:
    _, _, _, sim = _rigid_frame()
    assert geometry(_case(sim), "handlebar_az") == (X_FRONT, X_REAR, 1.0)


def test_a_family_is_data() -> None:
    """A new measurement family is one entry: the search builds its candidates at every sensor."""
    _, _, _, sim = _rigid_frame()
    fam = Family(
        name="sensor_gain_test",
        places=("sensor:*",),
        depends_on="vertical_acceleration",
        params=(FamilyParam("g", -0.2, 0.2, "", (0.0,), "gain"),),
        acts="measurement",
        measurement="gain",
        law="a_read = (1 + g) a_z",
        physical_name="",
        meaning="test",
        readings=(Reading("g", 100.0, "%", "gain"),),
        screen="regression",
    )
    made = terms(_case(sim), (fam,))
    assert [t.channel for t in made] == ["front_hub_az", "rear_hub_az", "deck_az", "handlebar_az"]
    with pytest.raises(ValueError, match="measurement"):
        Family(**{**fam.__dict__, "measurement": "no_such_reading"})


def test_offset_entry_gives_the_equivalent_tilt() -> None:
    """At the handlebar (h = 1 m) an offset of -h sin(8 deg) is also read as an 8 degree tilt."""
    _, _, _, sim = _rigid_frame()
    case = _case(sim)
    t = next(t for t in terms(case) if t.name == "sensor_pitch_offset@sensor:handlebar_az")
    dx = -math.sin(math.radians(8.0))
    (e,) = found_entries(
        t, {t.effect.params[0].name: dx}, {}, {"fit_nrmse": [0.1, 0.03], "held_out_nrmse": [0.1, 0.03]}, case
    )
    assert e["where"] == "sensor:handlebar_az" and e["name"] == "misplaced_sensor"
    assert e["reading"]["or a tilt in the pitch plane (the same reading at constant speed)"] == "8 deg"


def test_runout_phase_is_referred_to_the_road_and_turned_by_the_runs_wheel_angle() -> None:
    """Each core job's phase is the road-referred phase plus n (the wheel's start abscissa / R + its angle in that
    run)."""
    from escooter_rs.diagnosis.align import _job, road_phased

    _, _, _, sim = _rigid_frame()
    case = _case(sim)
    model = case.model.with_values(
        {"tire_front.runout1_m": 3e-4, "tire_front.runout1_phase_rad": 0.4, "tire_front.runout2_phase_rad": -0.2}
    )
    v = Variant(model, road_phase=(("tire_front.", 0.127, 0.0, (("run1", 0.7), ("run9", -1.0))),))
    run, al = case.runs[0], Alignment(5.0, 0.02)
    x0 = _job(v, run, al)[1]
    m = road_phased(v, run, al)
    for n, phi in ((1, 0.4), (2, -0.2)):
        got = m.get(f"tire_front.runout{n}_phase_rad")
        assert math.isclose(math.remainder(got - phi - n * (x0 / 0.127 + 0.7), 2 * math.pi), 0.0, abs_tol=1e-9)
    assert m.get("tire_front.runout1_m") == 3e-4


#: The baseline's factors at 1 (the model as the case gives it).
UNIT_FACTORS = {q.name: 1.0 for q in baseline_params(_case({}).model)}


def _two_flat_runs(n: int = 1500) -> Case:
    case = _case({c: np.zeros(n) for c in ("front_hub_az", "rear_hub_az", "deck_az", "handlebar_az")})
    road = Profile(np.array([0.0, 100.0]), np.array([0.0, 0.0]))
    runs = [
        Run(rid, Path(f"{rid}.csv"), road, 18.0, 500.0, x0, case.runs[0].channels)
        for rid, x0 in (("run1", 5.0), ("run2", 11.3))
    ]
    return Case(case.name, case.path, case.baseline, case.model, runs)


def test_a_runout_term_keeps_its_road_phase_in_a_built_model() -> None:
    """The selection builds every candidate through build_with: the term's per-run phases must reach the core's jobs."""
    from escooter_rs.diagnosis.effects import build_with

    case = _two_flat_runs()
    t = next(t for t in terms(case) if t.name == "wheel_runout@front_wheel")
    p = (
        UNIT_FACTORS
        | {q.name: 0.0 for q in t.effect.params}
        | {"wheel_runout@front_wheel.runout1_sin_m": 3e-4, "wheel_runout@front_wheel.wheel_angle_rad.run2": 1.1}
    )
    v = build_with(case.model, [t.effect])(p)
    assert v.road_phase and dict(v.road_phase[0][3]) == {"run1": 0.0, "run2": 1.1}


def test_runout_start_reads_each_runs_wheel_angle_and_the_shared_amplitude() -> None:
    """Recordings simulated with a 0.3 mm runout whose wheel sits at its own angle in each run: the
    linear start recovers the amplitude and each run's angle (one revolution's phase at the road's origin)."""
    from escooter_rs.diagnosis.effects import build_with
    from escooter_rs.diagnosis.found import runout_start

    case = _two_flat_runs()
    t = next(t for t in terms(case) if t.name == "wheel_runout@front_wheel")
    build = build_with(case.model, [t.effect])
    truth = (
        UNIT_FACTORS
        | {q.name: 0.0 for q in t.effect.params}
        | {
            "wheel_runout@front_wheel.runout1_sin_m": 3e-4,
            "wheel_runout@front_wheel.wheel_angle_rad.run1": 0.7,
            "wheel_runout@front_wheel.wheel_angle_rad.run2": -2.0,
        }
    )
    al = {r.id: Alignment(5.0, 0.0) for r in case.runs}
    recs = simulate_many([(build(truth), r, al[r.id]) for r in case.runs])
    plain = simulate_many([(Variant(case.model), r, al[r.id]) for r in case.runs])
    assert np.abs(recs[0]["front_hub_az"]).max() > 0.1
    runs = [
        Run(r.id, r.data_path, r.road, r.speed_kmh, r.sample_rate_hz, r.front_wheel_start_x_m, dict(rec))
        for r, rec in zip(case.runs, recs)
    ]
    case = Case(case.name, case.path, case.baseline, case.model, runs)
    start = runout_start(t, case, runs, {r.id: s for r, s in zip(runs, plain)}, {}, al, ([], UNIT_FACTORS))
    amp = math.hypot(start["wheel_runout@front_wheel.runout1_sin_m"], start["wheel_runout@front_wheel.runout1_cos_m"])
    assert amp == pytest.approx(3e-4, rel=0.03)
    for rid, angle in (("run1", 0.7), ("run2", -2.0)):
        got = start[f"wheel_runout@front_wheel.wheel_angle_rad.{rid}"] + math.atan2(
            start["wheel_runout@front_wheel.runout1_cos_m"], start["wheel_runout@front_wheel.runout1_sin_m"]
        )
        assert math.remainder(got - angle, 2 * math.pi) == pytest.approx(0.0, abs=0.05)


def test_element_friction_is_offered_only_at_elements_the_baseline_has() -> None:
    """A rigid rider has no legs, hands or stem to rub: no element term; a biodynamic rider with hands
    and a compliant stem gets one at each, setting that element's own keys in the core."""
    from escooter_rs.model import HandlebarFlex, biodynamic_rider

    _, _, _, sim = _rigid_frame()
    rigid = _case(sim)
    assert not [t for t in terms(rigid) if t.family.name == "element_dry_friction"]
    rider = biodynamic_rider(74.0, hands=True)
    assert rider.hand_arm is not None
    model = rigid.model.replace(rider=rider, handlebar_flex=HandlebarFlex(0.3, 1.5e4, 5.0))
    case = Case(rigid.name, rigid.path, rigid.baseline, model, rigid.runs)
    made = {t.place: t for t in terms(case) if t.family.name == "element_dry_friction"}
    assert set(made) == {"rider", "hands", "stem"}
    for place, key in (
        ("rider", "rider.friction_n"),
        ("hands", "rider.hand_arm.friction_n"),
        ("stem", "handlebar_flex.friction_n"),
    ):
        t = made[place]
        v = t.effect.extend(model, {t.effect.params[0].name: 25.0})
        assert v.model.get(key) == 25.0 and v.model.get(key.replace("friction_n", "friction_v0_mps")) == 0.01
        others = [
            k
            for _, k in (
                ("r", "rider.friction_n"),
                ("h", "rider.hand_arm.friction_n"),
                ("s", "handlebar_flex.friction_n"),
            )
            if k != key
        ]
        assert all(v.model.get(k) == 0.0 for k in others)


def _impact_case(extra: dict[str, float]) -> tuple[Case, dict, dict]:
    """A run over a 12 mm block at 18 km/h recorded from the baseline with ``extra`` core keys on (the physics the
    baseline lacks), and the baseline's own simulation of it: (case, baseline sims, alignment)."""
    n, fs = 1500, 500.0
    zeros = {c: np.zeros(n) for c in ("front_hub_az", "rear_hub_az", "deck_az", "handlebar_az")}
    case = _case(zeros, fs)
    x = np.arange(0.0, 40.0, 0.001)
    h = np.interp(x, [8.0, 8.005, 8.095, 8.1], [0.0, 0.012, 0.012, 0.0], left=0.0, right=0.0)
    run = Run("run1", Path("run1.csv"), Profile(x, h), 18.0, fs, 5.0, zeros)
    al = {"run1": Alignment(5.0, 0.0)}
    base, truth = simulate_many(
        [(Variant(case.model), run, al["run1"]), (Variant(case.model.with_values(extra)), run, al["run1"])]
    )
    rng = np.random.default_rng(3)
    rec = {c: truth[c] + 0.02 * np.std(truth[c]) * rng.standard_normal(n) for c in zeros}
    run = Run("run1", Path("run1.csv"), Profile(x, h), 18.0, fs, 5.0, rec)
    return Case("synthetic", Path("."), case.baseline, case.model, [run]), {"run1": base}, al


def test_response_screen_tells_the_force_families_apart() -> None:
    """A residual made by dry friction at the tyres is screened to that family first, well ahead of the other force
    laws: each family is judged on the response its own law gives the recordings, not on where the residual lies
    (which every force family at the tyres shares)."""
    friction = {
        f"tire_{t}.{k}": v for t in ("front", "rear") for k, v in (("friction_n", 60.0), ("friction_v0_mps", 0.01))
    }
    case, sims, al = _impact_case(friction)
    p0 = {q.name: q.x0 for q in baseline_params(case.model)}
    scores = {
        t.name: screen(t, case, case.runs, sims, {}, al, ([], p0))[0]
        for t in terms(case)
        if t.family.screen == "response"
    }
    best = scores.pop("tire_dry_friction@tires")
    assert best > 0.5, (best, scores)
    assert max(scores.values()) < 0.5 * best, (best, scores)
