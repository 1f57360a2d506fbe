//! # hmappo_env: the uwsim environment from Python
//!
//! The extension module `hmappo_env._core` behind the Python package `hmappo_env` (see
//! `python/hmappo_env`): [`batch`] steps K environments on one timeline of steps that lays out
//! both timescales, [`config`] builds their scenario from a config file and keyword overrides
//! with the scenario's own validation, [`py`] turns it all into numpy arrays, and [`reference`]
//! drives the simulator directly for the tests that compare the two.

pub mod batch;
pub mod config;
pub mod py;
pub mod reference;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<py::Core>()?;
    m.add_function(wrap_pyfunction!(py::reference_episode, m)?)?;
    m.add("LOW_OBS_DIM", uwsim::LOW_OBS_DIM)?;
    m.add("ACTION_DIM", uwsim::vehicle::action::ACTION_DIM)?;
    m.add("SLOT_FIELDS", batch::SLOT_FIELDS.to_vec())?;
    Ok(())
}
