//! `escooter_rs._core`: the thin pyo3 layer over the pure `escooter` crate.
//! No physics here: argument extraction, numpy conversion, error mapping,
//! and running the core with the GIL released behind `catch_unwind`.

use pyo3::prelude::*;

mod acquire;
mod comfort;
mod convert;
mod enter;
mod errors;
mod road;
mod simulate;
mod sweep;

#[pymodule(gil_used = false)]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("build_profile", if cfg!(debug_assertions) { "debug" } else { "release" })?;
    // Names that cross the boundary, defined once in the core.
    m.add("SENSOR_CHANNELS", escooter::model::SENSOR_CHANNELS.to_vec())?;
    m.add("COMFORT_FIGURES", escooter::sweep::figures::channel_figures().map(|f| f.name).collect::<Vec<_>>())?;
    m.add("HOLDING_FIGURES", escooter::sweep::figures::wheel_figures().map(|f| f.name).collect::<Vec<_>>())?;
    m.add("WHEELS", escooter::road_holding::WHEELS.to_vec())?;
    m.add("PRESET_NAMES", escooter::model::presets::PRESET_NAMES.to_vec())?;
    m.add("WEIGHTINGS", escooter::comfort::ALL_WEIGHTINGS.iter().map(|w| w.name()).collect::<Vec<_>>())?;
    simulate::register(m)?;
    acquire::register(m)?;
    road::register(m)?;
    comfort::register(m)?;
    sweep::register(m)?;
    Ok(())
}
