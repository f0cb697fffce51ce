"""Runs on roads nobody measured: case reading, the profile-independent descriptor and its oracles.

Oracles: an independent numpy frequency response (tests/reference/spectral_ref.py) for every
effect the descriptor fits; the independent numpy truth simulator (tests/reference/truth_sim.py)
over an ISO 8608 road, whose noise-free linear recordings the exact model must predict from
channel to channel with no road at all, and whose noise must leave exactly the predicted floor;
Newton's law for the implied tyre forces (against the core's own time-domain simulation).
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs import RecordingFormatError
from escooter_rs.diagnosis import load_case
from escooter_rs.diagnosis.align import Variant
from escooter_rs.diagnosis.effects import LIBRARY
from escooter_rs.model import HandArm, HandlebarFlex, ScooterModel
from reference.paths import ROOT
from reference.road_ref import sum_of_sines
from reference.spectral_ref import frequency_response as ref_response
from reference.truth_sim import CHANNELS, Truth, biodynamic_block, nominal_baseline, simulate_truth

STATS = {"iso8608_class": "A", "waviness": 2.0, "band_cycle_per_m": [0.05, 3.0]}


def write_case(
    root: Path, base: dict, recordings: list[tuple[np.ndarray, float, float]], stats: dict | None = None
) -> Path:
    """A case folder of unmeasured runs: (channels x samples array, speed km/h, fs) each."""
    root.mkdir(parents=True, exist_ok=True)
    runs = []
    for i, (y, speed_kmh, fs) in enumerate(recordings):
        rid = f"run{i + 1}"
        t = np.arange(y.shape[1]) / fs
        np.savetxt(
            root / f"{rid}.csv",
            np.column_stack([t, *y]),
            delimiter=",",
            header="t_s," + ",".join(CHANNELS[: y.shape[0]]),
            comments="",
            fmt="%.9g",
        )
        runs.append(
            {
                "id": rid,
                "data": f"{rid}.csv",
                "speed_kmh": speed_kmh,
                "sample_rate_hz": fs,
                "road_statistics": stats or STATS,
            }
        )
    (root / "case.json").write_text(
        json.dumps({"schema": "escooter-case/1", "name": root.name, "baseline": base, "runs": runs})
    )
    return root


def iso_road(seed: int, x0: float, x1: float, gd0: float = 4e-6) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    n = np.arange(0.05, 3.0 + 1e-9, 0.005)
    amp = np.sqrt(2 * gd0 * (n / 0.1) ** -2.0 * 0.005)
    x = np.arange(x0, x1, 0.002)
    h, _ = sum_of_sines(x, 2 * np.pi * n, amp, rng.uniform(0, 2 * np.pi, n.size))
    return x, h * np.clip((x - x0) / 1.5, 0, 1)


def truth_run(
    truth: Truth, speed_mps: float, seed: int, duration_s: float = 8.0, fs: float = 500.0, gd0: float = 4e-6
) -> np.ndarray:
    """Noise-free integrate-and-dump recording of the truth simulator over an ISO road, settled 6 s
    (unmeasured_truth.SETTLE_S)."""
    wb = truth.base["front_wheel"]["x_m"] - truth.base["rear_wheel"]["x_m"]
    x0 = 10.0
    x, h = iso_road(seed, x0 - wb - 6.0 * speed_mps, x0 + speed_mps * (duration_s + 0.5) + 1.0, gd0)
    rec = simulate_truth(
        truth, x, h, front_start_x_m=x0, speed_mps=speed_mps, tau_s=0.0, fs=fs, n=int(duration_s * fs), dt=2e-4
    )
    return np.array([rec[c] for c in CHANNELS])


# ---------------------------------------------------------------------------------------------- reading


def test_unmeasured_run_reads(tmp_path: Path) -> None:
    y = np.random.default_rng(0).normal(0, 0.1, (4, 3000))
    case = load_case(write_case(tmp_path / "c", nominal_baseline(), [(y, 18.0, 500.0)]))
    r = case.runs[0]
    assert not r.measured and r.road is None and r.front_wheel_start_x_m is None
    assert r.road_statistics.iso8608_class == "A" and r.road_statistics.band_cycle_per_m == (0.05, 3.0)


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda run: run.pop("road_statistics"), r"runs\[0\]\.road_statistics"),
        (lambda run: run["road_statistics"].update(iso8608_class="Z"), r"runs\[0\]\.road_statistics\.iso8608_class"),
        (
            lambda run: run["road_statistics"].update(band_cycle_per_m=[3.0, 0.05]),
            r"runs\[0\]\.road_statistics\.band_cycle_per_m",
        ),
        (lambda run: run["road_statistics"].update(waviness="two"), r"runs\[0\]\.road_statistics\.waviness"),
    ],
)
def test_bad_road_statistics_named(tmp_path: Path, edit, field: str) -> None:
    root = write_case(tmp_path / "c", nominal_baseline(), [(np.zeros((4, 3000)), 18.0, 500.0)])
    meta = json.loads((root / "case.json").read_text())
    edit(meta["runs"][0])
    (root / "case.json").write_text(json.dumps(meta))
    with pytest.raises(RecordingFormatError, match=field) as e:
        load_case(root)
    assert e.value.file.endswith("case.json")


@pytest.mark.parametrize(("shape", "message"), [((1, 6000), "at least two channels"), ((4, 2000), "too short")])
def test_unusable_run_refused_with_its_file(tmp_path: Path, shape: tuple[int, int], message: str) -> None:
    from escooter_rs.diagnosis.spectral.descriptors import prepare

    y = np.random.default_rng(1).normal(0, 0.1, shape)
    case = load_case(write_case(tmp_path / "c", nominal_baseline(), [(y, 18.0, 500.0)]))
    with pytest.raises(RecordingFormatError, match=message) as e:
        prepare(case.runs[0])
    assert e.value.file.endswith("run1.csv")


# ------------------------------------------------------------------------------ frequency response


def _models() -> dict[str, tuple[ScooterModel, dict, dict]]:
    """name -> (core model, reference baseline dict, reference keyword arguments)."""
    b = nominal_baseline(78.0)
    bb = dict(b, rider_model="biodynamic", rider={"mass_kg": 78.0, "attach_x_m": 0.0, **biodynamic_block(78.0)})
    mh, w = 0.45, 2 * np.pi * 28.0
    flex = (mh, mh * w * w, 2 * 0.02 * mh * w)
    rigid, bio = ScooterModel.from_case_baseline(b), ScooterModel.from_case_baseline(bb)

    def hands(m: ScooterModel, k: float, c: float, kx: float = 0.0, cx: float = 0.0) -> ScooterModel:
        return m.replace(rider=dataclasses.replace(m.rider, hand_arm=HandArm(k, c, kx, cx, 1.4)))

    return {
        "rigid": (rigid, b, {}),
        "rigid+flex": (rigid.replace(handlebar_flex=HandlebarFlex(*flex)), b, {"flex": flex}),
        "biodynamic": (bio, bb, {"bio": bb["rider"]}),
        "biodynamic+hands": (hands(bio, 8000.0, 80.0), bb, {"bio": bb["rider"], "hands": (8000.0, 80.0)}),
        "biodynamic+hands fore-aft": (
            hands(bio, 800.0, 40.0, 2000.0, 125.0),
            bb,
            {"bio": bb["rider"], "hands": (800.0, 40.0, 2000.0, 125.0)},
        ),
        "biodynamic+hands+flex": (
            hands(bio, 4000.0, 40.0).replace(handlebar_flex=HandlebarFlex(*flex)),
            bb,
            {"bio": bb["rider"], "hands": (4000.0, 40.0), "flex": flex},
        ),
    }


@pytest.mark.parametrize("name", list(_models()))
def test_core_frequency_response_matches_numpy_reference(name: str) -> None:
    model, b, kw = _models()[name]
    f = np.linspace(0.3, 80.0, 241)
    H = model.frequency_response(19.8, f)
    R = ref_response(b, 19.8 / 3.6, f, **kw)
    for k, want in R.items():
        assert np.max(np.abs(H[k] - want)) < 1e-9 * np.max(np.abs(want)), k


def test_axle_responses_reproduce_any_speed() -> None:
    from escooter_rs.diagnosis.spectral.transfer import axle_responses, responses

    model = _models()["biodynamic+hands+flex"][0]
    f = np.linspace(0.5, 25.0, 300)
    A = axle_responses(Variant(model), f, list(CHANNELS), 500.0)
    for v in (3.2, 5.0, 7.4):
        G, F = responses(Variant(model), v, f, list(CHANNELS), 500.0)
        Ga, Fa = A.at(v)
        assert np.max(np.abs(G - Ga)) < 1e-12 * np.max(np.abs(G)) and np.max(np.abs(F - Fa)) < 1e-12 * np.max(np.abs(F))


# ------------------------------------------------------------------- the descriptor against the truth


def _linear_truth(kind: str) -> tuple[Truth, ScooterModel]:
    """A bilateral (linear) truth and the core model with exactly its parameters.

    "rigid": the FORMAT baseline; "biodynamic+hands": the 2-DOF rider with the hands' spring-damper;
    "rigid+flex": a 0.4 kg stem mass at 30 Hz. (Not hands and stem together: the truth simulator
    drops the hands' force on the stem mass when both are present, see the coordination log.)
    """
    b = nominal_baseline(80.0)
    b["tire_front"]["contact"] = b["tire_rear"]["contact"] = "bilateral"
    if kind == "rigid":
        return Truth(b, {}), ScooterModel.from_case_baseline(b)
    if kind == "biodynamic+hands":
        bb = dict(b, rider_model="biodynamic", rider={"mass_kg": 80.0, "attach_x_m": 0.0, **biodynamic_block(80.0)})
        eff = {
            "rider_biodynamics": {
                k: bb["rider"][k]
                for k in ("m_a_kg", "m_b_kg", "k_a_n_per_m", "k_b_n_per_m", "c_a_ns_per_m", "c_b_ns_per_m")
            },
            "hand_arm_coupling": {"k_n_per_m": 6000.0, "c_ns_per_m": 60.0},
        }
        model = ScooterModel.from_case_baseline(bb)
        return Truth(bb, eff), model.replace(
            rider=dataclasses.replace(model.rider, hand_arm=HandArm(6000.0, 60.0, 0.0, 0.0, 1.4))
        )
    from reference.truth_sim import format_mass_geometry

    mh, w = 0.4, 2 * np.pi * 30.0
    flex = {"mass_kg": mh, "k_n_per_m": mh * w * w, "c_ns_per_m": 2 * 0.02 * mh * w}
    # The truth adds the stem mass to the frame; the core takes it out of its frame: give the core a
    # frame holding the stem mass so both have the same bodies. The core also counts the stem mass's
    # fore-aft motion with the frame's pitch, mh (z_h - z_G)^2 of pitch inertia, which the truth leaves
    # out (its stem mass moves vertically only): take that off the core's frame.
    fr, (hx, hz) = b["frame"], (b["handlebar"]["x_m"], b["handlebar"]["z_m"])
    m = fr["mass_kg"] + mh
    x = (fr["mass_kg"] * fr["cog_x_m"] + mh * hx) / m
    z = (fr["mass_kg"] * fr["cog_z_m"] + mh * hz) / m
    j = (
        fr["iyy_cog_kgm2"]
        + fr["mass_kg"] * ((fr["cog_x_m"] - x) ** 2 + (fr["cog_z_m"] - z) ** 2)
        + mh * ((hx - x) ** 2 + (hz - z) ** 2)
    )
    _, _, zg, _ = format_mass_geometry(b, True)
    j -= mh * (hz - zg) ** 2
    model = ScooterModel.from_case_baseline(
        dict(b, frame={"mass_kg": m, "cog_x_m": x, "cog_z_m": z, "iyy_cog_kgm2": j})
    )
    return Truth(b, {"frame_flex": flex}), model.replace(
        handlebar_flex=HandlebarFlex(mh, flex["k_n_per_m"], flex["c_ns_per_m"])
    )


@pytest.fixture(scope="module")
def truth_runs(tmp_path_factory) -> dict:
    out = {}
    for kind in ("rigid", "biodynamic+hands", "rigid+flex"):
        truth, model = _linear_truth(kind)
        out[kind] = (model, truth_run(truth, 5.3, seed=11), truth.base)
    return out


@pytest.mark.parametrize("kind", ["rigid", "biodynamic+hands", "rigid+flex"])
def test_exact_model_predicts_each_channel_from_the_others(truth_runs, kind: str, tmp_path: Path) -> None:
    """No road is given: a noise-free linear truth is predicted channel from channel to the truth's numerics."""
    from escooter_rs.diagnosis.spectral.descriptors import prepare
    from escooter_rs.diagnosis.spectral.fit import model_terms

    model, y, base = truth_runs[kind]
    rng = np.random.default_rng(3)
    noise = rng.normal(0, 1e-4, y.shape)  # a whisper of noise sets the weights; far below the signal
    case = load_case(write_case(tmp_path / kind, base, [(y + noise, 5.3 * 3.6, 500.0)]))
    S = prepare(case.runs[0])
    G, _, R = model_terms(Variant(model), S, 5.3)
    nr, floor = S.nrmse(G, R), S.noise_floor(G)
    # Exact to the whisper's floor (~1e-4 of the signal): the road never entered.
    assert all(nr[c] < 1.5 * floor[c] for c in nr), (nr, floor)
    # ... and a model 3 % off in tyre stiffness is not: the descriptor sees the dynamics.
    off = model.replace(tire_front=dataclasses.replace(model.tire_front, k_n_per_m=1.03 * model.tire_front.k_n_per_m))
    G2, _, R2 = model_terms(Variant(off), S, 5.3)
    assert max(S.nrmse(G2, R2).values()) > 30 * max(nr.values())
    # ... and a speed 1 % off (the wheelbase delay) neither.
    G3, _, R3 = model_terms(Variant(model), S, 5.3 * 1.01)
    assert max(S.nrmse(G3, R3).values()) > 30 * max(nr.values())


def test_noise_leaves_the_predicted_floor(truth_runs, tmp_path: Path) -> None:
    from escooter_rs.diagnosis.spectral.descriptors import prepare
    from escooter_rs.diagnosis.spectral.fit import model_terms

    model, y, base = truth_runs["rigid"]
    rng = np.random.default_rng(5)
    sig = np.array([0.03, 0.05, 0.04, 0.06])
    case = load_case(
        write_case(tmp_path / "noisy", base, [(y + sig[:, None] * rng.normal(size=y.shape), 5.3 * 3.6, 500.0)])
    )
    S = prepare(case.runs[0])
    # The white-noise level is read off the band above the road's: within a few per cent.
    q = S.npad / S.n_dec  # sigma2 is kept per resampled sample
    assert np.allclose(np.sqrt(S.sigma2 * q), sig, rtol=0.06), np.sqrt(S.sigma2 * q)
    G, _, R = model_terms(Variant(model), S, 5.3)
    nr, floor = S.nrmse(G, R), S.noise_floor(G)
    for c in S.channels:
        assert 0.8 * floor[c] < nr[c] < 1.25 * floor[c], (c, nr[c], floor[c])


def test_noise_white_only_to_the_sensor_bandwidth_leaves_the_predicted_floor(truth_runs, tmp_path: Path) -> None:
    """Sensor noise through a first-order 40 Hz pole (white up to the sensor's bandwidth, then rolling off).

    The exact model's residual is that noise in the band. Its level, read up to 0.45 x the sample rate,
    is ~3 x too low in amplitude (1 / (1 + (f / 40 Hz)^2) falls to ~0.1 at a median ~125 Hz against ~0.95
    in the 1-15 Hz band), and a parameter-only case would be "unexplained"; read off the octave just
    above the band (23-47 Hz: ~0.55) it is ~1.3 x low, under the selection's floor ratio.
    """
    from scipy import signal

    from escooter_rs.diagnosis.rules import DEFAULT_RULES
    from escooter_rs.diagnosis.spectral.descriptors import prepare
    from escooter_rs.diagnosis.spectral.fit import model_terms

    model, y, base = truth_runs["rigid"]
    rng = np.random.default_rng(6)
    b, a = signal.butter(1, 40.0 / 250.0)
    noise = signal.lfilter(b, a, 0.05 * rng.normal(size=y.shape), axis=1)
    case = load_case(write_case(tmp_path / "coloured", base, [(y + noise, 5.3 * 3.6, 500.0)]))
    S = prepare(case.runs[0])
    G, _, R = model_terms(Variant(model), S, 5.3)
    nr, floor = S.nrmse(G, R), S.noise_floor(G)
    for c in S.channels:
        # Never above the floor by the ratio that makes a residual something to explain (nor far below it).
        assert 0.8 * floor[c] < nr[c] < DEFAULT_RULES.spectral.floor_ratio * floor[c], (c, nr[c], floor[c])


def test_fit_recovers_speed_and_stiffness(truth_runs, tmp_path: Path) -> None:
    from escooter_rs.diagnosis.params import baseline_params
    from escooter_rs.diagnosis.spectral.descriptors import prepare
    from escooter_rs.diagnosis.spectral.fit import Problem, fit_from_starts

    model, y, base = truth_runs["rigid"]
    noise = np.random.default_rng(8).normal(0, 0.03, y.shape)
    b = json.loads(json.dumps(base))
    b["tire_front"]["k_n_per_m"] /= 1.08  # the baseline's front tyre 8 % soft
    case = load_case(
        write_case(tmp_path / "fit", b, [(y + noise, 5.3 * 3.6 * 1.025, 500.0)])
    )  # nominal speed 2.5 % high
    S = prepare(case.runs[0])
    bp = baseline_params(case.model)
    P = Problem(case.model, [], bp, {"run1": S})
    f = fit_from_starts(P, [{q.name: q.x0 for q in bp}], {"run1": S.nominal_speed_mps}, ["run1"])
    assert abs(f.speeds["run1"] / 5.3 - 1) < 0.003
    # Channel ratios fix the modes' frequencies and the mass distribution, not the overall scale of
    # masses against stiffnesses (only the frame and wheels, ~13 of ~95 kg, break that tie): test ratios.
    p = f.params
    assert abs(p["tire_front_k"] / p["tire_rear_k"] / 1.08 - 1) < 0.015, p
    assert abs(p["tire_front_k"] / p["rider_mass"] / 1.08 - 1) < 0.015, p


# ------------------------------------------------------------------------------- implied tyre forces


def test_implied_tire_forces_follow_newton(tmp_path: Path) -> None:
    """The forces the accelerations imply through the model equal the core's simulated tyre forces."""
    from escooter_rs.diagnosis.spectral.descriptors import prepare
    from escooter_rs.diagnosis.spectral.nonlinear import implied_tire_forces

    b = nominal_baseline(80.0)
    b["tire_front"]["contact"] = b["tire_rear"]["contact"] = "bilateral"
    model = ScooterModel.from_case_baseline(b)
    x, h = iso_road(21, -2.0, 80.0, gd0=8e-6)
    fs, T, v = 500.0, 12.0, 5.0
    run = es.simulate(
        model,
        es.Profile(x, h),
        speed_kmh=v * 3.6,
        duration_s=T + 3.0,
        dt_s=1e-4,
        output_dt_s=1 / fs,
        acquisition_rate_hz=fs,
        front_start_x_m=0.79 + 0.5,
    )
    t = run.acquired_t_s
    keep = t >= 3.0
    y = np.array([run.acquired[c][keep] for c in CHANNELS]) + np.random.default_rng(2).normal(
        0, 0.02, (4, int(keep.sum()))
    )
    case = load_case(write_case(tmp_path / "forces", b, [(y, v * 3.6, fs)]))
    S = prepare(case.runs[0])
    F = implied_tire_forces(case.runs[0], S, Variant(model), v)
    for k, ch in (("front", "front_tire_force_n"), ("rear", "rear_tire_force_n")):
        want = np.interp(F.t_s + 3.0, run.t_s, run[ch])
        dev = want - F.static_n[k]
        assert np.sqrt(np.mean((F.force_n[k] - want) ** 2)) < 0.03 * np.sqrt(np.mean(dev**2)), k


# --------------------------------------------------------------------------------- identifiability


def test_identifiability_matches_the_docs_table() -> None:
    """What the descriptor can see is decided from the effects' physics; docs/diagnosis.md lists the same."""
    from escooter_rs.diagnosis.spectral.identifiability import identifiability

    b = nominal_baseline(75.0)
    bil = json.loads(json.dumps(b))
    bil["tire_front"]["contact"] = bil["tire_rear"]["contact"] = "bilateral"
    bb = dict(b, rider_model="biodynamic", rider={"mass_kg": 75.0, "attach_x_m": 0.0, **biodynamic_block(75.0)})
    status = {}
    for base in (b, bil, bb):
        m = ScooterModel.from_case_baseline(base)
        for e in LIBRARY:
            if e.applies(m):
                status[e.name] = identifiability(m, e).status
    assert status == {
        "tire_liftoff": "evidence",
        "tire_nonlinear_stiffness": "not identifiable",
        "tire_enveloping": "not identifiable",
        "rider_biodynamics": "fitted",
        "hand_arm_coupling": "fitted",
        "frame_flex": "fitted",
        "sensor_lowpass": "not identifiable",
    }
    doc = (ROOT / "docs" / "diagnosis.md").read_text()
    table = doc.split("<!-- identifiability:begin -->")[1].split("<!-- identifiability:end -->")[0]
    for name, st in status.items():
        assert re.search(rf"\| `{name}` \| {st} \|", table), (name, st)
