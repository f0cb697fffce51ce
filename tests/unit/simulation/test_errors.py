"""Bad input gets a clear exception naming the parameter; no panic escapes."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import escooter_rs as es


def base() -> es.ScooterModel:
    return es.preset("cano2024")


@pytest.mark.parametrize(
    "change, parameter",
    [
        (lambda m: m.replace(frame=es.RigidPart(-1.0, 0.0, 0.1, 1.0)), "frame.mass_kg"),
        (lambda m: m.replace(frame=es.RigidPart(0.0, 0.0, 0.1, 1.0)), "frame.mass_kg"),
        (lambda m: m.replace(tire_front=es.Tire("linear", 100.0, k_n_per_m=-5.0)), "tire_front.k_n_per_m"),
        (lambda m: m.replace(tire_rear=es.Tire("linear", -1.0, k_n_per_m=1e5)), "tire_rear.c_ns_per_m"),
        (
            lambda m: m.replace(tire_rear=es.Tire("quadratic", 100.0, a1_n_per_m=0.0, a2_n_per_m2=1e6)),
            "tire_rear.a1_n_per_m",
        ),
        (lambda m: m.replace(front_wheel=es.Wheel(3.6, -0.5, 0.06)), "front_wheel.x_m"),
        (lambda m: m.replace(rider=es.RigidPart(71.0, 0.0, 0.7, -2.0)), "rider.iyy_cog_kgm2"),
    ],
)
def test_invalid_model_parameters_name_the_parameter(change, parameter: str) -> None:
    with pytest.raises(es.ParameterError) as e:
        es.simulate(change(base()), None, speed_kmh=10, duration_s=0.1)
    assert e.value.parameter == parameter
    assert parameter in str(e.value)


def test_nan_parameter_is_refused_in_python() -> None:
    with pytest.raises(es.ParameterError) as e:
        base().replace(frame=es.RigidPart(float("nan"), 0.0, 0.1, 1.0)).to_json()
    assert e.value.parameter == "frame.mass_kg"


@pytest.mark.parametrize(
    "kwargs, parameter",
    [
        ({"dt_s": 0.0}, "dt_s"),
        ({"dt_s": -1e-3}, "dt_s"),
        ({"dt_s": float("nan")}, "dt_s"),
        ({"speed_kmh": 0.0}, "speed_kmh"),
        ({"duration_s": -1.0}, "duration_s"),
        ({"output_dt_s": 1.5e-4}, "output_dt_s"),
        ({"initial_displacement": [0.0]}, "initial_displacement"),
    ],
)
def test_invalid_run_settings(kwargs: dict, parameter: str) -> None:
    args = {"speed_kmh": 10.0, "duration_s": 0.1, "dt_s": 1e-4, **kwargs}
    with pytest.raises(es.ParameterError) as e:
        es.simulate(base(), None, **args)
    assert e.value.parameter == parameter


def test_unstable_step_is_detected_before_running_and_a_step_suggested() -> None:
    info = base().info()
    with pytest.raises(es.ParameterError) as e:
        es.simulate(base(), None, speed_kmh=10, duration_s=1.0, dt_s=0.06, output_dt_s=None)
    assert e.value.parameter == "dt_s"
    suggested = float(re.search(r"use dt_s <= ([0-9.e+-]+)", str(e.value)).group(1))  # type: ignore[union-attr]
    assert suggested == pytest.approx(info.rk4_dt_suggest_s)
    # The suggested step runs.
    es.simulate(base(), None, speed_kmh=10, duration_s=1.0, dt_s=info.rk4_dt_suggest_s, output_dt_s=None)
    # The limit is the real RK4 limit: just below it runs, just above it is refused.
    es.simulate(base(), None, speed_kmh=10, duration_s=0.2, dt_s=0.99 * info.rk4_dt_limit_s, output_dt_s=None)
    with pytest.raises(es.ParameterError):
        es.simulate(base(), None, speed_kmh=10, duration_s=0.2, dt_s=1.01 * info.rk4_dt_limit_s, output_dt_s=None)


def test_unknown_preset_road_and_contact() -> None:
    with pytest.raises(es.ParameterError) as e:
        es.preset("vespa")
    assert e.value.parameter == "preset"
    with pytest.raises(es.ParameterError) as e:
        es.parse_road("moon:crater")
    assert e.value.parameter == "road"
    with pytest.raises(es.ParameterError):
        es.parse_road("obstacle:Z")
    with pytest.raises(es.ParameterError) as e:
        es.preset("cano2024", contact="sticky")  # type: ignore[arg-type]
    assert e.value.parameter == "contact"
    with pytest.raises(es.ParameterError) as e:
        es.preset("seed000", pressure_bar=3.0)
    assert e.value.parameter == "pressure_bar"


def test_profile_errors_name_file_and_row(tmp_path) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text("x_m,h_m\n0,0\n1,0.01\n1,0.02\n")
    with pytest.raises(es.RecordingFormatError) as e:
        es.read_profile_csv(bad)
    assert e.value.row == 4 and e.value.column == "x_m" and str(bad) in str(e.value)
    nan = tmp_path / "nan.csv"
    nan.write_text("x_m,h_m\n0,0\n1,nan\n")
    with pytest.raises(es.RecordingFormatError) as e:
        es.read_profile_csv(nan)
    assert e.value.row == 3 and e.value.column == "h_m"
    with pytest.raises(es.ParameterError):
        es.Profile(np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0]))


def test_road_that_does_not_cover_the_run_is_refused() -> None:
    """The error names what to change and the value that would do (the rear wheel is one wheelbase behind)."""
    p = es.Profile(np.array([0.0, 1.0, 2.0]), np.zeros(3))
    wb = base().wheelbase_m
    with pytest.raises(es.ParameterError) as e:
        es.simulate(base(), p, speed_kmh=10, duration_s=1.0)
    assert e.value.parameter == "front_start_x_m" and f"{wb:.4f}" in str(e.value)
    with pytest.raises(es.ParameterError) as e:
        es.simulate(base(), p, speed_kmh=10, duration_s=1.0, front_start_x_m=wb)
    assert e.value.parameter == "duration_s" and f"{(2.0 - wb) / (10 / 3.6):.4g}" in str(e.value)
    # The suggested values do run.
    es.simulate(base(), p, speed_kmh=10, duration_s=(2.0 - wb) / (10 / 3.6) * 0.999, front_start_x_m=wb)


finite = st.floats(allow_nan=True, allow_infinity=True, width=64)


@given(mass=finite, k=finite, c=finite, speed=finite, dt=finite, x=finite)
def test_garbage_in_gives_only_clean_exceptions(
    mass: float, k: float, c: float, speed: float, dt: float, x: float
) -> None:
    model = base().replace(frame=es.RigidPart(mass, 0.08, 0.17, 1.1), tire_front=es.Tire("linear", c, k_n_per_m=k))
    try:
        es.simulate(model, es.obstacle("B", x), speed_kmh=speed, duration_s=0.05, dt_s=dt, output_dt_s=None)
    except (es.EscooterError, ValueError, TypeError):
        pass
    except BaseException as e:  # a PanicException is a BaseException
        raise AssertionError(f"unexpected {type(e).__name__}: {e}") from e


def test_errors_are_value_errors_too() -> None:
    assert issubclass(es.ParameterError, ValueError) and issubclass(es.ParameterError, es.EscooterError)
    assert issubclass(es.IntegrationError, ArithmeticError)
    assert math.isfinite(base().info().rk4_dt_limit_s)


def test_failing_progress_callback_surfaces_as_its_own_exception() -> None:
    """A Python callback's error is raised as itself after the core stops (not an EscooterError wrapping text)."""

    class Boom(RuntimeError):
        pass

    calls = []

    def progress(done: int, total: int) -> None:
        calls.append(done)
        raise Boom(f"stop at {done} of {total}")

    road = es.Iso8608Road(road_class=None, phi0_m3=2e-6, n_sines=64, seed=1)
    with pytest.raises(Boom, match="stop at"):
        es.monte_carlo(
            es.preset("cano2024"),
            road,
            speeds_kmh=[10],
            n_realisations=8,
            length_m=5,
            chunk=2,
            progress=progress,
            n_threads=1,
        )
    assert len(calls) == 1, "the engine went on after the callback failed"


def test_names_that_cross_the_boundary_come_from_the_core() -> None:
    from escooter_rs import _core
    from escooter_rs.sweep.result import COMFORT_FIGURES, HOLDING_FIGURES, WHEELS

    assert (
        es.SENSOR_CHANNELS == tuple(_core.SENSOR_CHANNELS) == ("front_hub_az", "rear_hub_az", "deck_az", "handlebar_az")
    )
    assert COMFORT_FIGURES == tuple(_core.COMFORT_FIGURES) and "a_w_ms2" in COMFORT_FIGURES
    assert HOLDING_FIGURES == tuple(_core.HOLDING_FIGURES) and WHEELS == ("front", "rear")
    assert es.WEIGHTINGS == tuple(_core.WEIGHTINGS) and "Wk" in es.WEIGHTINGS
    # What a run reports uses the same names.
    run = es.simulate(es.preset("cano2024"), None, speed_kmh=10, duration_s=0.01)
    assert set(es.SENSOR_CHANNELS) <= set(run.channels)
