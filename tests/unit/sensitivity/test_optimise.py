"""Constrained optimisation against independent answers: a brute-force grid of the same
objective and constraint, the static load split against the lever rule, the re-evaluation's
improvement against a direct Monte Carlo of the two designs on the same roads, the Pareto filter
against a quadratic-time definition, and the command line on a small spec."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import escooter_rs as es
from escooter_rs.errors import ParameterError
from escooter_rs.sensitivity import (
    ModelEvaluator,
    Parameter,
    ParameterSpace,
    Study,
    evaluate_points,
    optimise,
    pareto_mask,
    parse_output,
    problem_from_dict,
)
from escooter_rs.sensitivity.problem import quantity
from escooter_rs.sweep.design import apply_factors, seed001_road

pytest.importorskip("scipy")


def study(**kw) -> Study:
    space = ParameterSpace(
        (Parameter("tire_front.k_n_per_m", 6e4, 2e5), Parameter("tire_front.c_ns_per_m", 100.0, 1500.0))
    )
    d = dict(
        base=es.preset("cano2024", contact="bilateral"),
        road=seed001_road(n_sines=256, convention="paper"),
        speeds_kmh=(25.0,),
        method="spectral",
        outputs=(parse_output("deck_az.a_w_ms2"), parse_output("front.dlc")),
        length_m=60.0,
        batch_points=512,
    )
    d.update(kw)
    return Study(space, **d)


def problem(st: Study, dlc_max: float, **rest):
    spec = {
        "objective": {"output": "deck_az.a_w_ms2", "speed": 25},
        "constraints": [{"output": "front.dlc", "speed": 25, "max": dlc_max}],
        "optimiser": {"maxiter": 25, "popsize": 10, "seed": 3},
        "reevaluate": {"n_realisations": 6},
    }
    spec.update(rest)
    return problem_from_dict(spec, st)


def test_constrained_optimum_matches_a_brute_force_grid() -> None:
    st = study()
    grid_k, grid_c = np.meshgrid(np.linspace(6e4, 2e5, 29), np.linspace(100.0, 1500.0, 29))
    X = np.column_stack([grid_k.ravel(), grid_c.ravel()])
    ev = evaluate_points(ModelEvaluator(st), X)
    a, dlc = ev.values[:, 0, 0], ev.values[:, 0, 1]
    dlc_max = float(np.quantile(dlc, 0.3))  # binding: the unconstrained minimum violates it
    assert dlc[np.argmin(a)] > dlc_max
    feasible = dlc <= dlc_max
    grid_best = float(a[feasible].min())
    r = optimise(st, problem(st, dlc_max))
    assert r.feasible
    assert r.constraint_values[f"front.dlc at 25 km/h <= {dlc_max:g}"] <= dlc_max * (1 + 1e-9)
    # As good as the grid's best feasible point (up to the grid's resolution), and not absurdly better.
    assert grid_best * 0.97 <= r.objective_value <= grid_best * 1.005
    # The optimum lies on the constraint (the grid says it binds).
    assert r.constraint_values[f"front.dlc at 25 km/h <= {dlc_max:g}"] == pytest.approx(dlc_max, rel=0.02)


def test_reevaluation_is_a_paired_monte_carlo_of_the_two_designs_on_fresh_roads() -> None:
    st = study(method="mc", n_realisations=4, length_m=40.0, outputs=(parse_output("deck_az.a_w_ms2"),))
    pr = problem_from_dict(
        {
            "objective": {"output": "deck_az.a_w_ms2"},
            "optimiser": {"maxiter": 3, "popsize": 5, "seed": 1, "polish": False},
            "reevaluate": {"n_realisations": 10},
        },
        st,
    )
    r = optimise(st, pr)
    ref_model = apply_factors(st.base, r.reference)
    opt_model = apply_factors(st.base, r.optimum)
    # Independently: both designs on realisations 4..13 (the optimisation used 0..3) of the same seed.
    mc = es.monte_carlo(
        [ref_model, opt_model],
        st.road,
        speeds_kmh=[25.0],
        n_realisations=10,
        seed=st.seed,
        realisation_offset=4,
        length_m=40.0,
        channels=["deck_az"],
        progress=False,
    )
    a = mc.comfort["deck_az"]["a_w_ms2"][:, 0, :]
    imp = 100 * (a[0] - a[1]) / a[0]
    got = r.improvement()
    assert got["improvement_pct"] == pytest.approx(imp.mean(), rel=1e-9)
    assert got["mean"] == pytest.approx(a[1].mean(), rel=1e-12) and got["reference_mean"] == pytest.approx(
        a[0].mean(), rel=1e-12
    )
    # Common random numbers: the paired difference's interval is narrower than that of two independent means.
    row = r.reevaluation[(r.reevaluation.design == "optimum")].iloc[0]
    unpaired = np.hypot(row.ci95_hi - row.ci95_lo, row.reference_ci95_hi - row.reference_ci95_lo)
    assert row.difference_ci95_hi - row.difference_ci95_lo < 0.8 * unpaired
    assert row.difference == pytest.approx(a[1].mean() - a[0].mean(), rel=1e-9)
    assert "indices 4..13" in r.notes["reevaluation"]


def test_static_load_split_constraint_is_the_lever_rule() -> None:
    base = es.preset("cano2024")
    for x in (0.35, 0.45, 0.5):
        m = apply_factors(base, {"front_wheel.x_m": x})
        parts = [
            (base.frame.mass_kg, base.frame.cog_x_m),
            (base.rider.mass_kg, base.rider.cog_x_m),
            (base.front_wheel.mass_kg, x),
            (base.rear_wheel.mass_kg, base.rear_wheel.x_m),
        ]
        mass = sum(p[0] for p in parts)
        x_g = sum(p[0] * p[1] for p in parts) / mass
        lever = (x_g - base.rear_wheel.x_m) / (x - base.rear_wheel.x_m)
        assert quantity(m, "static_load_front_share") == pytest.approx(lever, rel=1e-9)
        assert quantity(m, "wheelbase_m") == pytest.approx(x - base.rear_wheel.x_m)
        assert quantity(m, "front_wheel.x_m") == x


def test_infeasible_geometry_is_avoided_not_fatal() -> None:
    space = ParameterSpace((Parameter("frame_mass_kg", 3.5, 14.0), Parameter("frame_iyy_origin_kgm2", 0.2, 2.0)))
    st = study()
    st = dataclasses.replace(st, space=space)
    r = optimise(
        st,
        problem_from_dict(
            {
                "objective": {"output": "deck_az.a_w_ms2"},
                "optimiser": {"maxiter": 5, "popsize": 6, "seed": 2},
                "reevaluate": {"n_realisations": 3},
            },
            st,
        ),
    )
    assert r.feasible
    f = base_frame = st.base.frame
    del base_frame
    assert r.optimum["frame_iyy_origin_kgm2"] >= r.optimum["frame_mass_kg"] * (f.cog_x_m**2 + f.cog_z_m**2)
    assert not r.history.valid.all()  # the optimiser did meet impossible frames


def test_pareto_mask_is_the_definition() -> None:
    rng = np.random.default_rng(0)
    f = rng.random((200, 2))
    f[5] = np.nan
    m = pareto_mask(f)
    for i in range(len(f)):
        if not np.all(np.isfinite(f[i])):
            assert not m[i]
            continue
        dominated = any(
            np.all(f[j] <= f[i]) and np.any(f[j] < f[i]) for j in range(len(f)) if j != i and np.all(np.isfinite(f[j]))
        )
        assert m[i] == (not dominated)


def test_pareto_front_trades_comfort_against_road_holding() -> None:
    st = study()
    pr = problem(
        st,
        10.0,
        pareto={
            "objectives": [{"output": "deck_az.a_w_ms2", "speed": 25}, {"output": "front.dlc", "speed": 25}],
            "points": 4,
        },
        optimiser={"maxiter": 12, "popsize": 8, "seed": 1},
    )
    r = optimise(st, pr)
    pf = r.pareto
    assert len(pf) == 4
    # Along the front, comfort gets worse as road holding improves (f1 up, f2 down).
    assert np.all(np.diff(pf.f2) < 1e-9) and pf.f1.iloc[-1] > pf.f1.iloc[0] and pf.f2.iloc[-1] < pf.f2.iloc[0]
    # Its points are not dominated by anything the optimiser evaluated (to rounding).
    h = r.history
    for _, row in pf.iterrows():
        better = (
            (h["deck_az.a_w_ms2 at 25 km/h"] < row.f1 * (1 - 1e-3))
            & (h["front.dlc at 25 km/h"] < row.f2 * (1 - 1e-3))
            & h.valid
        )
        assert not better.any()
    # Re-evaluated by Monte Carlo (bilateral linear model: the spectral values are its expectation).
    assert np.all(np.abs(pf.f1_mc_mean / pf.f1 - 1) < 0.1)


def test_problem_errors_name_the_key_path() -> None:
    st = study()
    bad = [
        ({"constraints": []}, "no \\[objective\\]"),
        ({"objective": {"output": "rear.dlc"}}, "objective.output"),
        ({"objective": {"output": "front.dlc", "speed": 30}}, "objective.speed"),
        (
            {"objective": {"output": "front.dlc"}, "constraints": [{"output": "front.dlc", "max": "x"}]},
            r"constraints\[0\].max",
        ),
        (
            {"objective": {"output": "front.dlc"}, "constraints": [{"quantity": "colour", "max": 1}]},
            r"constraints\[0\].quantity",
        ),
        ({"objective": {"output": "front.dlc"}, "constraints": [{"quantity": "wheelbase_m"}]}, "bounds nothing"),
        ({"objective": {"output": "front.dlc"}, "optimiser": {"popsize": 2}}, "optimiser.popsize"),
        (
            {"objective": {"output": "front.dlc"}, "pareto": {"objectives": [{"output": "front.dlc"}]}},
            "pareto.objectives",
        ),
    ]
    for spec, match in bad:
        with pytest.raises(ParameterError, match=match):
            problem_from_dict(spec, st)


def test_optimise_command_on_a_small_spec(tmp_path) -> None:
    spec = tmp_path / "opt.toml"
    spec.write_text(
        '[study]\npreset = "cano2024"\ncontact = "bilateral"\nmethod = "spectral"\nspeeds_kmh = [15, '
        '25]\nspeed_weights = [1, 1]\nlength_m = 40.0\noutputs = ["deck_az.a_w_ms2", "front.dlc"]\n[road]\nphi0_m3 '
        '= 2e-6\nn_sines = 128\nconvention = "paper"\n[parameters]\n"tire_front.c_ns_per_m" = [100, '
        '1000]\n"front_wheel.x_m" = [0.35, 0.5]\n[objective]\noutput = "deck_az.a_w_ms2"\n[[constraints]]\nquantity '
        '= "static_load_front_share"\nmin = 0.5\n[pareto]\nobjectives = [{output = "deck_az.a_w_ms2"}, {output = '
        '"front.dlc"}]\npoints = 3\n[optimiser]\nmaxiter = 4\npopsize = 5\n[reevaluate]\nn_realisations = 3\n'
    )
    from escooter_rs.cli.main import main

    out = tmp_path / "o"
    assert main(["-q", "optimise", str(spec), "--out", str(out), "--no-plots", "--json", str(tmp_path / "o.json")]) == 0
    doc = json.loads((tmp_path / "o.json").read_text())
    assert doc["feasible"] and doc["constraint_values"]["0.5 <= static_load_front_share"] >= 0.5
    imp = doc["improvement"]
    assert imp["improvement_ci95_lo"] <= imp["improvement_pct"] <= imp["improvement_ci95_hi"]
    assert len(doc["pareto"]) == 3 and (out / "optimum.json").exists()
    assert main(["-q", "optimise", str(spec), "--out", str(out), "--maxiter", "0"]) == 2
