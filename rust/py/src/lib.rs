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
    simulate::register(m)?;
    acquire::register(m)?;
    road::register(m)?;
    comfort::register(m)?;
    sweep::register(m)?;
    Ok(())
}
