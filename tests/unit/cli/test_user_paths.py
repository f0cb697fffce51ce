"""Every path a user takes gives right numbers or a clear refusal.

Model options are checked against physics, not against the code's own output: the static
wheel loads of a planar body on two supports sum to the total weight, so a rider of mass m
adds exactly m·g; the rigid rider's pitch inertia scales with its mass (docs/model.md);
seed 000 Table 4's values are per kg of rider mass; a quadratic tyre's static deflection
solves a1 δ + a2 δ² = F. The spectral lift-off probability is checked against the share of
time a Monte Carlo of the same linear model spends with the tyre force below zero.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.cli.main import main
from escooter_rs.model_file import load_model
from escooter_rs.sweep import design_sweep
from escooter_rs.sweep.design import design_from_dict
from reference.paths import ROOT

G = 9.81
#: Frame and wheels of both presets (seed 001 Tables 4 and 6), kg: the non-rider mass.
SCOOTER_KG = 6.961 + 3.63 + 1.002


def escooter(*args: str, **kw) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "escooter_rs", *args], capture_output=True, text=True, timeout=300, **kw
    )


# --- model options against physics ---------------------------------------------------------


@pytest.mark.parametrize("name", ["cano2024", "seed000"])
@pytest.mark.parametrize("rider", [None, "rigid", "biodynamic"])
@pytest.mark.parametrize("mass", [50.0, 71.0, 120.0])
def test_rider_mass_adds_exactly_its_weight_to_the_static_loads(name: str, rider: str | None, mass: float) -> None:
    m = es.preset(name, rider=rider, rider_mass_kg=mass)
    loads = m.info().static_load_n
    assert sum(loads) == pytest.approx((SCOOTER_KG + mass) * G, rel=1e-12)
    assert m.rider.mass_kg == pytest.approx(mass, rel=1e-12)


def test_rider_models_scale_as_documented() -> None:
    rigid = es.preset("cano2024", rider_mass_kg=120).rider
    assert isinstance(rigid, es.RigidPart)
    assert rigid.iyy_cog_kgm2 == pytest.approx(13.0 * 120 / 71, rel=1e-12)  # Table 2's 13 kg·m² at 71 kg, ∝ mass
    assert rigid.cog_z_m == 0.7181
    bio = es.preset("seed000", rider_mass_kg=120).rider
    assert isinstance(bio, es.BiodynamicRider)
    # Table 4, per kg of M (masses normalised so they sum to M; printed 0.554 : 0.456).
    assert bio.m_a_kg / bio.m_b_kg == pytest.approx(0.554 / 0.456, rel=1e-12)
    assert bio.k_a_n_per_m == pytest.approx(4.39e3 * 120) and bio.k_b_n_per_m == pytest.approx(5.53e2 * 120)
    assert bio.c_a_ns_per_m == pytest.approx(3.99 * 120) and bio.c_b_ns_per_m == pytest.approx(4.37 * 120)
    # A heavier rider changes the dynamics, not only the statics: the rigid-rider bounce mode drops.
    f71 = es.preset("cano2024").info().undamped_frequencies_hz
    f120 = es.preset("cano2024", rider_mass_kg=120).info().undamped_frequencies_hz
    assert min(f120) < min(f71)


def test_with_rider_mass_rescales_any_rider() -> None:
    for m in (es.preset("cano2024"), es.preset("seed000")):
        heavy = m.with_rider_mass(100.0)
        assert sum(heavy.info().static_load_n) - sum(m.info().static_load_n) == pytest.approx(
            (100.0 - 71.0) * G, rel=1e-9
        )
    with pytest.raises(es.ParameterError, match="rider_mass_kg"):
        es.preset("cano2024").with_rider_mass(-3)


@pytest.mark.parametrize(("bar", "a1", "a2"), [(1.5, 15.8e3, 4.16e6), (2.0, 35.4e3, 3.37e6), (2.5, 49.2e3, 3.34e6)])
def test_pressure_sets_seed_000_table_2_law(bar: float, a1: float, a2: float) -> None:
    m = es.preset("seed000", pressure_bar=bar)
    info = m.info()
    for load, d in zip(info.static_load_n, info.static_deflection_m):
        assert a1 * d + a2 * d * d == pytest.approx(load, rel=1e-9)


def test_pressure_is_refused_where_it_does_not_apply() -> None:
    with pytest.raises(es.ParameterError) as e:
        es.preset("cano2024", pressure_bar=2.0)
    assert e.value.parameter == "pressure_bar" and "linear" in str(e.value)
    with pytest.raises(es.ParameterError, match="1.5, 2.0, 2.5"):
        es.preset("seed000", pressure_bar=1.8)


def test_cli_model_options_change_the_model(tmp_path: Path) -> None:
    r = escooter("simulate", "--rider-mass-kg", "120", "--speed-kmh", "10", "--duration-s", "0.05", "--json")
    assert r.returncode == 0, r.stderr
    loads = [w["static_load_n"] for w in json.loads(r.stdout)["road_holding"].values()]
    assert sum(loads) == pytest.approx((SCOOTER_KG + 120) * G, rel=1e-9)
    r = escooter(
        "simulate",
        "--rider",
        "biodynamic",
        "--rider-mass-kg",
        "120",
        "--speed-kmh",
        "10",
        "--duration-s",
        "0.05",
        "--json",
    )
    loads = [w["static_load_n"] for w in json.loads(r.stdout)["road_holding"].values()]
    assert sum(loads) == pytest.approx((SCOOTER_KG + 120) * G, rel=1e-9)
    r = escooter("simulate", "--pressure-bar", "2", "--speed-kmh", "10")
    assert r.returncode == 2 and "--pressure-bar" in r.stderr and "Traceback" not in r.stderr


# --- users' own scooters ----------------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".json", ".toml"])
def test_model_file_round_trip_and_cli(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"mine{suffix}"
    r = escooter("model", "seed000", "--rider-mass-kg", "90", "--pressure-bar", "2.0", "--out", str(path))
    assert r.returncode == 0, r.stderr
    m = load_model(path)
    assert m == es.preset("seed000", rider_mass_kg=90, pressure_bar=2.0)
    r = escooter("simulate", "--model", str(path), "--speed-kmh", "10", "--duration-s", "0.05", "--json")
    assert r.returncode == 0, r.stderr
    loads = [w["static_load_n"] for w in json.loads(r.stdout)["road_holding"].values()]
    assert sum(loads) == pytest.approx((SCOOTER_KG + 90) * G, rel=1e-9)
    # --rider-mass-kg applies to a file's rider too; --pressure-bar with --model is refused.
    r = escooter(
        "simulate", "--model", str(path), "--rider-mass-kg", "60", "--speed-kmh", "10", "--duration-s", "0.05", "--json"
    )
    loads = [w["static_load_n"] for w in json.loads(r.stdout)["road_holding"].values()]
    assert sum(loads) == pytest.approx((SCOOTER_KG + 60) * G, rel=1e-9)
    r = escooter("simulate", "--model", str(path), "--pressure-bar", "2.5", "--speed-kmh", "10")
    assert r.returncode == 2 and "--model" in r.stderr


def test_model_file_errors_name_the_key_path(tmp_path: Path) -> None:
    good = es.preset("cano2024").to_dict()
    cases = [
        (lambda d: d["tire_front"].update(k_n_pr_m=1.0), "tire_front.k_n_pr_m"),
        (lambda d: d["tire_front"].pop("c_ns_per_m"), "tire_front.c_ns_per_m"),
        (lambda d: d["frame"].update(mass_kg="heavy"), "frame.mass_kg"),
        (lambda d: d.pop("rear_wheel"), "rear_wheel"),
        (lambda d: d["rider"].update(model="standing"), "rider.model"),
        (lambda d: d["tire_front"].update(k_n_per_m=-5.0), "tire_front.k_n_per_m"),
    ]
    for mutate, path in cases:
        d = json.loads(json.dumps(good))
        mutate(d)
        p = tmp_path / "bad.json"
        p.write_text(json.dumps(d))
        with pytest.raises(es.ParameterError) as e:
            load_model(p)
        assert path in str(e.value) and "bad.json" in str(e.value), str(e.value)
        r = escooter("simulate", "--model", str(p), "--speed-kmh", "10")
        assert r.returncode == 2 and path in r.stderr and "Traceback" not in r.stderr


def test_sweep_spec_varies_any_parameter_by_key_path() -> None:
    spec = {
        "study": {"n_realisations": 2, "speeds_kmh": [15.0], "length_m": 20.0, "batch_points": 2},
        "road": {"n_sines": 64},
        "factors": {
            "tire_front": {"k_n_per_m": [1.0e5, 2.0e5]},
            "rider_mass_kg": [60.0, 100.0],
            "front_wheel.x_m": [0.38, 0.42],
        },
    }
    d = design_from_dict(spec)
    assert d.n_points == 8
    for p in d.plans():
        assert p.model is not None
        v = p.values
        assert p.model.tire_front.k_n_per_m == v["tire_front.k_n_per_m"]
        assert p.model.front_wheel.x_m == v["front_wheel.x_m"]
        assert sum(p.model.info().static_load_n) == pytest.approx((SCOOTER_KG + v["rider_mass_kg"]) * G, rel=1e-9)
    r = design_sweep(d, progress=False).to_pandas()
    assert len(r) == 8 and (r.status == "ok").all()
    with pytest.raises(es.ParameterError, match="tire_front.k_n_pr_m"):
        design_from_dict({**spec, "factors": {"tire_front.k_n_pr_m": [1.0, 2.0]}})


# --- the spectral path says what it assumes -----------------------------------------------------


def test_spectral_is_refused_for_a_non_linear_model_and_linearised_says_so() -> None:
    road = es.Iso8608Road("B", n_sines=256)
    m = es.preset("cano2024")
    with pytest.raises(es.ParameterError, match="linearised"):
        es.monte_carlo(m, road, speeds_kmh=25, method="spectral")
    with pytest.raises(es.ParameterError, match="quadratic"):
        es.monte_carlo(es.preset("seed000", contact="bilateral"), road, speeds_kmh=25, method="spectral")
    with pytest.warns(UserWarning, match="leaves the road"):
        r = es.monte_carlo(m, road, speeds_kmh=25, method="linearised")
    doc = r.to_json()
    block = doc["results"][0]["channels"]["deck_az"]["a_w_ms2"]
    assert block["ci95"] is None and block["std"] is None and "confidence interval" in doc["note"]
    assert doc["results"][0]["road_holding"]["front"]["liftoff_probability_gaussian"] > 0.01
    assert np.isnan(r.summary().loc[25.0, "ci95_lo"]) and "no sampling error" in r.summary().attrs["note"]


def test_gaussian_liftoff_probability_matches_monte_carlo_of_the_linear_model() -> None:
    """For a linear model on a Gaussian road the tyre force is Gaussian: the share of time it spends
    below zero (bilateral contact, so the model stays linear) is Φ(−F0/σ_F)."""
    road = es.Iso8608Road("C", n_sines=1024)
    m = es.preset("cano2024", contact="bilateral")
    spectral = es.monte_carlo(m, road, speeds_kmh=15, method="spectral")
    mc = es.monte_carlo(m, road, speeds_kmh=15, n_realisations=24, length_m=300.0, settle_s=2.0, seed=5, progress=False)
    for w in ("front", "rear"):
        p = float(spectral.liftoff_probability[w][0, 0])
        share = mc.summary(w, "contact_loss_share")
        assert 0.01 < p < 0.5
        assert share.loc[15.0, "mean"] == pytest.approx(p, rel=0.15), (w, p, share)


def test_no_lift_off_no_warning_and_spectral_equals_linearised_for_a_linear_model() -> None:
    road = es.Iso8608Road("A", n_sines=256)
    m = es.preset("cano2024", contact="bilateral")
    a = es.monte_carlo(m, road, speeds_kmh=10, method="spectral").comfort["deck_az"]["a_w_ms2"]
    b = es.monte_carlo(m, road, speeds_kmh=10, method="linearised").comfort["deck_az"]["a_w_ms2"]
    np.testing.assert_array_equal(a, b)


# --- the command line's conventions ----------------------------------------------------------


def test_version_and_module_entry_point() -> None:
    r = escooter("--version")
    assert r.returncode == 0 and es.__version__ in r.stdout


def test_json_means_the_same_in_every_command(tmp_path: Path) -> None:
    for args in (
        ["simulate", "--speed-kmh", "10", "--duration-s", "0.05"],
        ["montecarlo", "--speed-kmh", "10", "--realisations", "2", "--length-m", "10", "--n-sines", "64"],
    ):
        out = escooter(*args, "--json")
        assert out.returncode == 0, out.stderr
        json.loads(out.stdout)  # the document alone on stdout
        out = escooter(*args, "--json", "-")
        json.loads(out.stdout)
        f = tmp_path / f"{args[0]}.json"
        out = escooter(*args, "--json", str(f))
        assert out.returncode == 0 and json.loads(f.read_text()) and "{" not in out.stdout
    r = escooter("simulate", "--speed-kmh", "10", "--json", str(tmp_path / "data.csv"))
    assert r.returncode == 2 and ".json" in r.stderr


def test_bad_input_is_one_line_exit_2_naming_the_option(tmp_path: Path) -> None:
    for args, option in [
        (["road", "--seed", "-1", "--length-m", "5"], "--seed"),
        (["montecarlo", "--speed-kmh", "25", "--n-sines", "0"], "--n-sines"),
        (["montecarlo", "--speed-kmh", "25", "--realisations", "0"], "--realisations"),
        (["simulate", "--speed-kmh", "-3"], "--speed-kmh"),
        (["simulate", "--speed-kmh", "10", "--output-dt-s", "0.00015"], "--output-dt-s"),
    ]:
        r = escooter(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert "Traceback" not in r.stderr and option in r.stderr, (args, r.stderr)
        assert "np.float64" not in r.stderr and "n_realisations" not in r.stderr and "output_dt_s" not in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_closed_pipe_ends_quietly() -> None:
    cmd = (
        f"{sys.executable} -m escooter_rs simulate --speed-kmh 10 --duration-s 3 --output-dt-s 1e-4 --out - | head "
        "-c 50 > /dev/null"
    )
    r = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], capture_output=True, text=True, timeout=120)
    assert "Traceback" not in r.stderr and "BrokenPipe" not in r.stderr, r.stderr


def test_every_option_shows_its_default_and_every_command_an_example() -> None:
    from escooter_rs.cli.main import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, p in sub.choices.items():
        assert p.description and p.epilog and "examples" in p.epilog and f"escooter {name}" in p.epilog, name
        text = p.format_help()
        for action in p._actions:
            if action.option_strings and action.default not in (None, False) and action.dest != "help":
                assert "default" in (action.help or "").lower() or "(default:" in text, (name, action.dest)


def test_a_missing_optional_package_is_one_line_naming_the_extra(tmp_path: Path) -> None:
    spec = tmp_path / "s.toml"
    spec.write_text(
        "[study]\nn_realisations = 1\nspeeds_kmh = [10.0]\nlength_m = 5.0\n[factors]\nframe_mass_kg = [6.0, 7.0]\n"
    )
    blocker = tmp_path / "block"
    blocker.mkdir()
    (blocker / "sitecustomize.py").write_text("import sys\nsys.modules['pyarrow'] = None\n")
    env = {**__import__("os").environ, "PYTHONPATH": str(blocker)}
    r = escooter("sweep", str(spec), "--out", str(tmp_path / "o.parquet"), env=env)
    assert r.returncode == 2, r.stderr
    assert "escooter_rs[sweep]" in r.stderr and "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


# --- roads and runs on defaults ----------------------------------------------------------------


def test_road_then_simulate_on_that_profile_works_on_defaults(tmp_path: Path) -> None:
    road = tmp_path / "road.csv"
    assert escooter("road", "--road", "iso8608:B", "--length-m", "30", "--out", str(road)).returncode == 0
    r = escooter("simulate", "--road", f"profile:{road}", "--speed-kmh", "19", "--duration-s", "2", "--json")
    assert r.returncode == 0, r.stderr
    wb = es.preset("cano2024").wheelbase_m
    assert json.loads(r.stdout)["front_start_x_m"] == pytest.approx(wb)
    r = escooter("simulate", "--road", f"profile:{road}", "--speed-kmh", "19", "--duration-s", "20")
    assert r.returncode == 2 and "--duration-s" in r.stderr
    r = escooter("simulate", "--road", f"profile:{road}", "--speed-kmh", "19", "--start-x-m", "0")
    assert r.returncode == 2 and "--start-x-m" in r.stderr and f"{wb:.4f}" in r.stderr


# --- Python results ----------------------------------------------------------------------------


def test_monte_carlo_result_is_pleasant_in_python() -> None:
    road = es.Iso8608Road("B", n_sines=64, seed=2)
    r = es.monte_carlo(es.preset("cano2024"), road, speeds_kmh=15.0, n_realisations=3, length_m=10.0, progress=False)
    assert "3 realisations" in repr(r) and "15" in repr(r) and len(repr(r)) < 300
    s = r.summary("deck_az", "a_w_ms2")
    assert (
        list(s.index) == [15.0]
        and s.index.name == "speed_kmh"
        and set(s.columns) >= {"mean", "ci95_lo", "ci95_hi", "n"}
    )
    df = r.to_pandas()
    assert df.index.names == ["point", "speed_kmh", "realisation"] and len(df) == 3
    np.testing.assert_array_equal(df["deck_az_a_w_ms2"].to_numpy(), r.comfort["deck_az"]["a_w_ms2"].ravel())
    ds = r.dataset()
    assert ds["speed_kmh"].attrs["units"] == "km/h"
    with pytest.raises(es.ParameterError, match="speeds_kmh"):
        es.monte_carlo(es.preset("cano2024"), road, speeds_kmh="fast")
    with pytest.raises(es.ParameterError, match="road_class"):
        es.Iso8608Road(road_class="Z")


def test_readme_snippet_passes_mypy_strict(tmp_path: Path) -> None:
    pytest.importorskip("mypy")
    readme = (ROOT / "README.md").read_text()
    block = readme.split("```python\n", 1)[1].split("```", 1)[0]
    src = tmp_path / "snippet.py"
    src.write_text(block)
    r = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", str(src)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stdout + r.stderr


def test_interrupted_cli_exits_130_with_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import escooter_rs.cli.simulate as sim

    def interrupted(*a: object, **k: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(sim, "simulate", interrupted)
    assert main(["simulate", "--speed-kmh", "10"]) == 130
    assert capsys.readouterr().err.strip() == "escooter simulate: interrupted"


def test_internal_error_is_one_line_exit_1(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    import escooter_rs.cli.simulate as sim

    def broken(*a: object, **k: object) -> None:
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(sim, "simulate", broken)
    assert main(["simulate", "--speed-kmh", "10"]) == 1
    err = capsys.readouterr().err
    assert "internal error" in err and "please report" in err and "Traceback" not in err


def test_static_loads_are_statically_determinate() -> None:
    """Moment balance about the rear contact fixes the front load: F_f · wb = W · (x_G − x_r)."""
    m = es.preset("cano2024", rider_mass_kg=95)
    i = m.info()
    x_r = m.rear_wheel.x_m
    assert i.static_load_n[0] * m.wheelbase_m == pytest.approx(i.total_mass_kg * G * (i.total_cog_x_m - x_r), rel=1e-9)
    assert math.isclose(sum(i.static_load_n), i.total_mass_kg * G, rel_tol=1e-12)
