//! The Python face of [`Batch`]: numpy arrays in and out, errors as `ValueError`.

use numpy::ndarray::{ArrayView, IxDyn};
use numpy::prelude::*;
use numpy::{PyArrayDyn, PyReadonlyArray2, PyReadonlyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};
use toml::Value;
use uwsim::prior::FlightPrior;
use uwsim::vehicle::action::ACTION_DIM;
use uwsim::{LOW_OBS_DIM, high_obs_dim};

use crate::batch::{Batch, Options, Out, SLOT_FIELDS, Trail};
use crate::central::Central;
use crate::snapshot::Snapshot;
use crate::{config, reference};

fn value_error(e: String) -> PyErr {
    PyValueError::new_err(e)
}

/// K environments of one scenario behind numpy arrays (wrapped by `hmappo_env.VecEnv` and
/// `hmappo_env.parallel_env`).
#[pyclass(module = "hmappo_env._core")]
pub struct Core {
    batch: Batch,
}

#[pymethods]
impl Core {
    /// `Core(config, overrides, num_envs, autoreset, central="learned", prior="none")`:
    /// `config` a TOML path or None for the built-in paper config; `overrides` a dict of scenario
    /// fields; `central` who picks the teams ("learned": the caller, "heuristic", "random");
    /// `prior` what raw AUV actions are added to ("none", "heuristic").
    #[new]
    #[pyo3(signature = (config, overrides, num_envs, autoreset, central="learned", prior="none"))]
    fn new(
        config: Option<&str>,
        overrides: &Bound<'_, PyDict>,
        num_envs: usize,
        autoreset: bool,
        central: &str,
        prior: &str,
    ) -> PyResult<Self> {
        let options = options_of(autoreset, central, prior)?;
        let scenario = config::load(config, &overrides_of(overrides)?).map_err(value_error)?;
        let batch = Batch::new(scenario, num_envs, options).map_err(value_error)?;
        Ok(Self { batch })
    }

    /// Who picks the teams: "learned", "heuristic" or "random".
    #[getter]
    fn central(&self) -> &'static str {
        self.batch.options().central.name()
    }

    /// What raw AUV actions are added to: "none" or "heuristic".
    #[getter]
    fn prior(&self) -> String {
        prior_name(self.batch.options().prior)
    }

    /// One line on environment k: its slot, slice and team.
    fn describe(&self, k: usize) -> PyResult<String> {
        let env = self
            .batch
            .envs()
            .get(k)
            .ok_or_else(|| value_error(format!("describe: no environment {k}")))?;
        let slots = env.scenario().episode.slots_per_episode;
        if env.episode_done() {
            return Ok(format!("episode over after {slots} slots"));
        }
        let slot = format!("slot {}/{slots}", env.slot() + 1);
        if !env.in_slot() {
            return Ok(format!("{slot}: choosing a team"));
        }
        let team: Vec<String> = (0..env.num_auvs())
            .filter(|&i| env.selection()[i])
            .map(|i| format!("auv_{i}"))
            .collect();
        let delivered = (0..env.num_auvs())
            .filter(|&i| env.selection()[i] && env.transmitted(i))
            .count();
        Ok(format!(
            "{slot}, slice {}/{}: team {} ({delivered}/{} delivered)",
            env.slice(),
            env.scenario().episode.slices_per_slot,
            team.join(" "),
            team.len()
        ))
    }

    /// Pickling: the batch as plain data (`snapshot::Snapshot`), rebuilt by `_restore`.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let snap = Snapshot::of(&self.batch).map_err(value_error)?;
        let restore = py.import("hmappo_env._core")?.getattr("_restore")?;
        let o = snap.options;
        let teams: Vec<Bound<'py, PyBytes>> = snap
            .trails
            .iter()
            .map(|t| {
                PyBytes::new(
                    py,
                    &t.teams.iter().map(|&b| u8::from(b)).collect::<Vec<_>>(),
                )
            })
            .collect();
        let raws: Vec<Bound<'py, PyBytes>> = snap
            .trails
            .iter()
            .map(|t| {
                let bytes: Vec<u8> = t.raw_actions.iter().flat_map(|x| x.to_le_bytes()).collect();
                PyBytes::new(py, &bytes)
            })
            .collect();
        let args = (
            snap.scenario_toml,
            snap.num_envs,
            (o.autoreset, o.central.name(), prior_name(o.prior)),
            snap.started,
            snap.seeds,
            teams,
            raws,
        );
        Ok((restore, args.into_pyobject(py)?))
    }

    /// Environments K.
    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.num_envs()
    }

    /// AUVs N.
    #[getter]
    fn num_auvs(&self) -> usize {
        self.batch.num_auvs()
    }

    /// Width of the central AUV's observation, 6N + 6.
    #[getter]
    fn high_obs_dim(&self) -> usize {
        high_obs_dim(self.batch.num_auvs())
    }

    /// Width of one AUV's observation.
    #[getter]
    fn low_obs_dim(&self) -> usize {
        LOW_OBS_DIM
    }

    /// Width of one AUV's raw action (power, then thrust x, y, z).
    #[getter]
    fn action_dim(&self) -> usize {
        ACTION_DIM
    }

    /// Slices per slot T.
    #[getter]
    fn slices_per_slot(&self) -> usize {
        self.batch.envs()[0].scenario().episode.slices_per_slot
    }

    /// Slots per episode.
    #[getter]
    fn slots_per_episode(&self) -> usize {
        self.batch.envs()[0].scenario().episode.slots_per_episode
    }

    /// Names of the slot-outcome columns.
    #[getter]
    fn slot_fields(&self) -> Vec<&'static str> {
        SLOT_FIELDS.to_vec()
    }

    /// Whether `reset` has been called (before it, `seeds` holds no episode's seed).
    #[getter]
    fn started(&self) -> bool {
        self.batch.started()
    }

    /// The seeds of the running episodes.
    #[getter]
    fn seeds(&self) -> Vec<u64> {
        self.batch.seeds().to_vec()
    }

    /// Starts an episode in every environment; returns (high_obs, low_obs, active).
    fn reset<'py>(&mut self, py: Python<'py>, seeds: Vec<u64>) -> PyResult<Bound<'py, PyTuple>> {
        let arrays = Arrays::new(py, &self.batch);
        arrays.fill(|out| self.batch.reset(&seeds, out))?;
        let [high, low, _, _, active, _, _] = arrays.into_items();
        PyTuple::new(py, [high, low, active])
    }

    /// One step; returns (high_obs, low_obs, rewards, done, active, slot_end, slot).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        selection: PyReadonlyArray2<'py, bool>,
        actions: PyReadonlyArray3<'py, f32>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let selection = selection
            .as_slice()
            .map_err(|e| value_error(format!("selection: {e}")))?;
        let actions = actions
            .as_slice()
            .map_err(|e| value_error(format!("actions: {e}")))?;
        let arrays = Arrays::new(py, &self.batch);
        arrays.fill(|out| self.batch.step(selection, actions, out))?;
        PyTuple::new(py, arrays.into_items())
    }

    /// Restarts the environments that `which` (K flags) marks, environment k from `seeds[k]`;
    /// returns the outputs of `step`, with every environment's observations.
    fn reset_where<'py>(
        &mut self,
        py: Python<'py>,
        which: Vec<bool>,
        seeds: Vec<u64>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let arrays = Arrays::new(py, &self.batch);
        arrays.fill(|out| self.batch.reset_where(&which, &seeds, out))?;
        PyTuple::new(py, arrays.into_items())
    }

    /// The heuristic's decisions for the next step; returns (selection, actions) in the shapes
    /// `step` takes (`Batch::heuristic` says which parts are filled).
    fn heuristic<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let (k, n) = (self.batch.num_envs(), self.batch.num_auvs());
        let mut selection = vec![false; k * n];
        let mut actions = vec![0.0f32; k * n * ACTION_DIM];
        self.batch
            .heuristic(&mut selection, &mut actions)
            .map_err(value_error)?;
        PyTuple::new(
            py,
            [
                shaped(py, &selection, &[k, n])?,
                shaped(py, &actions, &[k, n, ACTION_DIM])?,
            ],
        )
    }
}

/// Fresh numpy arrays for one step's outputs, which the batch writes in place.
struct Arrays<'py> {
    high_obs: Bound<'py, PyArrayDyn<f32>>,
    low_obs: Bound<'py, PyArrayDyn<f32>>,
    rewards: Bound<'py, PyArrayDyn<f32>>,
    done: Bound<'py, PyArrayDyn<bool>>,
    active: Bound<'py, PyArrayDyn<bool>>,
    slot_end: Bound<'py, PyArrayDyn<i8>>,
    slot: Bound<'py, PyArrayDyn<f32>>,
}

impl<'py> Arrays<'py> {
    fn new(py: Python<'py>, b: &Batch) -> Self {
        let (k, n) = (b.num_envs(), b.num_auvs());
        Self {
            high_obs: PyArrayDyn::zeros(py, IxDyn(&[k, high_obs_dim(n)]), false),
            low_obs: PyArrayDyn::zeros(py, IxDyn(&[k, n, LOW_OBS_DIM]), false),
            rewards: PyArrayDyn::zeros(py, IxDyn(&[k, n + 1]), false),
            done: PyArrayDyn::zeros(py, IxDyn(&[k]), false),
            active: PyArrayDyn::zeros(py, IxDyn(&[k, n + 1]), false),
            slot_end: PyArrayDyn::zeros(py, IxDyn(&[k]), false),
            slot: PyArrayDyn::zeros(py, IxDyn(&[k, SLOT_FIELDS.len()]), false),
        }
    }

    /// Runs `f` on the arrays' memory.
    fn fill(&self, f: impl FnOnce(&mut Out<'_>) -> Result<(), String>) -> PyResult<()> {
        let mut guards = (
            self.high_obs.readwrite(),
            self.low_obs.readwrite(),
            self.rewards.readwrite(),
            self.done.readwrite(),
            self.active.readwrite(),
            self.slot_end.readwrite(),
            self.slot.readwrite(),
        );
        let mut out = Out {
            high_obs: guards.0.as_slice_mut()?,
            low_obs: guards.1.as_slice_mut()?,
            rewards: guards.2.as_slice_mut()?,
            done: guards.3.as_slice_mut()?,
            active: guards.4.as_slice_mut()?,
            slot_end: guards.5.as_slice_mut()?,
            slot: guards.6.as_slice_mut()?,
        };
        f(&mut out).map_err(value_error)
    }

    fn into_items(self) -> [Bound<'py, PyAny>; 7] {
        [
            self.high_obs.into_any(),
            self.low_obs.into_any(),
            self.rewards.into_any(),
            self.done.into_any(),
            self.active.into_any(),
            self.slot_end.into_any(),
            self.slot.into_any(),
        ]
    }
}

/// A new numpy array of `shape` holding a copy of `data`.
fn shaped<'py, T: numpy::Element + Clone>(
    py: Python<'py>,
    data: &[T],
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let view = ArrayView::from_shape(IxDyn(shape), data)
        .map_err(|e| value_error(format!("array of shape {shape:?}: {e}")))?;
    Ok(view.to_pyarray(py).into_any())
}

/// Python keyword overrides as TOML values.
fn overrides_of(d: &Bound<'_, PyDict>) -> PyResult<Vec<(String, Value)>> {
    d.iter()
        .map(|(k, v)| {
            let key: String = k.extract()?;
            let value = toml_value(&v).map_err(|e| value_error(format!("override {key}: {e}")))?;
            Ok((key, value))
        })
        .collect()
}

/// A Python bool, int, float, str or list of them as a TOML value.
fn toml_value(v: &Bound<'_, PyAny>) -> Result<Value, String> {
    if let Ok(b) = v.extract::<bool>() {
        return Ok(Value::Boolean(b));
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(Value::Integer(i));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Value::Float(x));
    }
    if let Ok(s) = v.extract::<String>() {
        return Ok(Value::String(s));
    }
    if let Ok(items) = v.cast::<PyList>() {
        return items
            .iter()
            .map(|x| toml_value(&x))
            .collect::<Result<_, _>>()
            .map(Value::Array);
    }
    if let Ok(items) = v.cast::<PyTuple>() {
        return items
            .iter()
            .map(|x| toml_value(&x))
            .collect::<Result<_, _>>()
            .map(Value::Array);
    }
    Err("expected a bool, number, string or list".to_owned())
}

/// `_restore(...)`: the batch that `Core.__reduce__` took apart (see `snapshot`).
#[pyfunction]
#[pyo3(name = "_restore")]
pub fn restore(
    scenario_toml: String,
    num_envs: usize,
    options: (bool, String, String),
    started: bool,
    seeds: Vec<u64>,
    teams: Vec<Vec<u8>>,
    raws: Vec<Vec<u8>>,
) -> PyResult<Core> {
    let (autoreset, central, prior) = options;
    let options = options_of(autoreset, &central, &prior)?;
    let trails = teams
        .into_iter()
        .zip(raws)
        .map(|(t, r)| Trail {
            teams: t.into_iter().map(|b| b != 0).collect(),
            raw_actions: r
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect(),
        })
        .collect();
    let snap = Snapshot {
        scenario_toml,
        num_envs,
        options,
        started,
        seeds,
        trails,
    };
    let batch = snap.restore().map_err(value_error)?;
    Ok(Core { batch })
}

/// The batch options of the names the Python side passes.
fn options_of(autoreset: bool, central: &str, prior: &str) -> PyResult<Options> {
    Ok(Options {
        autoreset,
        central: Central::from_name(central).map_err(value_error)?,
        prior: prior_from_name(prior).map_err(value_error)?,
    })
}

/// The prior called `name`, by `FlightPrior`'s own serde names (those of `train.low_prior`);
/// the error lists the choices.
fn prior_from_name(name: &str) -> Result<FlightPrior, String> {
    use serde::Deserialize;
    FlightPrior::deserialize(Value::String(name.to_owned()))
        .map_err(|e| format!("prior: {}", e.to_string().trim_end()))
}

/// The name `prior_from_name` reads.
fn prior_name(prior: FlightPrior) -> String {
    match Value::try_from(prior) {
        Ok(Value::String(name)) => name,
        other => unreachable!("FlightPrior serializes as a string, got {other:?}"),
    }
}

/// `reference_episode(config, overrides, seed, selections, actions)`: one episode driven
/// straight through `uwsim::Env` (not through the batch), for tests that check the Python
/// environments against the simulator itself. Returns (high_obs, low_obs, low_rewards,
/// high_rewards), one row per step of the Python env's timeline.
#[pyfunction]
#[pyo3(signature = (config, overrides, seed, selections, actions))]
pub fn reference_episode<'py>(
    py: Python<'py>,
    config: Option<&str>,
    overrides: &Bound<'py, PyDict>,
    seed: u64,
    selections: PyReadonlyArray2<'py, bool>,
    actions: PyReadonlyArray3<'py, f32>,
) -> PyResult<Bound<'py, PyTuple>> {
    let scenario = config::load(config, &overrides_of(overrides)?).map_err(value_error)?;
    let n = scenario.fleet.num_auvs;
    let sel = selections
        .as_slice()
        .map_err(|e| value_error(e.to_string()))?;
    let act = actions.as_slice().map_err(|e| value_error(e.to_string()))?;
    let ep = reference::episode(scenario, seed, sel, act).map_err(value_error)?;
    let steps = ep.high_rewards.len();
    let items = [
        shaped(py, &ep.high_obs, &[steps, high_obs_dim(n)])?,
        shaped(py, &ep.low_obs, &[steps, n, LOW_OBS_DIM])?,
        shaped(py, &ep.low_rewards, &[steps, n])?,
        shaped(py, &ep.high_rewards, &[steps])?,
    ];
    PyTuple::new(py, items)
}
