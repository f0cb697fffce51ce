//! Road bindings (ISO 8608 random roads, obstacles, enveloping). No physics
//! here: parse, borrow arrays, run the core detached, return numpy arrays.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use escooter::model::params::TireLaw;
use escooter::model::presets::seed000_tire_law;
use escooter::model::{CompiledModel, ScooterModel};
use escooter::road::batch::{height_slope_many, map_chunks, sample_many};
use escooter::road::envelope::{envelope_heights, envelope_heights_at_step, measured_envelope, seed000_bench_wheel_load_n, EnvelopeTire};
use escooter::road::enveloped::{EnvelopeSpec, EnvelopedRoad};
use escooter::road::fast_eval::GridSpec;
use escooter::road::iso8608::{class_gd_n0_m3, classify_gd_n0, gd_n0_from_phi0, phi0_from_gd_n0, ClassValue};
use escooter::road::Iso8608Spec;

use crate::convert::{composite_road, from_json, vec_from_array};
use crate::enter::run_detached;
use crate::errors::{BindingError, ParameterError};

type Pair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);
type Pair2<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

fn bad(parameter: &str, value: impl ToString, allowed: &str) -> PyErr {
    let value = value.to_string();
    ParameterError::new_err((
        format!("invalid parameter `{parameter}` = {value}: must be {allowed}"),
        parameter.to_string(),
        value,
        allowed.to_string(),
    ))
}

fn class_value(v: &str) -> PyResult<ClassValue> {
    match v {
        "lower" => Ok(ClassValue::Lower),
        "mean" => Ok(ClassValue::Mean),
        "upper" => Ok(ClassValue::Upper),
        other => Err(bad("class_value", other, "lower | mean | upper")),
    }
}

/// Gd(n0), m³, of an ISO 8608 class.
#[pyfunction(name = "iso8608_class_gd_n0")]
#[pyo3(signature = (road_class, class_value = "mean"))]
fn class_gd_py(road_class: &str, class_value: &str) -> PyResult<f64> {
    let v = self::class_value(class_value)?;
    Ok(class_gd_n0_m3(road_class, v).map_err(BindingError)?)
}

/// Φ(Ω0 = 1 rad/m), m³, from Gd(n0) and waviness.
#[pyfunction(name = "iso8608_phi0_from_gd_n0")]
fn phi0_py(gd_n0_m3: f64, waviness: f64) -> f64 {
    phi0_from_gd_n0(gd_n0_m3, waviness)
}

/// Gd(n0), m³, from Φ(Ω0) and waviness.
#[pyfunction(name = "iso8608_gd_n0_from_phi0")]
fn gd_py(phi0_m3: f64, waviness: f64) -> f64 {
    gd_n0_from_phi0(phi0_m3, waviness)
}

/// Class letter of a Gd(n0) value.
#[pyfunction(name = "iso8608_classify_gd_n0")]
fn classify_py(gd_n0_m3: f64) -> &'static str {
    classify_gd_n0(gd_n0_m3)
}

fn parse_spec(spec_json: &str) -> PyResult<Iso8608Spec> {
    let spec: Iso8608Spec = from_json("iso8608", spec_json)?;
    spec.validate("").map_err(BindingError)?;
    Ok(spec)
}

/// Line frequencies Ω_i (rad/m) and amplitudes A_i (m) of a spec.
#[pyfunction(name = "iso8608_lines")]
fn lines_py<'py>(py: Python<'py>, spec_json: &str) -> PyResult<Pair<'py>> {
    let spec = parse_spec(spec_json)?;
    Ok((spec.omegas_rad_per_m().into_pyarray(py), spec.amplitudes_m().into_pyarray(py)))
}

/// Phases φ_i (rad) of realisation `realisation` of `seed`.
#[pyfunction(name = "iso8608_phases")]
fn phases_py<'py>(py: Python<'py>, spec_json: &str, seed: u64, realisation: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let spec = parse_spec(spec_json)?;
    Ok(spec.realise(seed, realisation).map_err(BindingError)?.phase_rad.into_pyarray(py))
}

fn grid(start_x_m: f64, dx_m: f64, count: usize) -> PyResult<GridSpec> {
    if !start_x_m.is_finite() {
        return Err(bad("start_x_m", start_x_m, "finite"));
    }
    if !(dx_m.is_finite() && dx_m > 0.0) {
        return Err(bad("dx_m", dx_m, "finite and > 0"));
    }
    if !(1..=1 << 25).contains(&count) {
        return Err(bad("count", count, "between 1 and 2^25 samples"));
    }
    Ok(GridSpec { start_x_m, dx_m, count })
}

/// Heights and slopes of many realisations on one grid, rows = realisations.
/// Parallel over realisations; each row depends only on (seed, realisation).
#[pyfunction(name = "iso8608_sample")]
#[pyo3(signature = (spec_json, seed, realisations, *, start_x_m, dx_m, count, method = "fast", n_threads = None))]
#[allow(clippy::too_many_arguments)]
fn sample_py<'py>(
    py: Python<'py>,
    spec_json: &str,
    seed: u64,
    realisations: Vec<u64>,
    start_x_m: f64,
    dx_m: f64,
    count: usize,
    method: &str,
    n_threads: Option<usize>,
) -> PyResult<Pair2<'py>> {
    let spec = parse_spec(spec_json)?;
    let g = grid(start_x_m, dx_m, count)?;
    let fast = match method {
        "fast" => true,
        "direct" => false,
        other => return Err(bad("method", other, "fast | direct")),
    };
    if realisations.is_empty() {
        return Err(bad("realisations", "[]", "at least one realisation index"));
    }
    if realisations.len().saturating_mul(count) > 1 << 26 {
        return Err(bad("count", count, "small enough that realisations × count <= 2^26 samples"));
    }
    if n_threads == Some(0) {
        return Err(bad("n_threads", 0, ">= 1"));
    }
    let rows = realisations.len();
    let (h, s) = run_detached(py, || sample_many(&spec, seed, &realisations, &g, fast, n_threads))?;
    let shape = (rows, count);
    let to2 = |v: Vec<f64>| Array2::from_shape_vec(shape, v).map_err(|e| crate::errors::EscooterError::new_err(e.to_string()));
    Ok((to2(h)?.into_pyarray(py), to2(s)?.into_pyarray(py)))
}

fn finite_vec(name: &str, a: &PyReadonlyArray1<'_, f64>) -> PyResult<Vec<f64>> {
    let v = vec_from_array(name, a)?;
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(bad(&format!("{name}[{i}]"), x, "finite"));
    }
    Ok(v)
}

/// Direct evaluation of one realisation at arbitrary positions.
#[pyfunction(name = "iso8608_eval")]
fn eval_py<'py>(py: Python<'py>, spec_json: &str, seed: u64, realisation: u64, x_m: PyReadonlyArray1<'py, f64>) -> PyResult<Pair<'py>> {
    let spec = parse_spec(spec_json)?;
    let x = finite_vec("x_m", &x_m)?;
    let (h, s): (Vec<f64>, Vec<f64>) = run_detached(py, || {
        let real = spec.realise(seed, realisation)?;
        Ok(height_slope_many(&escooter::road::iso_item::DirectRealisation(&real), &x))
    })?;
    Ok((h.into_pyarray(py), s.into_pyarray(py)))
}

/// Height and slope of a composite road (the simulation's view) at `x_m`.
#[pyfunction(name = "road_height_slope")]
#[pyo3(signature = (road_json, profile_x_m, profile_h_m, x_m))]
fn road_height_py<'py>(
    py: Python<'py>,
    road_json: &str,
    profile_x_m: Option<PyReadonlyArray1<'py, f64>>,
    profile_h_m: Option<PyReadonlyArray1<'py, f64>>,
    x_m: PyReadonlyArray1<'py, f64>,
) -> PyResult<Pair<'py>> {
    let road = composite_road(road_json, profile_x_m, profile_h_m)?;
    let x = finite_vec("x_m", &x_m)?;
    let (h, s): (Vec<f64>, Vec<f64>) = run_detached(py, || Ok(height_slope_many(&road, &x)))?;
    Ok((h.into_pyarray(py), s.into_pyarray(py)))
}

/// Rear-wheel load (N) of the seed 000 enveloping bench at a deck load (kg).
#[pyfunction(name = "bench_wheel_load_n")]
fn bench_load_py(deck_load_kg: f64) -> PyResult<f64> {
    Ok(seed000_bench_wheel_load_n(deck_load_kg).map_err(BindingError)?)
}

fn envelope_tire(radius_m: f64, load_n: f64, pressure_bar: Option<f64>, law_json: Option<&str>) -> PyResult<EnvelopeTire> {
    let law: TireLaw = match (pressure_bar, law_json) {
        (Some(p), None) => seed000_tire_law(p).map_err(BindingError)?,
        (None, Some(j)) => from_json("law", j)?,
        _ => {
            return Err(bad(
                "pressure_bar",
                "both or neither of pressure_bar / law",
                "exactly one of pressure_bar (seed 000 Table 2) or law",
            ))
        }
    };
    Ok(EnvelopeTire { radius_m, load_n, law })
}

/// Static deflection δ0 (m) and footprint half-length (m) of the envelope tire.
#[pyfunction(name = "envelope_footprint")]
#[pyo3(signature = (*, radius_m, load_n, pressure_bar = None, law_json = None))]
fn footprint_py(radius_m: f64, load_n: f64, pressure_bar: Option<f64>, law_json: Option<&str>) -> PyResult<(f64, f64)> {
    Ok(envelope_tire(radius_m, load_n, pressure_bar, law_json)?.footprint_m().map_err(BindingError)?)
}

/// Effective (enveloped) road heights at hub positions `x_m` over a composite road.
#[pyfunction(name = "envelope")]
#[pyo3(signature = (road_json, profile_x_m, profile_h_m, x_m, *, radius_m, load_n, pressure_bar = None, law_json = None, tread_step_m = None))]
#[allow(clippy::too_many_arguments)]
fn envelope_py<'py>(
    py: Python<'py>,
    road_json: &str,
    profile_x_m: Option<PyReadonlyArray1<'py, f64>>,
    profile_h_m: Option<PyReadonlyArray1<'py, f64>>,
    x_m: PyReadonlyArray1<'py, f64>,
    radius_m: f64,
    load_n: f64,
    pressure_bar: Option<f64>,
    law_json: Option<&str>,
    tread_step_m: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let road = composite_road(road_json, profile_x_m, profile_h_m)?;
    let tire = envelope_tire(radius_m, load_n, pressure_bar, law_json)?;
    let x = finite_vec("x_m", &x_m)?;
    // Chunks in parallel; each point is independent, so the result is thread-count free.
    let h: Vec<f64> = run_detached(py, || {
        map_chunks(&x, 64, |c| match tread_step_m {
            None => envelope_heights(&road, &tire, c),
            Some(step) => envelope_heights_at_step(&road, &tire, c, step),
        })
    })?;
    Ok(h.into_pyarray(py))
}

/// Each wheel's effective road over a composite road for hub positions `[x_lo_m, x_hi_m]`:
/// the model's static wheel loads and tyre laws, the envelope spec's radii and steps.
#[pyfunction(name = "envelope_road")]
#[pyo3(signature = (model_json, road_json, profile_x_m, profile_h_m, *, x_lo_m, x_hi_m, envelope_json = "{}"))]
#[allow(clippy::too_many_arguments)]
fn envelope_road_py<'py>(
    py: Python<'py>,
    model_json: &str,
    road_json: &str,
    profile_x_m: Option<PyReadonlyArray1<'py, f64>>,
    profile_h_m: Option<PyReadonlyArray1<'py, f64>>,
    x_lo_m: f64,
    x_hi_m: f64,
    envelope_json: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let spec_model: ScooterModel = from_json("model", model_json)?;
    let model = CompiledModel::new(&spec_model).map_err(BindingError)?;
    let road = composite_road(road_json, profile_x_m, profile_h_m)?;
    let spec: EnvelopeSpec = from_json("envelope", envelope_json)?;
    let treads = spec.treads(&model).map_err(BindingError)?;
    if !(x_lo_m.is_finite() && x_hi_m.is_finite() && x_hi_m > x_lo_m) {
        return Err(bad("x_hi_m", format!("[{x_lo_m}, {x_hi_m}]"), "finite with x_hi_m > x_lo_m"));
    }
    let env = run_detached(py, || EnvelopedRoad::new(&road, &treads, spec.hub_every, x_lo_m, x_hi_m))?;
    let d = PyDict::new(py);
    for (name, p, t) in [("front", &env.front, &treads[0]), ("rear", &env.rear, &treads[1])] {
        let w = PyDict::new(py);
        w.set_item("x_m", p.x_m.clone().into_pyarray(py))?;
        w.set_item("h_m", p.h_m.clone().into_pyarray(py))?;
        w.set_item("static_deflection_m", t.d0_m)?;
        d.set_item(name, w)?;
    }
    Ok(d)
}

/// PCHIP through a measured envelope `(points_x_m, points_rise_m)`, sampled on `x_m`.
#[pyfunction(name = "measured_envelope")]
fn measured_py<'py>(
    py: Python<'py>,
    points_x_m: PyReadonlyArray1<'py, f64>,
    points_rise_m: PyReadonlyArray1<'py, f64>,
    x_m: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (px, py_) = (vec_from_array("points_x_m", &points_x_m)?, vec_from_array("points_rise_m", &points_rise_m)?);
    let x = finite_vec("x_m", &x_m)?;
    let h = if x.len() >= 2 && x.windows(2).all(|w| w[1] > w[0]) {
        measured_envelope(&px, &py_, &x).map_err(BindingError)?.h_m
    } else {
        let p = escooter::road::pchip::Pchip::new(&px, &py_, "envelope").map_err(BindingError)?;
        x.iter().map(|&t| p.eval(t)).collect()
    };
    Ok(h.into_pyarray(py))
}

/// Register the road functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(class_gd_py, m)?)?;
    m.add_function(wrap_pyfunction!(phi0_py, m)?)?;
    m.add_function(wrap_pyfunction!(gd_py, m)?)?;
    m.add_function(wrap_pyfunction!(classify_py, m)?)?;
    m.add_function(wrap_pyfunction!(lines_py, m)?)?;
    m.add_function(wrap_pyfunction!(phases_py, m)?)?;
    m.add_function(wrap_pyfunction!(sample_py, m)?)?;
    m.add_function(wrap_pyfunction!(eval_py, m)?)?;
    m.add_function(wrap_pyfunction!(road_height_py, m)?)?;
    m.add_function(wrap_pyfunction!(bench_load_py, m)?)?;
    m.add_function(wrap_pyfunction!(footprint_py, m)?)?;
    m.add_function(wrap_pyfunction!(envelope_py, m)?)?;
    m.add_function(wrap_pyfunction!(envelope_road_py, m)?)?;
    m.add_function(wrap_pyfunction!(measured_py, m)?)?;
    Ok(())
}
