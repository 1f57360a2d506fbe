//! # hmappo_env: the uwsim environment from Python
//!
//! The extension module `hmappo_env._core` behind the Python package `hmappo_env` (see
//! `python/hmappo_env`): [`batch`] steps K environments on one timeline of steps that lays out
//! both timescales, [`central`] says who picks the teams, [`snapshot`] turns a batch into plain
//! data and back (pickling), [`config`] builds their scenario from a config file and keyword overrides
//! with the scenario's own validation, [`py`] turns it all into numpy arrays, and [`reference`]
//! drives the simulator directly for the tests that compare the two.

pub mod batch;
pub mod central;
pub mod config;
pub mod py;
pub mod reference;
pub mod snapshot;

use pyo3::prelude::*;
use uwsim::env::observation::{HIGH_FEATURES_PER_AUV, HIGH_FEATURES_TASK, LOW_FEATURES};

/// The extension module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<py::Core>()?;
    m.add_function(wrap_pyfunction!(py::reference_episode, m)?)?;
    m.add_function(wrap_pyfunction!(py::restore, m)?)?;
    m.add("LOW_OBS_DIM", uwsim::LOW_OBS_DIM)?;
    m.add("ACTION_DIM", uwsim::vehicle::action::ACTION_DIM)?;
    m.add("SLOT_FIELDS", batch::SLOT_FIELDS.to_vec())?;
    m.add("LOW_FEATURES", LOW_FEATURES.to_vec())?;
    m.add("HIGH_FEATURES_PER_AUV", HIGH_FEATURES_PER_AUV.to_vec())?;
    m.add("HIGH_FEATURES_TASK", HIGH_FEATURES_TASK.to_vec())?;
    Ok(())
}
