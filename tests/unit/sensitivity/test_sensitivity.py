"""Global sensitivity checked against known answers.

* the Ishigami function's analytic Sobol' indices, through the same code path as the model
  (a Study with ``evaluator = "ishigami"``: spec -> sampling -> evaluate_points -> SALib -> report);
* dummy parameters whose indices must be 0: a column the function ignores, and a model key path
  that cannot move the output (the handlebar sensor's position for the deck's a_w), on the
  spectral and the Monte-Carlo paths; common random numbers make the latter exact;
* independent noise (no common random numbers) *does* masquerade as sensitivity: the check above
  can fail;
* the MC error (bootstrap over realisations) against the actual spread of the indices over
  independent sets of realisations;
* spectral and Monte-Carlo paths agreeing on a linear (bilateral) model;
* a speed distribution combining a_w as the ride's RMS; a linearised study stating what it assumes.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.errors import ParameterError
from escooter_rs.sensitivity import (
    FunctionEvaluator,
    MorrisSettings,
    Parameter,
    ParameterSpace,
    PointFailure,
    SobolSettings,
    Study,
    ishigami_indices,
    morris_screening,
    parse_output,
    sobol_indices,
    study_from_dict,
)
from escooter_rs.sweep.design import seed001_road
from escooter_rs.sweep.spectral import LinearisationWarning, spectral_a_w
from reference.paths import ROOT

pytest.importorskip("SALib")

PI = math.pi


def ishigami_study(dummy: bool = True) -> Study:
    names = ["x1", "x2", "x3"] + (["x4"] if dummy else [])
    return Study(
        ParameterSpace(tuple(Parameter(n, -PI, PI) for n in names)),
        outputs=(parse_output("deck_az.a_w_ms2"),),
        evaluator="ishigami",
    )


def test_ishigami_indices_match_the_analytic_values_through_the_model_code_path() -> None:
    exact = ishigami_indices()
    r = es.sensitivity_analysis(ishigami_study(), settings=SobolSettings(n_base=4096, bootstrap=100))
    assert r.outputs == ("ishigami.f",) and r.n_evaluations == 4096 * 6
    for which in ("S1", "ST"):
        est = getattr(r, which)[0, 0]
        h = r.half_width(which)[0, 0]
        for p, name in enumerate(("x1", "x2", "x3")):
            # Within its stated interval (with a margin for the 5 % of misses) and close in absolute terms.
            assert abs(est[p] - exact[which][name]) <= max(1.5 * h[p], 0.01), (
                which,
                name,
                est[p],
                exact[which][name],
                h[p],
            )
            assert abs(est[p] - exact[which][name]) < 0.04
        # The dummy column: the function ignores it, so A and A_B^4 give identical outputs.
        assert est[3] == 0.0 and h[3] == 0.0
    # x3 acts only through its interaction with x1: S1 ≈ 0, ST ≈ 0.244.
    assert r.S1[0, 0, 2] < 0.03 < 0.2 < r.ST[0, 0, 2]


def test_ishigami_through_the_toml_spec_and_the_command_line(tmp_path) -> None:
    spec = tmp_path / "ishigami.toml"
    spec.write_text(
        '[study]\nevaluator = "ishigami"\n[parameters]\nx1 = [-3.141592653589793, 3.141592653589793]\n'
        "x2 = [-3.141592653589793, 3.141592653589793]\n"
        "x3 = [-3.141592653589793, 3.141592653589793]\ndummy = [0, 1]\n[sobol]\nn_base = 2048\nbootstrap = 50\n"
    )
    from escooter_rs.cli.main import main

    out = tmp_path / "out"
    assert (
        main(["-q", "sensitivity", str(spec), "--out", str(out), "--no-plots", "--json", str(tmp_path / "s.json")]) == 0
    )
    import json

    doc = json.loads((tmp_path / "s.json").read_text())
    params = doc["indices"][0]["parameters"]
    exact = ishigami_indices()
    for name in ("x1", "x2", "x3"):
        assert abs(params[name]["ST"]["estimate"] - exact["ST"][name]) < 0.05
        assert abs(params[name]["S1"]["estimate"] - exact["S1"][name]) < 0.05
    assert params["dummy"]["ST"]["estimate"] == 0.0
    assert doc["tables_format"] in ("parquet", "csv")
    assert (out / f"indices.{doc['tables_format']}").exists() and (out / "summary.json").exists()


def test_morris_ranks_the_ishigami_inputs_and_gives_the_dummy_nothing() -> None:
    r = morris_screening(
        FunctionEvaluator(es.sensitivity.ishigami, ("x1", "x2", "x3", "x4")),
        ishigami_study().space,
        MorrisSettings(trajectories=40, levels=4),
    )
    mu = r.mu_star[0, 0]
    assert mu[3] == 0.0 and r.sigma[0, 0, 3] == 0.0
    assert min(mu[:3]) > 1.0  # every real input moves f by order 1 per unit of its range
    # x3 acts only with x1 (b x3⁴ sin x1): its effects change sign with x1, so σ is comparable to μ*.
    assert r.sigma[0, 0, 2] > 0.5 * mu[2]
    assert r.n_evaluations == 40 * 5


def small_road(**kw):
    return seed001_road(n_sines=256, convention="paper", **kw)


def model_study(method: str, contact: str = "bilateral", **kw) -> Study:
    space = ParameterSpace(
        (
            Parameter("tire_front.k_n_per_m", 8e4, 2e5),
            Parameter("frame_mass_kg", 3.5, 14.0),
            Parameter("handlebar.x_m", 0.3, 0.6),
        )
    )
    defaults = dict(
        base=es.preset("cano2024", contact=contact),
        road=small_road(),
        speeds_kmh=(25.0,),
        method=method,
        outputs=(parse_output("deck_az.a_w_ms2"),),
        n_realisations=6,
        length_m=60.0,
        batch_points=64,
    )
    defaults.update(kw)
    return Study(space, **defaults)


def test_a_parameter_that_cannot_move_the_output_gets_zero_indices_on_both_paths() -> None:
    """The handlebar sensor's position does not change the deck's a_w (no handlebar flex): its
    indices are 0 exactly, on the spectral path and, thanks to common random numbers, by Monte Carlo."""
    for method in ("spectral", "mc"):
        r = es.sensitivity_analysis(
            model_study(method), settings=SobolSettings(n_base=16, bootstrap=20, mc_bootstrap=20)
        )
        assert r.S1[0, 0, 2] == 0.0 and r.ST[0, 0, 2] == 0.0, method
        assert r.half_width("ST")[0, 0, 2] == 0.0, method
        # ... while the tyre stiffness does matter.
        assert r.ST[0, 0, 0] > 0.05, method


def test_independent_noise_would_masquerade_as_sensitivity_common_random_numbers_do_not() -> None:
    """The same estimator on f(x) = x1 + noise: noise drawn independently at every point gives the
    unused x2 a total index ≈ σ²/V > 0; noise common to all points (the engine's common random
    numbers: realisation r is the same road everywhere) gives exactly 0."""
    rng = np.random.default_rng(7)
    R, sigma = 8, 0.3
    common = rng.normal(size=R)

    def independent(x, names):
        return (x[:, 0][:, None] + sigma * rng.normal(size=(len(x), R)))[:, None, :]

    def crn(x, names):
        return (x[:, 0][:, None] * (1 + sigma * common[None, :]))[:, None, :]

    space = ParameterSpace((Parameter("x1", 0.0, 1.0), Parameter("x2", 0.0, 1.0)))
    s = SobolSettings(n_base=1024, bootstrap=50, mc_bootstrap=30)
    bad = sobol_indices(FunctionEvaluator(independent, space.names, is_expectation=False, key="indep"), space, s)
    good = sobol_indices(FunctionEvaluator(crn, space.names, is_expectation=False, key="crn"), space, s)
    noise_share = sigma**2 / R / (1 / 12 + sigma**2 / R)
    assert bad.ST[0, 0, 1] > 0.5 * noise_share > 0.05
    assert good.ST[0, 0, 1] == 0.0 and good.S1[0, 0, 1] == 0.0
    assert abs(good.ST[0, 0, 0] - 1.0) < 0.05


def test_the_stated_mc_error_matches_the_spread_over_independent_realisation_sets() -> None:
    """y(x, r) = x1 + x2 (1 + s ε_r): the index of x2 in the mean over R realisations depends on the
    mean of ε; the bootstrap over realisations must state that spread (within a factor 2)."""
    space = ParameterSpace((Parameter("x1", 0.0, 1.0), Parameter("x2", 0.0, 1.0)))
    R, s_ = 6, 0.8
    estimates, stated = [], []
    for seed in range(12):
        eps = np.random.default_rng(100 + seed).normal(size=R)

        def f(x, names, eps=eps):
            return (x[:, 0][:, None] + x[:, 1][:, None] * (1 + s_ * eps[None, :]))[:, None, :]

        r = sobol_indices(
            FunctionEvaluator(f, space.names, is_expectation=False, key=f"mc{seed}"),
            space,
            SobolSettings(n_base=512, bootstrap=20, mc_bootstrap=60, seed=seed + 1),
        )
        estimates.append(r.ST[0, 0, 1])
        stated.append(r.ST_mc[0, 0, 1] / 1.96)
    actual = float(np.std(estimates, ddof=1))
    assert 0.5 < float(np.median(stated)) / actual < 2.0, (np.median(stated), actual)


def test_spectral_and_monte_carlo_paths_agree_on_a_linear_model() -> None:
    settings = SobolSettings(n_base=32, bootstrap=50, mc_bootstrap=30)
    spec = es.sensitivity_analysis(model_study("spectral"), settings=settings)
    mc = es.sensitivity_analysis(model_study("mc", n_realisations=8, length_m=150.0, settle_s=1.0), settings=settings)
    # Same sample (same Sobol' seed), so the outputs compare point by point ...
    a_spec, a_mc = spec.evaluation.values[:, 0, 0], mc.evaluation.values[:, 0, 0]
    assert np.max(np.abs(a_mc / a_spec - 1)) < 0.08
    assert np.corrcoef(a_spec, a_mc)[0, 1] > 0.99
    # ... and so do the indices, within the MC error stated plus a small sampling margin.
    for which in ("S1", "ST"):
        d = np.abs(getattr(spec, which)[0, 0] - getattr(mc, which)[0, 0])
        assert np.all(d <= np.nan_to_num(getattr(mc, f"{which}_mc")[0, 0]) + 0.05), (which, d)
    assert np.all(np.isnan(spec.S1_mc)) and np.all(np.isfinite(mc.S1_mc))


def test_speed_distribution_combines_a_w_as_the_rides_rms() -> None:
    st = Study(
        ParameterSpace((Parameter("frame_mass_kg", 4.0, 12.0),)),
        base=es.preset("cano2024", contact="bilateral"),
        road=small_road(),
        speeds_kmh=(10.0, 25.0),
        speed_weights=(3.0, 1.0),
        method="spectral",
        outputs=(parse_output("deck_az.a_w_ms2"),),
    )
    ev = es.sensitivity.make_evaluator(st).evaluate(np.array([[5.0]]))
    m = es.preset("cano2024", contact="bilateral").replace(frame=dataclass_replace_mass(5.0))
    a10 = spectral_a_w(m, st.road, 10.0, channels=["deck_az"])["deck_az"]
    a25 = spectral_a_w(m, st.road, 25.0, channels=["deck_az"])["deck_az"]
    assert ev.labels == ("10", "25", "weighted")
    assert ev.values[0, 0, 0] == pytest.approx(a10, rel=1e-12) and ev.values[0, 1, 0] == pytest.approx(a25, rel=1e-12)
    assert ev.values[0, 2, 0] == pytest.approx(math.sqrt(0.75 * a10**2 + 0.25 * a25**2), rel=1e-12)


def dataclass_replace_mass(mass: float):
    import dataclasses

    return dataclasses.replace(es.preset("cano2024").frame, mass_kg=mass)


def test_linearised_study_of_a_nonlinear_model_says_what_it_assumes_and_spectral_is_refused() -> None:
    st = model_study("spectral", contact="unilateral")
    with pytest.raises(ParameterError, match="study.method.*linearised"):
        es.sensitivity_analysis(st, settings=SobolSettings(n_base=8, bootstrap=10))
    rough = model_study(
        "linearised",
        contact="unilateral",
        road=small_road(phi0_m3=3e-5),
        outputs=(parse_output("deck_az.a_w_ms2"), parse_output("front.contact_loss_share")),
    )
    with pytest.warns(LinearisationWarning, match="leaves the road"):
        r = es.sensitivity_analysis(rough, settings=SobolSettings(n_base=8, bootstrap=10))
    assert r.notes["method"] == "linearised" and "unilateral" in r.notes["assumptions"]
    lo, hi = r.notes["liftoff_probability_range"]["25 km/h front"]
    assert 0 < lo <= hi < 1 and r.notes["liftoff_probability_max"] >= hi
    # The contact-loss output on this path is that Gaussian probability.
    assert np.nanmax(r.evaluation.values[:, 0, 1]) == pytest.approx(np.nanmax(r.evaluation.liftoff[:, 0, 0]))


def test_spec_errors_name_the_key_path() -> None:
    base = {"study": {"preset": "cano2024", "speeds_kmh": [25]}, "parameters": {"frame_mass_kg": [3.5, 14.0]}}

    def refused(change, match):
        spec = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
        for section, d in change.items():
            spec[section] = {**spec.get(section, {}), **d} if isinstance(d, dict) else d
        with pytest.raises(ParameterError, match=match):
            study_from_dict(spec)

    refused({"parameters": {"frame_mass_kg": [14.0, 3.5]}}, "low = 14 must be below high")
    refused({"parameters": {"tire_front.k_typo": [1.0, 2.0]}}, "tire_front.k_typo")
    refused({"parameters": {"frame_mass_kg": {"low": 1.0}}}, "parameters.frame_mass_kg")
    refused({"study": {"method": "spectral", "outputs": ["deck_az.vdv_ms175"]}}, "needs the time history")
    refused({"study": {"outputs": ["deck_az.a_w"]}}, r"study.outputs\[0\]")
    refused({"study": {"speed_weights": [1, 2]}}, "speed_weights")
    refused({"study": {"colour": "red"}}, "study.colour")
    refused({"sobol": {"n_base": 100}}, "power of 2")
    refused({"morris": {"levels": 3}}, "morris.levels")
    refused({"nonsense": {}}, "unknown section")


def test_an_impossible_point_in_the_box_is_refused_with_its_values() -> None:
    space = ParameterSpace(
        (
            Parameter("frame_mass_kg", 3.5, 14.0),
            Parameter("frame_cog_z_m", 0.086, 0.258),
            Parameter("frame_iyy_origin_kgm2", 0.2, 2.0),
        )
    )
    st = Study(
        space, base=es.preset("cano2024", contact="bilateral"), road=small_road(), speeds_kmh=(25.0,), method="spectral"
    )
    with pytest.raises(PointFailure, match=r"frame_iyy_origin_kgm2 = .*must be >= m \(x² \+ z²\).*frame_iyy_cog_kgm2"):
        es.sensitivity_analysis(st, settings=SobolSettings(n_base=8, bootstrap=10))


def test_discrete_pressure_levels_are_a_parameter_like_any_other() -> None:
    space = ParameterSpace((Parameter("pressure_bar", levels=(1.5, 2.0, 2.5)), Parameter("rider_mass_kg", 50.0, 110.0)))
    st = Study(
        space,
        base=es.preset("seed000", contact="bilateral"),
        road=small_road(),
        speeds_kmh=(20.0,),
        method="linearised",
        outputs=(parse_output("front.dlc"),),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = es.sensitivity_analysis(st, settings=SobolSettings(n_base=16, bootstrap=20))
    assert set(np.unique(r.samples[:, 0])) == {1.5, 2.0, 2.5}
    assert np.all(np.isfinite(r.ST)) and r.ST[0, 0].sum() > 0.5


def test_eq13_evaluator_is_seed001s_regression_on_the_frame_driver_solid() -> None:
    """At Table 9's reference frame eq. 13 gives 3.194 m/s² at 25 km/h (docs/sweeps.md); the
    evaluator reaches it from the frame's own parameters through eqs. 2-5."""
    spec = {
        "study": {"evaluator": "eq13", "speeds_kmh": [25]},
        "parameters": {
            "frame_mass_kg": [3.48, 13.92],
            "frame_cog_x_m": [0.0385, 0.1155],
            "frame_cog_z_m": [0.086, 0.258],
            "frame_iyy_origin_kgm2": [0.677, 2.031],
        },
    }
    st, _ = study_from_dict(spec)
    ev = es.sensitivity.make_evaluator(st).evaluate(
        np.array([[6.961, 0.077, 0.172, 1.354], [13.92, 0.1155, 0.258, 0.677]])
    )
    assert ev.values[0, 0, 0] == pytest.approx(3.194, abs=5e-4)
    assert ev.errors[0] is None and "negative" in ev.errors[1]  # an impossible frame fails, as in the model
    with pytest.raises(ParameterError, match="frame's mass geometry only"):
        study_from_dict({"study": {"evaluator": "eq13"}, "parameters": {"rider_mass_kg": [50, 100]}})


def test_time_history_figures_by_monte_carlo_and_their_ride_combination() -> None:
    """VDV and MTVV need method mc; over a speed distribution VDV adds as a fourth-power dose
    (T = Σ w_s T_s) and MTVV takes the worst speed, per realisation."""
    outs = (
        parse_output("deck_az.vdv_ms175"),
        parse_output("handlebar_az.mtvv_ms2"),
        parse_output("rear.contact_loss_share"),
    )
    st = Study(
        ParameterSpace((Parameter("frame_mass_kg", 4.0, 12.0),)),
        base=es.preset("cano2024"),
        road=small_road(),
        speeds_kmh=(10.0, 25.0),
        speed_weights=(1.0, 1.0),
        method="mc",
        n_realisations=3,
        length_m=30.0,
        outputs=outs,
    )
    ev = es.sensitivity.make_evaluator(st).evaluate(np.array([[6.0]]))
    runs = ev.runs[0]  # (conditions, outputs, R)
    t = np.array([30.0 / (10 / 3.6), 30.0 / (25 / 3.6)])
    T = 0.5 * t.sum()
    vdv = (0.5 * runs[0, 0] ** 4 * T / t[0] + 0.5 * runs[1, 0] ** 4 * T / t[1]) ** 0.25
    np.testing.assert_allclose(runs[2, 0], vdv, rtol=1e-12)
    np.testing.assert_array_equal(runs[2, 1], np.maximum(runs[0, 1], runs[1, 1]))
    np.testing.assert_allclose(runs[2, 2], 0.5 * (runs[0, 2] + runs[1, 2]), rtol=1e-12)
    # The per-speed figures are the engine's own for that model and those roads.
    mc = es.monte_carlo(
        es.preset("cano2024").replace(frame=dataclass_replace_mass(6.0)),
        st.road,
        speeds_kmh=[10.0, 25.0],
        n_realisations=3,
        seed=1,
        length_m=30.0,
        progress=False,
    )
    np.testing.assert_array_equal(runs[:2, 0], mc.comfort["deck_az"]["vdv_ms175"][0])


def test_report_writes_tables_plots_and_falls_back_to_csv(tmp_path, monkeypatch) -> None:
    pytest.importorskip("matplotlib")
    from escooter_rs.sensitivity import report

    r = es.sensitivity_analysis(ishigami_study(dummy=False), settings=SobolSettings(n_base=64, bootstrap=20))
    doc = report.write_sensitivity(r, tmp_path / "a")
    assert (tmp_path / "a" / "indices_ishigami.f.png").exists() and (
        tmp_path / "a" / "response_ishigami.f.png"
    ).exists()
    import pandas as pd

    if doc["tables_format"] == "parquet":
        back = pd.read_parquet(tmp_path / "a" / "indices.parquet")
        np.testing.assert_array_equal(back.ST.to_numpy(), r.ST[0, 0])
    monkeypatch.setattr(report, "table_format", lambda: "csv")
    doc = report.write_sensitivity(r, tmp_path / "b", plots=False)
    assert (
        doc["tables_format"] == "csv"
        and (tmp_path / "b" / "indices.csv").exists()
        and (tmp_path / "b" / "samples.csv").exists()
    )
    np.testing.assert_allclose(pd.read_csv(tmp_path / "b" / "indices.csv").ST.to_numpy(), r.ST[0, 0], rtol=1e-12)


def test_no_matplotlib_means_no_plots_and_a_message(tmp_path, monkeypatch, caplog) -> None:
    from escooter_rs import _extras
    from escooter_rs.errors import MissingDependencyError
    from escooter_rs.sensitivity import report

    real = _extras.require

    def fake(module, what):
        if module == "matplotlib":
            raise MissingDependencyError(
                f"{what}: needs the optional package matplotlib; install it with: pip install 'escooter_rs[plot]'",
                "matplotlib",
                "plot",
            )
        return real(module, what)

    monkeypatch.setattr(_extras, "require", fake)
    r = es.sensitivity_analysis(ishigami_study(dummy=False), settings=SobolSettings(n_base=16, bootstrap=10))
    with caplog.at_level("WARNING"):
        report.write_sensitivity(r, tmp_path)
    assert "no plots" in caplog.text and "escooter_rs[plot]" in caplog.text
    assert not list(tmp_path.glob("*.png")) and (tmp_path / "summary.json").exists()


def test_command_line_options_are_named_in_errors(capsys) -> None:
    from escooter_rs.cli.main import main

    ex = ROOT / "python" / "escooter_rs" / "examples"
    assert main(["sensitivity", str(ex / "seed001_sensitivity.toml"), "--out", "never", "--samples", "100"]) == 2
    err = capsys.readouterr().err
    assert "invalid --samples = 100" in err and "64 or 128" in err  # the nearest powers of 2
    assert main(["sensitivity", str(ex / "seed001_sensitivity.toml"), "--out", "never", "--realisations", "1"]) == 2
    assert "invalid --realisations = 1" in capsys.readouterr().err
    assert (
        main(["optimise", str(ex / "seed001_optimise.toml"), "--out", "never", "--reevaluate-realisations", "1"]) == 2
    )
    assert "invalid --reevaluate-realisations = 1" in capsys.readouterr().err
