//! Monte-Carlo study binding: extracts the arguments, runs the core's study
//! ([`escooter::sweep::study::run_study`]) with the GIL released and converts
//! its figures; between chunks the GIL is retaken to honour Ctrl-C and report
//! progress.

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use escooter::comfort::Weighting;
use escooter::model::ScooterModel;
use escooter::road::enveloped::EnvelopeSpec;
use escooter::road::iso8608::Iso8608Spec;
use escooter::sweep::figures::{channel_figures, wheel_figures};
use escooter::sweep::monte_carlo::{LinearPath, McSettings};
use escooter::sweep::study::{channel_indices, run_study, StudyControl, StudySpec};
use escooter::sweep::BatchControl;

use escooter::model::SENSOR_CHANNELS as SENSORS;

use crate::comfort::DESIGNS;
use crate::convert::from_json;
use crate::enter::{run_detached_with, PendingPyErr};
use crate::errors::{BindingError, ParameterError};

/// Retakes the GIL between chunks: Ctrl-C and the progress callback. A Python
/// error is kept in `pending` (raised as itself afterwards); the core is told to stop.
struct PyControl<'a> {
    progress: Option<Py<PyAny>>,
    pending: &'a PendingPyErr,
}

impl BatchControl for PyControl<'_> {
    fn after_chunk(&mut self, done: usize, total: usize) -> escooter::Result<()> {
        Python::attach(|py| {
            if let Err(e) = py.check_signals() {
                self.pending.keep(e);
                return Err(escooter::Error::Interrupted);
            }
            if let Some(cb) = &self.progress {
                if let Err(e) = cb.call1(py, (done, total)) {
                    let reason = e.to_string();
                    self.pending.keep(e);
                    return Err(escooter::Error::Callback { reason });
                }
            }
            Ok(())
        })
    }
}

/// One enveloping for every model (`envelope_json`), or one per model (`envelopes_json`, None = point contact).
fn envelopes(one: Option<&str>, per_model: Option<Vec<Option<String>>>, n_models: usize) -> PyResult<Vec<Option<EnvelopeSpec>>> {
    match (one, per_model) {
        (Some(_), Some(_)) => Err(ParameterError::new_err((
            "give envelope_json or envelopes_json, not both".to_string(),
            "envelope".to_string(),
            "both".to_string(),
            "one of them".to_string(),
        ))),
        (None, Some(list)) => {
            list.iter().enumerate().map(|(i, e)| e.as_deref().map(|j| from_json(&format!("envelope[{i}]"), j)).transpose()).collect()
        }
        (one, None) => {
            let spec: Option<EnvelopeSpec> = one.map(|e| from_json("envelope", e)).transpose()?;
            Ok(vec![spec; n_models])
        }
    }
}

/// Run R realisations × P models × S speeds; returns flat arrays in
/// (point, speed, realisation) order plus per-task error messages.
#[pyfunction(name = "monte_carlo")]
#[pyo3(signature = (models_json, road_json, *, seed, speeds_mps, n_realisations, length_m, dt_s,
                    weighting = "Wk", channels = None, integration_time_s = 1.0, n_threads = None,
                    chunk = 64, allow_linear_path = true, progress = None, realisation_offset = 0, settle_s = 0.0,
                    road_holding = true, envelope_json = None, envelopes_json = None))]
#[allow(clippy::too_many_arguments)]
fn monte_carlo_py<'py>(
    py: Python<'py>,
    models_json: Vec<String>,
    road_json: &str,
    seed: u64,
    speeds_mps: Vec<f64>,
    n_realisations: u64,
    length_m: f64,
    dt_s: f64,
    weighting: &str,
    channels: Option<Vec<String>>,
    integration_time_s: f64,
    n_threads: Option<usize>,
    chunk: usize,
    allow_linear_path: bool,
    progress: Option<Py<PyAny>>,
    realisation_offset: u64,
    settle_s: f64,
    road_holding: bool,
    envelope_json: Option<&str>,
    envelopes_json: Option<Vec<Option<String>>>,
) -> PyResult<Bound<'py, PyDict>> {
    let channel_names: Vec<String> = channels.unwrap_or_else(|| SENSORS.iter().map(|s| (*s).to_string()).collect());
    let models =
        models_json.iter().enumerate().map(|(i, m)| from_json::<ScooterModel>(&format!("models[{i}]"), m)).collect::<PyResult<Vec<_>>>()?;
    let spec = StudySpec {
        envelopes: envelopes(envelope_json, envelopes_json, models.len())?,
        models,
        speeds_mps,
        settings: McSettings {
            road: from_json::<Iso8608Spec>("road", road_json)?,
            seed,
            length_m,
            dt_s,
            weighting: Weighting::parse(weighting).map_err(BindingError)?,
            integration_time_s,
            channels: channel_indices(&channel_names).map_err(BindingError)?,
            linear_path: if allow_linear_path { LinearPath::Harmonic } else { LinearPath::Off },
            road_holding,
            settle_s,
        },
        n_realisations,
        realisation_offset,
    };
    let pending = PendingPyErr::default();
    let mut control = PyControl { progress, pending: &pending };
    let figures =
        run_detached_with(py, &pending, || run_study(&spec, StudyControl { n_threads, chunk, batch: &mut control, designs: &DESIGNS }))?;
    let d = PyDict::new(py);
    d.set_item("shape", figures.shape.to_vec())?;
    d.set_item("channels", channel_names)?;
    d.set_item("comfort_figures", channel_figures().map(|f| f.name).collect::<Vec<_>>())?;
    d.set_item("holding_figures", wheel_figures().map(|f| f.name).collect::<Vec<_>>())?;
    d.set_item("comfort", figures.channel.into_pyarray(py))?;
    d.set_item("holding", figures.wheel.into_pyarray(py))?;
    d.set_item("linear_path", figures.linear_path.into_pyarray(py))?;
    d.set_item("errors", figures.errors)?;
    d.set_item("harmonic_path", figures.harmonic_path)?;
    Ok(d)
}

/// The figure table ([`escooter::sweep::figures::FIGURES`]) as a list of dicts:
/// name, unit, source ("channel" | "wheel"), over_speeds, spectral.
pub fn figure_table(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    escooter::sweep::figures::FIGURES
        .iter()
        .map(|f| {
            let d = PyDict::new(py);
            d.set_item("name", f.name)?;
            d.set_item("unit", f.unit)?;
            d.set_item("source", if f.per_channel() { "channel" } else { "wheel" })?;
            d.set_item("over_speeds", f.over_speeds.name())?;
            d.set_item("spectral", f.spectral)?;
            Ok(d)
        })
        .collect()
}

/// Register the sweep functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(monte_carlo_py, m)?)?;
    m.add("FIGURES", figure_table(m.py())?)?;
    Ok(())
}
