//! ISO 2631-1 comfort bindings: thin wrappers, no signal processing here.

use std::sync::LazyLock;

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use escooter::comfort::classes::health_zone_bounds_ms2;
use escooter::comfort::{self as core, ComfortFigures, DesignMemo, DigitalWeighting, Weighting};

use crate::convert::vec_from_array;
use crate::enter::run_detached;
use crate::errors::{BindingError, ParameterError};

/// The weighting designs of this process. The core keeps no memo: its caller owns one, and for
/// Python the binding is that caller, so it keeps one for the life of the module. Python code
/// that weights many records at one rate then designs once (a design is far dearer than
/// filtering a record); the designs are deterministic, so keeping them changes no result.
pub(crate) static DESIGNS: LazyLock<DesignMemo> = LazyLock::new(DesignMemo::default);

/// The design of `weighting` at `fs_hz`, kept in [`DESIGNS`] (call with the GIL released).
fn designed(weighting: Weighting, fs_hz: f64) -> escooter::Result<DigitalWeighting> {
    DESIGNS.get_or_design(weighting, fs_hz)
}

fn parse_weighting(name: &str) -> PyResult<Weighting> {
    Ok(Weighting::parse(name).map_err(BindingError)?)
}

fn flat_2d(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<(Vec<f64>, usize)> {
    let n_samples = a.shape()[1];
    let v = a.as_slice().map(<[f64]>::to_vec).map_err(|_| {
        ParameterError::new_err((
            format!("`{name}` must be a C-contiguous 2-D float64 array"),
            name.to_string(),
            "array".to_string(),
            "C-contiguous 2-D float64".to_string(),
        ))
    })?;
    Ok((v, n_samples))
}

/// Analog |W(f)| of the standard's definition.
#[pyfunction(name = "weighting_magnitude")]
fn weighting_magnitude_py<'py>(py: Python<'py>, f_hz: PyReadonlyArray1<'py, f64>, weighting: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let w = parse_weighting(weighting)?;
    let f = vec_from_array("f_hz", &f_hz)?;
    let mut out = Vec::with_capacity(f.len());
    for (i, &x) in f.iter().enumerate() {
        if !(x.is_finite() && x >= 0.0) {
            return Err(BindingError(escooter::Error::parameter(format!("f_hz[{i}]"), x, "finite and >= 0")).into());
        }
        out.push(w.magnitude(x));
    }
    Ok(out.into_pyarray(py))
}

/// The digital design: SOS rows (flat, 6 per section), method name, band
/// magnitude error (relative), band phase error (degrees).
#[pyfunction(name = "weighting_sos")]
fn weighting_sos_py<'py>(py: Python<'py>, weighting: &str, fs_hz: f64) -> PyResult<(Bound<'py, PyArray1<f64>>, String, f64, f64)> {
    let w = parse_weighting(weighting)?;
    let d = run_detached(py, move || designed(w, fs_hz))?;
    let flat: Vec<f64> = d.sos_rows().iter().flatten().copied().collect();
    Ok((flat.into_pyarray(py), d.method.name().to_string(), d.band_error, d.band_phase_error_deg))
}

/// Frequency-weight rows of a 2-D array (returned flat, row-major).
#[pyfunction(name = "frequency_weighted")]
fn frequency_weighted_py<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    fs_hz: f64,
    weighting: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let w = parse_weighting(weighting)?;
    let (v, n) = flat_2d("a", &a)?;
    let out = run_detached(py, move || core::frequency_weighted_batch(&v, n, &designed(w, fs_hz)?))?;
    Ok(out.into_pyarray(py))
}

fn figures_dict<'py>(py: Python<'py>, figs: &[ComfortFigures]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: fn(&ComfortFigures) -> f64| figs.iter().map(f).collect::<Vec<f64>>();
    d.set_item("a_w_ms2", col(|f| f.a_w_ms2).into_pyarray(py))?;
    d.set_item("mtvv_ms2", col(|f| f.mtvv_ms2).into_pyarray(py))?;
    d.set_item("vdv_ms175", col(|f| f.vdv_ms175).into_pyarray(py))?;
    d.set_item("peak_ms2", col(|f| f.peak_ms2).into_pyarray(py))?;
    d.set_item("crest_factor", col(|f| f.crest_factor).into_pyarray(py))?;
    d.set_item("mtvv_ratio", col(|f| f.mtvv_ratio).into_pyarray(py))?;
    d.set_item("vdv_ratio", col(|f| f.vdv_ratio).into_pyarray(py))?;
    d.set_item("duration_s", col(|f| f.duration_s).into_pyarray(py))?;
    d.set_item("additional_measures_required", figs.iter().map(|f| f.additional_measures_required).collect::<Vec<bool>>())?;
    Ok(d)
}

/// Comfort figures of each row of a 2-D array: dict of 1-D arrays.
#[pyfunction(name = "comfort_figures")]
#[pyo3(signature = (a, fs_hz, weighting, *, integration_time_s = 1.0))]
fn comfort_figures_py<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    fs_hz: f64,
    weighting: &str,
    integration_time_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let w = parse_weighting(weighting)?;
    let (v, n) = flat_2d("a", &a)?;
    let figs = run_detached(py, move || core::evaluate_batch(&v, n, &designed(w, fs_hz)?, integration_time_s))?;
    figures_dict(py, &figs)
}

type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Weighted signal and running RMS of one record (for plots).
#[pyfunction(name = "comfort_trace")]
#[pyo3(signature = (a, fs_hz, weighting, *, integration_time_s = 1.0))]
fn comfort_trace_py<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    fs_hz: f64,
    weighting: &str,
    integration_time_s: f64,
) -> PyResult<ArrayPair<'py>> {
    let w = parse_weighting(weighting)?;
    let v = vec_from_array("a", &a)?;
    let (wt, rr) = run_detached(py, move || core::ComfortMeter::from_design(designed(w, fs_hz)?, integration_time_s)?.push_traced(&v))?;
    Ok((wt.into_pyarray(py), rr.into_pyarray(py)))
}

/// Every seed 001 Table 3 class an a_w value falls in.
#[pyfunction(name = "comfort_classes")]
fn comfort_classes_py(a_w_ms2: f64) -> PyResult<Vec<&'static str>> {
    Ok(core::comfort_classes(a_w_ms2).map_err(BindingError)?)
}

/// Seed 001 Table 12 colour.
#[pyfunction(name = "comfort_colour")]
fn comfort_colour_py(a_w_ms2: f64) -> PyResult<&'static str> {
    Ok(core::comfort_colour(a_w_ms2).map_err(BindingError)?)
}

/// "below" | "inside" | "above" the Annex B caution zone.
#[pyfunction(name = "health_zone")]
fn health_zone_py(a_w_ms2: f64, exposure_s: f64) -> PyResult<&'static str> {
    Ok(core::health_zone(a_w_ms2, exposure_s).map_err(BindingError)?.name())
}

/// Caution-zone bounds (lower, upper), m/s².
#[pyfunction(name = "health_zone_bounds")]
fn health_zone_bounds_py(exposure_s: f64) -> PyResult<(f64, f64)> {
    Ok(health_zone_bounds_ms2(exposure_s).map_err(BindingError)?)
}

/// Combined multi-axis value (Σ k² a_w²)^½.
#[pyfunction(name = "combined_value")]
fn combined_value_py(a_w_ms2: Vec<f64>, k: Vec<f64>) -> PyResult<f64> {
    Ok(core::combined_ms2(&a_w_ms2, &k).map_err(BindingError)?)
}

/// Streaming meter: feed chunks, read figures; memory does not grow.
#[pyclass(name = "ComfortMeter", module = "escooter_rs._core")]
struct PyComfortMeter {
    inner: core::ComfortMeter,
}

#[pymethods]
impl PyComfortMeter {
    #[new]
    #[pyo3(signature = (weighting, fs_hz, *, integration_time_s = 1.0))]
    fn new(py: Python<'_>, weighting: &str, fs_hz: f64, integration_time_s: f64) -> PyResult<Self> {
        let w = parse_weighting(weighting)?;
        let inner = run_detached(py, move || core::ComfortMeter::from_design(designed(w, fs_hz)?, integration_time_s))?;
        Ok(Self { inner })
    }

    /// Feed a chunk of raw samples (m/s²).
    fn push(&mut self, chunk: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let v = vec_from_array("chunk", &chunk)?;
        Ok(self.inner.push(&v).map_err(BindingError)?)
    }

    /// Figures so far, as a dict of floats.
    fn figures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = self.inner.figures().map_err(BindingError)?;
        figures_dict(py, &[f])
    }
}

/// Streaming weighting filter with carried state.
#[pyclass(name = "WeightingFilter", module = "escooter_rs._core")]
struct PyWeightingFilter {
    inner: core::WeightingFilter,
}

#[pymethods]
impl PyWeightingFilter {
    #[new]
    fn new(py: Python<'_>, weighting: &str, fs_hz: f64) -> PyResult<Self> {
        let w = parse_weighting(weighting)?;
        let design = run_detached(py, move || designed(w, fs_hz))?;
        Ok(Self { inner: core::WeightingFilter::from_design(design) })
    }

    /// Weight a chunk; the state carries to the next call.
    fn process<'py>(&mut self, py: Python<'py>, chunk: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = vec_from_array("chunk", &chunk)?;
        escooter::comfort::meter::check_finite("chunk", &v, 0).map_err(BindingError)?;
        Ok(self.inner.process(&v).into_pyarray(py))
    }

    /// Back to rest.
    fn reset(&mut self) {
        self.inner.reset();
    }
}

/// Register the comfort functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(weighting_magnitude_py, m)?)?;
    m.add_function(wrap_pyfunction!(weighting_sos_py, m)?)?;
    m.add_function(wrap_pyfunction!(frequency_weighted_py, m)?)?;
    m.add_function(wrap_pyfunction!(comfort_figures_py, m)?)?;
    m.add_function(wrap_pyfunction!(comfort_trace_py, m)?)?;
    m.add_function(wrap_pyfunction!(comfort_classes_py, m)?)?;
    m.add_function(wrap_pyfunction!(comfort_colour_py, m)?)?;
    m.add_function(wrap_pyfunction!(health_zone_py, m)?)?;
    m.add_function(wrap_pyfunction!(health_zone_bounds_py, m)?)?;
    m.add_function(wrap_pyfunction!(combined_value_py, m)?)?;
    m.add_class::<PyComfortMeter>()?;
    m.add_class::<PyWeightingFilter>()?;
    Ok(())
}
