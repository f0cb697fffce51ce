//! Model and simulation bindings.

use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use escooter::model::apparent_mass::apparent_mass_kg;
use escooter::model::frequency_response::{output_names, road_response};
use escooter::model::linearise::{modes, nice_floor, rk4_stability_limit, undamped_frequencies_hz};
use escooter::model::presets::{PresetOptions, RiderKind};
use escooter::model::{presets, BiodynamicRider, CompiledModel, Contact, DofVector, ScooterModel, MAX_DOF};
use escooter::road::enveloped::EnvelopeSpec;
use escooter::road::SpeedProfile;
use escooter::simulate::{simulate_on, Acquisition, RunConfig};

use crate::convert::{composite_road, dict_of_arrays, from_json, to_json, vec_from_array};
use crate::enter::run_detached;
use crate::errors::{BindingError, ParameterError};

fn parse_contact(contact: &str) -> PyResult<Contact> {
    match contact {
        "unilateral" => Ok(Contact::Unilateral),
        "bilateral" => Ok(Contact::Bilateral),
        other => Err(ParameterError::new_err((
            format!("invalid parameter `contact` = {other:?}: must be \"unilateral\" or \"bilateral\""),
            "contact".to_string(),
            other.to_string(),
            "unilateral | bilateral".to_string(),
        ))),
    }
}

/// JSON of a preset model with the user's options (`None` keeps the preset's value).
#[pyfunction(name = "preset_json")]
#[pyo3(signature = (name, *, contact = "unilateral", rider_mass_kg = None, pressure_bar = None, rider = None))]
fn preset_json_py(
    name: &str,
    contact: &str,
    rider_mass_kg: Option<f64>,
    pressure_bar: Option<f64>,
    rider: Option<&str>,
) -> PyResult<String> {
    let rider = match rider {
        None => None,
        Some("rigid") => Some(RiderKind::Rigid),
        Some("biodynamic") => Some(RiderKind::Biodynamic),
        Some(other) => {
            return Err(ParameterError::new_err((
                format!("invalid parameter `rider` = {other:?}: must be \"rigid\" or \"biodynamic\""),
                "rider".to_string(),
                other.to_string(),
                "rigid | biodynamic".to_string(),
            )))
        }
    };
    let options = PresetOptions { contact: parse_contact(contact)?, rider_mass_kg, pressure_bar, rider };
    to_json(&presets::preset(name, &options).map_err(BindingError)?)
}

fn compile(model_json: &str) -> PyResult<CompiledModel> {
    let spec: ScooterModel = from_json("model", model_json)?;
    Ok(CompiledModel::new(&spec).map_err(BindingError)?)
}

fn matrix_rows(model: &CompiledModel, m: &escooter::model::DofMatrix) -> Vec<Vec<f64>> {
    let idx: Vec<usize> = (0..MAX_DOF).filter(|&i| model.active[i]).collect();
    idx.iter().map(|&r| idx.iter().map(|&c| m[(r, c)]).collect()).collect()
}

/// Assembled properties of a model: mass geometry, static loads, matrices,
/// natural frequencies, modes and the RK4 step limit.
#[pyfunction(name = "model_info")]
fn model_info_py<'py>(py: Python<'py>, model_json: &str) -> PyResult<Bound<'py, PyDict>> {
    let model = compile(model_json)?;
    let d = PyDict::new(py);
    d.set_item("body_mass_kg", model.body_mass_kg)?;
    d.set_item("body_cog_x_m", model.body_cog_x_m)?;
    d.set_item("body_cog_z_m", model.body_cog_z_m)?;
    d.set_item("body_iyy_cog_kgm2", model.body_iyy_cog_kgm2)?;
    d.set_item("total_mass_kg", model.total_mass_kg)?;
    d.set_item("total_cog_x_m", model.total_cog_x_m)?;
    d.set_item("wheelbase_m", model.spec.wheelbase_m())?;
    let names: Vec<&str> = (0..MAX_DOF).filter(|&i| model.active[i]).map(|i| escooter::model::dof::NAMES[i]).collect();
    d.set_item("dof_names", names)?;
    d.set_item("static_load_n", [model.tires[0].static_load_n, model.tires[1].static_load_n])?;
    d.set_item("static_deflection_m", [model.tires[0].static_deflection_m, model.tires[1].static_deflection_m])?;
    d.set_item("static_stiffness_n_per_m", [model.tires[0].static_stiffness_n_per_m, model.tires[1].static_stiffness_n_per_m])?;
    let (k_lin, c_lin) = model.linearised_matrices();
    d.set_item("mass_matrix", matrix_rows(&model, &model.mass))?;
    d.set_item("stiffness_matrix", matrix_rows(&model, &k_lin))?;
    d.set_item("damping_matrix", matrix_rows(&model, &c_lin))?;
    d.set_item("undamped_frequencies_hz", undamped_frequencies_hz(&model).map_err(BindingError)?)?;
    let m = modes(&model).map_err(BindingError)?;
    d.set_item("mode_frequencies_hz", m.iter().map(|x| x.frequency_hz).collect::<Vec<_>>())?;
    d.set_item("mode_damping_ratios", m.iter().map(|x| x.damping_ratio).collect::<Vec<_>>())?;
    let (limit, mode_hz) = rk4_stability_limit(&model).map_err(BindingError)?;
    d.set_item("rk4_dt_limit_s", limit)?;
    d.set_item("rk4_limiting_mode_hz", mode_hz)?;
    d.set_item("rk4_dt_suggest_s", nice_floor(0.5 * limit))?;
    Ok(d)
}

fn dof_vector(name: &str, values: Option<Vec<f64>>, model: &CompiledModel) -> PyResult<Option<DofVector>> {
    let Some(values) = values else { return Ok(None) };
    let idx: Vec<usize> = (0..MAX_DOF).filter(|&i| model.active[i]).collect();
    if values.len() != idx.len() {
        return Err(ParameterError::new_err((
            format!("invalid parameter `{name}`: length {} must equal the number of model coordinates ({})", values.len(), idx.len()),
            name.to_string(),
            format!("length {}", values.len()),
            format!("length {}", idx.len()),
        )));
    }
    let mut v = DofVector::zeros();
    for (&i, x) in idx.iter().zip(values) {
        v[i] = x;
    }
    Ok(Some(v))
}

/// Simulate one run; returns a dict with `t_s`, `channels`, `states`,
/// `road_holding`, `n_steps`.
#[pyfunction(name = "simulate")]
#[pyo3(signature = (model_json, road_json, profile_x_m, profile_h_m, *, dt_s, duration_s, speed_mps,
                    front_start_x_m = 0.0, output_every = 1, record_states = false,
                    initial_displacement = None, initial_velocity = None,
                    acquisition_rate_hz = None, acquisition_start_step = 0,
                    speed_profile_t_s = None, speed_profile_mps = None, envelope_json = None))]
#[allow(clippy::too_many_arguments)]
fn simulate_py<'py>(
    py: Python<'py>,
    model_json: &str,
    road_json: &str,
    profile_x_m: Option<PyReadonlyArray1<'py, f64>>,
    profile_h_m: Option<PyReadonlyArray1<'py, f64>>,
    dt_s: f64,
    duration_s: f64,
    speed_mps: f64,
    front_start_x_m: f64,
    output_every: usize,
    record_states: bool,
    initial_displacement: Option<Vec<f64>>,
    initial_velocity: Option<Vec<f64>>,
    acquisition_rate_hz: Option<f64>,
    acquisition_start_step: usize,
    speed_profile_t_s: Option<PyReadonlyArray1<'py, f64>>,
    speed_profile_mps: Option<PyReadonlyArray1<'py, f64>>,
    envelope_json: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = compile(model_json)?;
    let road = composite_road(road_json, profile_x_m, profile_h_m)?;
    let speed_profile = match (speed_profile_t_s, speed_profile_mps) {
        (Some(t), Some(v)) => Some(
            SpeedProfile::new(vec_from_array("speed_profile_t_s", &t)?, vec_from_array("speed_profile_mps", &v)?, front_start_x_m)
                .map_err(BindingError)?,
        ),
        (None, None) => None,
        _ => {
            return Err(ParameterError::new_err((
                "`speed_profile_t_s` and `speed_profile_mps` must be given together".to_string(),
                "speed_profile_mps".to_string(),
                "missing".to_string(),
                "both or neither".to_string(),
            )))
        }
    };
    let cfg = RunConfig {
        dt_s,
        duration_s,
        speed_mps,
        front_start_x_m,
        speed_profile,
        output_every,
        record_states,
        initial_displacement: dof_vector("initial_displacement", initial_displacement, &model)?,
        initial_velocity: dof_vector("initial_velocity", initial_velocity, &model)?,
        acquisition: acquisition_rate_hz.map(|sample_rate_hz| Acquisition { sample_rate_hz, start_step: acquisition_start_step }),
    };
    let envelope: Option<EnvelopeSpec> = envelope_json.map(|e| from_json("envelope", e)).transpose()?;
    let out = run_detached(py, || simulate_on(&model, &road, &cfg, envelope.as_ref()))?;
    let acquired_names: Vec<String> = out.channel_names.iter().take(out.acquired.len()).cloned().collect();
    let d = PyDict::new(py);
    d.set_item("t_s", out.t_s.into_pyarray(py))?;
    d.set_item("channels", dict_of_arrays(py, out.channel_names, out.channels)?)?;
    d.set_item("states", dict_of_arrays(py, out.state_names, out.states)?)?;
    let holding = PyDict::new(py);
    for (name, h) in ["front", "rear"].iter().zip(out.road_holding.iter()) {
        let w = PyDict::new(py);
        w.set_item("static_load_n", h.static_load_n)?;
        w.set_item("mean_force_n", h.mean_force_n)?;
        w.set_item("dynamic_load_coefficient", h.dynamic_load_coefficient)?;
        w.set_item("contact_loss_share", h.contact_loss_share)?;
        w.set_item("min_force_n", h.min_force_n)?;
        holding.set_item(*name, w)?;
    }
    d.set_item("road_holding", holding)?;
    d.set_item("n_steps", out.n_steps)?;
    d.set_item("acquired_t_s", out.acquired_t_s.into_pyarray(py))?;
    d.set_item("acquired", dict_of_arrays(py, acquired_names, out.acquired)?)?;
    Ok(d)
}

/// Complex apparent mass (kg) of a biodynamic rider on a vibrating platform.
#[pyfunction(name = "apparent_mass")]
fn apparent_mass_py<'py>(py: Python<'py>, rider_json: &str, frequency_hz: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyDict>> {
    let rider: BiodynamicRider = from_json("rider", rider_json)?;
    let f = vec_from_array("frequency_hz", &frequency_hz)?;
    if let Some((i, bad)) = f.iter().enumerate().find(|(_, x)| !(x.is_finite() && **x > 0.0)) {
        return Err(ParameterError::new_err((
            format!("invalid parameter `frequency_hz[{i}]` = {bad}: must be finite and > 0"),
            format!("frequency_hz[{i}]"),
            bad.to_string(),
            "finite and > 0".to_string(),
        )));
    }
    let m: Vec<_> = f.iter().map(|&x| apparent_mass_kg(&rider, x)).collect();
    let d = PyDict::new(py);
    d.set_item("re_kg", m.iter().map(|c| c.re).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("im_kg", m.iter().map(|c| c.im).collect::<Vec<_>>().into_pyarray(py))?;
    Ok(d)
}

/// Road-to-output frequency response of the linearised model; dict of
/// name -> (re, im) arrays.
#[pyfunction(name = "frequency_response")]
fn frequency_response_py<'py>(
    py: Python<'py>,
    model_json: &str,
    speed_mps: f64,
    frequency_hz: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = compile(model_json)?;
    let f = vec_from_array("frequency_hz", &frequency_hz)?;
    let responses = road_response(&model, speed_mps, &f).map_err(BindingError)?;
    let d = PyDict::new(py);
    for (j, name) in output_names(&model).into_iter().enumerate() {
        let re: Vec<f64> = responses.iter().map(|r| r.values[j].re).collect();
        let im: Vec<f64> = responses.iter().map(|r| r.values[j].im).collect();
        d.set_item(name, (re.into_pyarray(py), im.into_pyarray(py)))?;
    }
    Ok(d)
}

/// Register the model and simulation functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(preset_json_py, m)?)?;
    m.add_function(wrap_pyfunction!(model_info_py, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_py, m)?)?;
    m.add_function(wrap_pyfunction!(apparent_mass_py, m)?)?;
    m.add_function(wrap_pyfunction!(frequency_response_py, m)?)?;
    Ok(())
}
