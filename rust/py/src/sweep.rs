//! Monte-Carlo batch binding: the whole study runs in Rust with the GIL
//! released; between chunks the GIL is retaken to honour Ctrl-C and report
//! progress.

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use escooter::comfort::Weighting;
use escooter::model::{CompiledModel, ScooterModel};
use escooter::road::enveloped::EnvelopeSpec;
use escooter::road::iso8608::Iso8608Spec;
use escooter::sweep::monte_carlo::{LinearPath, McSettings, PointRunner, RunFigures};
use escooter::sweep::stepped::LANES;
use escooter::sweep::{run_task_groups, task_grid, BatchControl};

use escooter::comfort::COMFORT_FIGURES as COMFORT;
use escooter::model::SENSOR_CHANNELS as SENSORS;
use escooter::road_holding::HOLDING_FIGURES as HOLDING;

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

fn channel_index(name: &str) -> PyResult<usize> {
    SENSORS.iter().position(|s| *s == name).ok_or_else(|| {
        ParameterError::new_err((
            format!("invalid parameter `channels`: unknown channel {name:?} (known: {})", SENSORS.join(", ")),
            "channels".to_string(),
            name.to_string(),
            SENSORS.join(" | "),
        ))
    })
}

/// Run R realisations × P models × S speeds; returns flat arrays in
/// (point, speed, realisation) order plus per-task error messages.
#[pyfunction(name = "monte_carlo")]
#[pyo3(signature = (models_json, road_json, *, seed, speeds_m_per_s, n_realisations, length_m, dt_s,
                    weighting = "Wk", channels = None, integration_time_s = 1.0, n_threads = None,
                    chunk = 64, allow_linear_path = true, progress = None, realisation_offset = 0, settle_s = 0.0,
                    road_holding = true, envelope_json = None, envelopes_json = None))]
#[allow(clippy::too_many_arguments)]
fn monte_carlo_py<'py>(
    py: Python<'py>,
    models_json: Vec<String>,
    road_json: &str,
    seed: u64,
    speeds_m_per_s: Vec<f64>,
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
    let road: Iso8608Spec = from_json("road", road_json)?;
    let channel_names: Vec<String> = channels.unwrap_or_else(|| SENSORS.iter().map(|s| (*s).to_string()).collect());
    let settings = McSettings {
        road,
        seed,
        length_m,
        dt_s,
        weighting: Weighting::parse(weighting).map_err(BindingError)?,
        integration_time_s,
        channels: channel_names.iter().map(|c| channel_index(c)).collect::<PyResult<_>>()?,
        linear_path: if allow_linear_path { LinearPath::Harmonic } else { LinearPath::Off },
        road_holding,
        settle_s,
    };
    settings.validate().map_err(BindingError)?;
    if n_realisations == 0 {
        return Err(ParameterError::new_err((
            "invalid parameter `n_realisations` = 0: must be >= 1".to_string(),
            "n_realisations".to_string(),
            "0".to_string(),
            ">= 1".to_string(),
        )));
    }
    // One enveloping for every model (`envelope_json`), or one per model (`envelopes_json`, None = point contact).
    let envelopes: Vec<Option<EnvelopeSpec>> = match (envelope_json, envelopes_json) {
        (Some(_), Some(_)) => {
            return Err(ParameterError::new_err((
                "give envelope_json or envelopes_json, not both".to_string(),
                "envelope".to_string(),
                "both".to_string(),
                "one of them".to_string(),
            )))
        }
        (None, Some(list)) => {
            if list.len() != models_json.len() {
                return Err(ParameterError::new_err((
                    format!("invalid parameter `envelope`: {} entries for {} models", list.len(), models_json.len()),
                    "envelope".to_string(),
                    format!("{} entries", list.len()),
                    format!("one per model ({})", models_json.len()),
                )));
            }
            list.iter()
                .enumerate()
                .map(|(i, e)| e.as_deref().map(|j| from_json(&format!("envelope[{i}]"), j)).transpose())
                .collect::<PyResult<_>>()?
        }
        (one, None) => {
            let spec: Option<EnvelopeSpec> = one.map(|e| from_json("envelope", e)).transpose()?;
            vec![spec; models_json.len()]
        }
    };
    let mut models = Vec::with_capacity(models_json.len());
    for (i, m) in models_json.iter().enumerate() {
        let spec: ScooterModel = from_json(&format!("models[{i}]"), m)?;
        models.push(CompiledModel::new(&spec).map_err(|e| BindingError(prefix_point(e, i)))?);
    }
    // Every (point, speed) is checked before any work starts.
    let mut runners = Vec::with_capacity(models.len() * speeds_m_per_s.len());
    for (i, model) in models.iter().enumerate() {
        for &v in &speeds_m_per_s {
            let runner = PointRunner::new(model, &settings, v).map_err(|e| BindingError(prefix_point(e, i)))?;
            // Tyre enveloping (issue 14): a road-side transformation; the harmonic path cannot take it.
            let runner = match &envelopes[i] {
                Some(spec) => runner.with_envelope(spec).map_err(|e| BindingError(prefix_point(e, i)))?,
                None => runner,
            };
            runners.push(runner);
        }
    }
    let harmonic_path = runners.iter().any(PointRunner::uses_harmonic_path);
    let n_speeds = speeds_m_per_s.len();
    let tasks = task_grid(models.len(), n_speeds, n_realisations);
    let n = tasks.len();
    let n_ch = settings.channels.len();
    let mut comfort = vec![f64::NAN; n * n_ch * COMFORT.len()];
    let mut holding = vec![f64::NAN; n * 2 * HOLDING.len()];
    let mut linear = vec![false; n];
    let mut errors: Vec<Option<String>> = vec![None; n];
    let pending = PendingPyErr::default();
    let mut control = PyControl { progress, pending: &pending };
    // Groups of consecutive realisations of one (point, speed): the stepped runs advance them together.
    let work = |g: &[escooter::sweep::Task]| {
        let realisations: Vec<u64> = g.iter().map(|t| t.realisation + realisation_offset).collect();
        g.first().map_or_else(Vec::new, |t| runners[t.point * n_speeds + t.speed].run_batch(&realisations))
    };
    let store = |part: &[escooter::sweep::Task], results: Vec<escooter::Result<RunFigures>>| -> escooter::Result<()> {
        for (t, r) in part.iter().zip(results) {
            let k = (t.point * n_speeds + t.speed) * n_realisations as usize + t.realisation as usize;
            match r {
                Ok(f) => {
                    for (c, fig) in f.comfort.iter().enumerate() {
                        let base = (k * n_ch + c) * COMFORT.len();
                        comfort[base..base + 4].copy_from_slice(&[fig.a_w_ms2, fig.mtvv_ms2, fig.vdv_ms175, fig.crest_factor]);
                    }
                    for (w, h) in f.holding.iter().enumerate() {
                        let base = (k * 2 + w) * HOLDING.len();
                        holding[base..base + 3].copy_from_slice(&[h.dynamic_load_coefficient, h.contact_loss_share, h.min_force_n]);
                    }
                    linear[k] = f.linear_path;
                }
                Err(e) => errors[k] = Some(e.to_string()),
            }
        }
        Ok(())
    };
    run_detached_with(py, &pending, || run_task_groups(&tasks, chunk.max(1), n_threads, LANES, work, store, &mut control))?;
    let d = PyDict::new(py);
    d.set_item("shape", (models.len(), n_speeds, n_realisations as usize))?;
    d.set_item("channels", channel_names)?;
    d.set_item("comfort_figures", COMFORT.to_vec())?;
    d.set_item("holding_figures", HOLDING.to_vec())?;
    d.set_item("comfort", comfort.into_pyarray(py))?;
    d.set_item("holding", holding.into_pyarray(py))?;
    d.set_item("linear_path", linear.into_pyarray(py))?;
    d.set_item("errors", errors)?;
    d.set_item("harmonic_path", harmonic_path)?;
    Ok(d)
}

fn prefix_point(e: escooter::Error, point: usize) -> escooter::Error {
    match e {
        escooter::Error::Parameter { parameter, value, allowed } => {
            escooter::Error::Parameter { parameter: format!("models[{point}].{parameter}"), value, allowed }
        }
        other => other,
    }
}

/// Register the sweep functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(monte_carlo_py, m)?)?;
    Ok(())
}
