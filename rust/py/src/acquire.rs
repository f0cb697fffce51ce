//! Batched acquisition runs (the mismatch diagnosis' simulations): many
//! (model × run) jobs in one call, run in parallel by rayon with the GIL
//! released; only the integrate-and-dump sensor channels come back.

use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use escooter::acquire::{acquire_many, AcquireJob, SensorLowpass};
use escooter::model::{CompiledModel, ScooterModel};
use escooter::road::Profile;

use crate::convert::{from_json, vec_from_array};
use crate::enter::run_detached;
use crate::errors::{BindingError, ParameterError};

/// One job as Python passes it: (model index, road index, dt_s, speed_mps,
/// front_start_x_m, sample_rate_hz, start_step, n_samples).
type JobTuple = (usize, usize, f64, f64, f64, f64, usize, usize);

/// Simulate every job; returns `channels` (one (4, n_samples) array per job:
/// front hub, rear hub, deck, handlebar), `linear_steps` and `n_steps`.
/// `sensors`, if given, holds one entry per job: `None` (an ideal sensor) or
/// `(natural_hz, zeta)` of a second-order low-pass on the acceleration ahead
/// of the integrate-and-dump.
/// The first failed job raises, its message naming `jobs[i]`.
#[pyfunction(name = "acquire_batch")]
#[pyo3(signature = (models_json, roads, jobs, *, n_threads = None, allow_linear_path = true, sensors = None))]
fn acquire_batch_py<'py>(
    py: Python<'py>,
    models_json: Vec<String>,
    roads: Vec<(PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
    jobs: Vec<JobTuple>,
    n_threads: Option<usize>,
    allow_linear_path: bool,
    sensors: Option<Vec<Option<(f64, f64)>>>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(s) = &sensors {
        if s.len() != jobs.len() {
            return Err(ParameterError::new_err((
                format!("invalid parameter `sensors`: {} entries for {} jobs (one per job)", s.len(), jobs.len()),
                "sensors".to_string(),
                s.len().to_string(),
                format!("{} entries", jobs.len()),
            )));
        }
    }
    let mut models = Vec::with_capacity(models_json.len());
    for (i, js) in models_json.iter().enumerate() {
        let spec: ScooterModel = from_json(&format!("models_json[{i}]"), js)?;
        models.push(CompiledModel::new(&spec).map_err(BindingError)?);
    }
    let mut profiles = Vec::with_capacity(roads.len());
    for (i, (x, h)) in roads.iter().enumerate() {
        let p = Profile { x_m: vec_from_array(&format!("roads[{i}].x_m"), x)?, h_m: vec_from_array(&format!("roads[{i}].h_m"), h)? };
        p.validate(&format!("roads[{i}]")).map_err(BindingError)?;
        profiles.push(p);
    }
    let jobs: Vec<AcquireJob> = jobs
        .into_iter()
        .enumerate()
        .map(|(i, (model, road, dt_s, speed_mps, front_start_x_m, sample_rate_hz, start_step, n_samples))| AcquireJob {
            sensor: sensors.as_ref().and_then(|s| s[i]).map(|(natural_hz, zeta)| SensorLowpass { natural_hz, zeta }),
            model,
            road,
            dt_s,
            speed_mps,
            front_start_x_m,
            sample_rate_hz,
            start_step,
            n_samples,
        })
        .collect();
    if n_threads == Some(0) {
        return Err(ParameterError::new_err((
            "invalid parameter `n_threads` = 0: must be >= 1".to_string(),
            "n_threads".to_string(),
            "0".to_string(),
            ">= 1".to_string(),
        )));
    }
    let results = run_detached(py, || {
        let out = acquire_many(&models, &profiles, &jobs, n_threads, allow_linear_path)?;
        out.into_iter().collect::<escooter::Result<Vec<_>>>()
    })?;
    let d = PyDict::new(py);
    let mut arrays = Vec::with_capacity(results.len());
    let mut linear = Vec::with_capacity(results.len());
    let mut steps = Vec::with_capacity(results.len());
    for r in results {
        let n = r.channels[0].len();
        let flat: Vec<f64> = r.channels.concat();
        let a = flat.into_pyarray(py).reshape([4, n])?;
        arrays.push(a);
        linear.push(r.linear_steps);
        steps.push(r.n_steps);
    }
    let arrays: Vec<Bound<'py, PyArray2<f64>>> = arrays;
    d.set_item("channels", arrays)?;
    d.set_item("linear_steps", linear)?;
    d.set_item("n_steps", steps)?;
    Ok(d)
}

/// Register the batch function.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(acquire_batch_py, m)?)?;
    Ok(())
}
