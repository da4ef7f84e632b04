//! `Batch`: rolling-task episodes stepped in parallel into caller-owned numpy buffers.

use crate::convert::{array4, numpy_scalar, to_py, vector4};
use crate::params::PyParams;
use crate::plate::PyPlate;
use crate::simulator::{PySimulator, State};
use butterfly_core::args::Arg;
use butterfly_core::batch::{Autoreset, Batch, BatchOptions, Buffers, INFO_DIM, INFO_NAMES, INFO_STATE};
use butterfly_core::command::{Direction, COMMAND_SCALE, MAX_COMMAND_SPEED};
use butterfly_core::hybrid::ContactMode;
use butterfly_core::randomization::RobotRanges;
use butterfly_core::sensors::{AGE_SCALE, CAMERA_SCALE, SENSORS_DIM, SENSORS_LIMITS};
use butterfly_core::task::{
    AsPrimitive, Episode, Observation, TaskConfig, ENCODED_DIM, ENCODED_LIMITS, ENCODED_RATES, ENCODED_RC,
    MAX_EPISODE_STEPS, RAW_BOUND, RAW_DIM, TASK_NUMBERS,
};
use numpy::{
    AllowTypeChange, Element, IxDyn, PyArray1, PyArrayDescrMethods, PyArrayLike, PyArrayMethods, PyReadonlyArray1,
    PyReadwriteArray1, PyReadwriteArray2, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyBytes, PyDict, PyString, PyTuple};
use std::sync::Arc;

/// The robot distribution's default ranges as the dict `robot_ranges` entries are given in
/// (`plates` None: the env's own plate).
fn robot_ranges_defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let r = RobotRanges::default();
    let d = PyDict::new(py);
    let pairs = [
        ("frame_inertia", r.frame_inertia),
        ("friction_static", r.friction_static),
        ("friction_kinetic", r.friction_kinetic),
        ("restitution", r.restitution),
        ("frame_coulomb", r.frame_coulomb),
        ("ball_mass", r.ball_mass),
        ("max_torque", r.max_torque),
    ];
    for (name, [low, high]) in pairs {
        d.set_item(name, (low, high))?;
    }
    d.set_item("plates", py.None())?;
    d.set_item("outline_deviation", r.outline_deviation)?;
    d.set_item("observation_noise", (r.observation_noise[0], r.observation_noise[1]))?;
    d.set_item("latency", (r.latency[0], r.latency[1]))?;
    d.set_item("camera_latency", (r.camera_latency[0], r.camera_latency[1]))?;
    d.set_item("camera_rate", (r.camera_rate[0], r.camera_rate[1]))?;
    d.set_item("camera_noise", (r.camera_noise[0], r.camera_noise[1]))?;
    d.set_item("scale", r.scale)?;
    Ok(d)
}

/// Exports the task's schema from the core: `TASK_DEFAULTS` (each real-valued setting's
/// default, by name), `CONTACT_MODES` (the `mode` info column's names), `ENCODED_LIMITS` and
/// `RAW_BOUND`, `SENSORS_LIMITS` (the observation bounds), `ENCODED_RC` and `ENCODED_RATES` (the
/// encoded observation's scales), `CAMERA_SCALE` [m] and `AGE_SCALE` [s]
/// (the sensor observation's units), `COMMAND_SCALE` and `MAX_COMMAND_SPEED` [rad/s] (the
/// commanded speed's unit in the observation, and its limit), `MAX_EPISODE_STEPS` (the time
/// limit [control steps]), `ROBOT_RANGES` (the robot distribution's defaults, `RobotRanges`),
/// `OBSERVATION_MODES`, `DIRECTIONS` (the `direction` argument's names), and
/// `INTEGER_INFOS`, `BOOL_INFOS` (the info columns given as integers and as bools).
pub fn add_task_schema(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let defaults = PyDict::new(m.py());
    let config = TaskConfig::default();
    for setting in TASK_NUMBERS {
        defaults.set_item(setting.name, config.number(setting.name))?;
    }
    m.add("TASK_DEFAULTS", defaults)?;
    m.add("CONTACT_MODES", ContactMode::NAMES.to_vec())?;
    m.add("ENCODED_LIMITS", ENCODED_LIMITS.to_vec())?;
    m.add("ENCODED_RC", ENCODED_RC.to_vec())?;
    m.add("ENCODED_RATES", ENCODED_RATES.to_vec())?;
    m.add("RAW_BOUND", RAW_BOUND)?;
    m.add("SENSORS_LIMITS", SENSORS_LIMITS.to_vec())?;
    m.add("CAMERA_SCALE", CAMERA_SCALE)?;
    m.add("AGE_SCALE", AGE_SCALE)?;
    m.add("COMMAND_SCALE", COMMAND_SCALE)?;
    m.add("MAX_COMMAND_SPEED", MAX_COMMAND_SPEED)?;
    m.add("MAX_EPISODE_STEPS", MAX_EPISODE_STEPS)?;
    m.add("ROBOT_RANGES", robot_ranges_defaults(m.py())?)?;
    m.add("OBSERVATION_MODES", Observation::NAMES.to_vec())?;
    m.add("DIRECTIONS", Direction::NAMES.to_vec())?;
    m.add("INTEGER_INFOS", INTEGER_INFOS.to_vec())?;
    m.add("BOOL_INFOS", BOOL_INFOS.to_vec())?;
    Ok(())
}

/// A Python value as the core's task argument, converted without interpretation (the core
/// checks names and kinds: `TaskConfig::from_args`).
fn arg(value: &Bound<'_, PyAny>) -> PyResult<Arg> {
    if value.is_none() {
        return Ok(Arg::None);
    }
    if let Ok(b) = value.cast::<PyBool>() {
        return Ok(Arg::Bool(b.is_true()));
    }
    if let Ok(s) = value.cast::<PyString>() {
        return Ok(Arg::Text(s.to_str()?.to_owned()));
    }
    if let Ok(p) = value.cast::<PyPlate>() {
        return Ok(Arg::Plate(Arc::new(p.borrow().inner.clone())));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        return d
            .iter()
            .map(|(k, v)| Ok((k.str()?.to_str()?.to_owned(), arg(&v)?)))
            .collect::<PyResult<_>>()
            .map(Arg::Map);
    }
    if let Ok(v) = value.extract::<f64>() {
        return Ok(Arg::Number(v));
    }
    if let Ok(items) = value.try_iter() {
        return items.map(|item| arg(&item?)).collect::<PyResult<_>>().map(Arg::List);
    }
    Ok(Arg::Other(value.repr()?.to_str()?.to_owned()))
}

/// The task settings from keyword arguments (`TaskConfig::from_args`).
fn task_config(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<TaskConfig> {
    let args = match kwargs {
        Some(kwargs) => {
            kwargs.iter().map(|(k, v)| Ok((k.extract::<String>()?, arg(&v)?))).collect::<PyResult<Vec<_>>>()?
        }
        None => Vec::new(),
    };
    TaskConfig::from_args(&args).map_err(to_py)
}

/// The observation mode named `name` ("encoded", "raw" or "sensors"), else a `ValueError`
/// naming the argument `argument` and the valid names.
fn observation_mode(argument: &str, name: &str) -> PyResult<Observation> {
    Observation::from_name(name).ok_or_else(|| {
        PyValueError::new_err(format!("{argument} = {name:?} is invalid: must be one of {:?}", Observation::NAMES))
    })
}

/// Checks the observation mode and the rolling task's keyword arguments as a `Batch` would
/// (names, kinds, ranges) and raises the `TypeError` or `ValueError` it would; returns None.
#[pyfunction]
#[pyo3(signature = (observation_mode = "encoded", **task))]
pub fn check_task(observation_mode: &str, task: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    self::observation_mode("observation_mode", observation_mode)?;
    task_config(task).map(|_| ())
}

/// The info columns given as integers: the mode (an index into `CONTACT_MODES`) and the step's
/// event counts; the rest are floats but for those of [`BOOL_INFOS`].
const INTEGER_INFOS: [&str; 5] = ["mode", "impacts", "slip_starts", "lift_offs", "frictionless_impacts"];
/// The info columns given as bools.
const BOOL_INFOS: [&str; 1] = ["sim_error"];

/// The per-episode buffers besides the observations: rewards, terminated, truncated, reset, info.
type Scalars<'a> = (&'a mut [f64], &'a mut [bool], &'a mut [bool], &'a mut [bool], &'a mut [f64]);

/// Rolling-task episodes stepped in parallel with the GIL released.
#[pyclass(name = "Batch", module = "butterfly_gym._native")]
pub struct PyBatch {
    batch: Batch,
    raw: bool,
    params: PyParams,
    plate: PyPlate,
}

/// The info dict's keys as Python strings, made once: a single env builds one
/// dict per step, and making its keys anew cost more than filling it.
struct InfoKeys {
    columns: Vec<Py<PyString>>,
    q: Py<PyString>,
    qd: Py<PyString>,
}

impl InfoKeys {
    fn get(py: Python<'_>) -> &'static InfoKeys {
        static KEYS: PyOnceLock<InfoKeys> = PyOnceLock::new();
        KEYS.get_or_init(py, || {
            let make = |names: &[&str]| names.iter().map(|n| PyString::intern(py, n).unbind()).collect();
            InfoKeys {
                columns: make(&INFO_NAMES),
                q: PyString::intern(py, "q").unbind(),
                qd: PyString::intern(py, "qd").unbind(),
            }
        })
    }
}

/// Length of the longest observation: the longest kind's and a command.
const OBS_CAPACITY: usize = {
    let longest = if ENCODED_DIM > RAW_DIM { ENCODED_DIM } else { RAW_DIM };
    1 + if SENSORS_DIM > longest { SENSORS_DIM } else { longest }
};

/// What `step_one` returns: observation, reward, terminated, truncated (always false: the time
/// limit is `gym.make`'s wrapper), info.
type StepOne<'py> = (Bound<'py, PyAny>, f64, bool, bool, Bound<'py, PyDict>);

/// The normalized action of a single env, clipped to [-1, 1]: a float32 or float64 array of
/// shape (1,) is read as it is, anything else converted as numpy converts it to float64 (a
/// number, a nested sequence, an array of another dtype) and taken if it holds one finite real
/// number in shape (), (1,) or (1, 1).
fn single_action(action: &Bound<'_, PyAny>) -> PyResult<f64> {
    let fast = if let Ok(a) = action.cast::<PyArray1<f32>>() {
        a.get_owned(0).filter(|_| a.len() == 1).map(f64::from)
    } else if let Ok(a) = action.cast::<PyArray1<f64>>() {
        a.get_owned(0).filter(|_| a.len() == 1)
    } else {
        None
    };
    if let Some(v) = fast.filter(|v| (-1.0..=1.0).contains(v)) {
        return Ok(v);
    }
    let numeric = || PyTypeError::new_err(format!("action must be numeric with shape (1, 1), got {action}"));
    if action.cast::<PyUntypedArray>().is_ok_and(|a| a.dtype().kind() == b'c') {
        return Err(numeric());
    }
    let array: PyArrayLike<'_, f64, IxDyn, AllowTypeChange> = action.extract().map_err(|_| numeric())?;
    let view = array.as_array();
    if !matches!(view.shape(), [] | [1] | [1, 1]) {
        return Err(PyValueError::new_err(format!(
            "action must have shape (1, 1) (one normalized torque per env), got shape {:?}",
            view.shape()
        )));
    }
    let value = view.iter().next().copied().unwrap_or(f64::NAN);
    if !value.is_finite() {
        return Err(PyValueError::new_err(format!("action must be finite, got {value}")));
    }
    Ok(value.clamp(-1.0, 1.0))
}

impl PyBatch {
    /// Steps the one episode into local buffers; returns the observation as a new array.
    fn step_single<'py, T: Element + Copy + Send>(
        &mut self,
        py: Python<'py>,
        action: f64,
        reward: &mut f64,
        terminated: &mut bool,
        info: &mut [f64; INFO_DIM],
    ) -> PyResult<Bound<'py, PyArray1<T>>>
    where
        f64: AsPrimitive<T>,
    {
        let dim = self.batch.obs_dim();
        let mut obs = [0.0.as_(); OBS_CAPACITY];
        let mut final_obs = obs;
        let (mut truncated, mut reset) = (false, false);
        let batch = &mut self.batch;
        py.detach(|| {
            let out = Buffers {
                obs: &mut obs[..dim],
                final_obs: &mut final_obs[..dim],
                rewards: std::slice::from_mut(reward),
                terminated: std::slice::from_mut(terminated),
                truncated: std::slice::from_mut(&mut truncated),
                reset: std::slice::from_mut(&mut reset),
                info,
            };
            batch.step(&[action], out)
        })
        .map_err(to_py)?;
        Ok(PyArray1::from_slice(py, &obs[..dim]))
    }

    fn step_typed<T: Element + Copy + Send>(
        &mut self,
        py: Python<'_>,
        actions: &[f64],
        obs: &Bound<'_, PyAny>,
        final_obs: &Bound<'_, PyAny>,
        rest: Scalars<'_>,
    ) -> PyResult<()>
    where
        f64: AsPrimitive<T>,
    {
        let (n, dim) = (self.batch.len(), self.batch.obs_dim());
        let mut obs: PyReadwriteArray2<'_, T> = obs.extract()?;
        let mut final_obs: PyReadwriteArray2<'_, T> = final_obs.extract()?;
        for (name, shape) in [("obs", obs.shape()), ("final_obs", final_obs.shape())] {
            if shape != [n, dim] {
                return Err(PyValueError::new_err(format!(
                    "{name} buffer must have shape ({n}, {dim}), got {shape:?}"
                )));
            }
        }
        let (obs, final_obs) = (obs.as_slice_mut()?, final_obs.as_slice_mut()?);
        let (rewards, terminated, truncated, reset, info) = rest;
        let batch = &mut self.batch;
        py.detach(|| batch.step(actions, Buffers { obs, final_obs, rewards, terminated, truncated, reset, info }))
            .map_err(to_py)
    }
}

#[pymethods]
impl PyBatch {
    #[new]
    #[pyo3(signature = (num_envs, params = None, plate = None, observation = "encoded", max_episode_steps = None, autoreset = "next_step", num_threads = None, **task))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        params: Option<PyRef<'_, PyParams>>,
        plate: Option<PyRef<'_, PyPlate>>,
        observation: &str,
        max_episode_steps: Option<u64>,
        autoreset: &str,
        num_threads: Option<usize>,
        task: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let params = params.map_or_else(|| PyParams { inner: Default::default() }, |p| p.clone());
        let plate = match plate {
            Some(p) => p.clone(),
            None => PyPlate::default_butterfly()?,
        };
        let autoreset = match autoreset {
            "next_step" => Autoreset::NextStep,
            "same_step" => Autoreset::SameStep,
            "disabled" => Autoreset::Disabled,
            other => {
                return Err(PyValueError::new_err(format!(
                    "autoreset = {other:?} is invalid: must be \"next_step\", \"same_step\" or \"disabled\""
                )))
            }
        };
        let observation = observation_mode("observation_mode", observation)?;
        let raw = observation == Observation::Raw;
        let config = task_config(task)?;
        let options = BatchOptions { observation, max_steps: max_episode_steps, autoreset, threads: num_threads };
        let batch = Batch::new(num_envs, params.inner.clone(), plate.inner.clone(), config, options).map_err(to_py)?;
        Ok(PyBatch { batch, raw, params, plate })
    }

    /// Number of episodes.
    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }

    /// Length of one observation.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.batch.obs_dim()
    }

    /// Names of the scalar columns of the `info` buffer; the state `q`, `qd` follows them.
    #[staticmethod]
    fn info_names() -> Vec<&'static str> {
        INFO_NAMES.to_vec()
    }

    /// Resets episode `index`: reseeds its generator with `seed` if given, starts at `(q, qd)`
    /// if given, and writes the observation into `obs` (1-D buffer of length `obs_dim`).
    #[pyo3(signature = (index, obs, seed = None, q = None, qd = None))]
    fn reset(
        &mut self,
        index: usize,
        obs: &Bound<'_, PyAny>,
        seed: Option<u64>,
        q: Option<Vec<f64>>,
        qd: Option<Vec<f64>>,
    ) -> PyResult<()> {
        let state = match (q, qd) {
            (Some(q), Some(qd)) => Some((vector4("q", q)?, vector4("qd", qd)?)),
            (None, None) => None,
            _ => return Err(PyValueError::new_err("give both q and qd, or neither")),
        };
        if self.raw {
            let mut out: PyReadwriteArray1<'_, f64> = obs.extract()?;
            self.batch.reset(index, seed, state, out.as_slice_mut()?).map_err(to_py)
        } else {
            let mut out: PyReadwriteArray1<'_, f32> = obs.extract()?;
            self.batch.reset(index, seed, state, out.as_slice_mut()?).map_err(to_py)
        }
    }

    /// One control step of all episodes under `actions` (float64, one per episode), writing
    /// into the given buffers (obs and final_obs: float32, or float64 when raw).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray1<'_, f64>,
        obs: &Bound<'_, PyAny>,
        final_obs: &Bound<'_, PyAny>,
        mut rewards: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut reset: PyReadwriteArray1<'_, bool>,
        mut info: PyReadwriteArray2<'_, f64>,
    ) -> PyResult<()> {
        let n = self.batch.len();
        if info.shape() != [n, INFO_DIM] {
            return Err(PyValueError::new_err(format!("info buffer must have shape ({n}, {INFO_DIM})")));
        }
        let actions = actions.as_slice()?;
        let rest = (
            rewards.as_slice_mut()?,
            terminated.as_slice_mut()?,
            truncated.as_slice_mut()?,
            reset.as_slice_mut()?,
            info.as_slice_mut()?,
        );
        if self.raw {
            self.step_typed::<f64>(py, actions, obs, final_obs, rest)
        } else {
            self.step_typed::<f32>(py, actions, obs, final_obs, rest)
        }
    }

    /// One control step of a one-episode batch under `action` (normalized, checked as
    /// `ButterflyRollEnv.step` documents), returned the way a single env returns it:
    /// `(obs, reward, terminated, False, info)`, `obs` a new float32 array (float64 when raw)
    /// and `info` as `ButterflyRollEnv.step` documents it.
    fn step_one<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<StepOne<'py>> {
        if self.batch.len() != 1 {
            return Err(PyValueError::new_err(format!(
                "step_one needs a batch of 1 episode, not {}",
                self.batch.len()
            )));
        }
        let action = single_action(action)?;
        let mut info = [0.0; INFO_DIM];
        let (mut reward, mut terminated) = (0.0, false);
        let obs = if self.raw {
            self.step_single::<f64>(py, action, &mut reward, &mut terminated, &mut info)?.into_any()
        } else {
            self.step_single::<f32>(py, action, &mut reward, &mut terminated, &mut info)?.into_any()
        };
        let dict = self.info_dict(py, &info)?;
        Ok((obs, reward, terminated, false, dict))
    }

    /// Every episode's observation in `observation` mode ("encoded", "raw" or "sensors"; float64
    /// for "raw", else float32), shape (num_envs, dim), as an env of that mode would observe it
    /// now: for example the exact state of a sensor batch, for a teacher that reads it.
    fn observe_as<'py>(&mut self, py: Python<'py>, observation: &str) -> PyResult<Bound<'py, PyAny>> {
        let kind = observation_mode("observation", observation)?;
        let (n, dim) = (self.batch.len(), self.batch.config().obs_dim(kind));
        let shape = [n, dim];
        if kind == Observation::Raw {
            let mut out = vec![0.0f64; n * dim];
            self.batch.observe_as(kind, &mut out).map_err(to_py)?;
            return Ok(numpy::PyArray1::from_vec(py, out).reshape(shape)?.into_any());
        }
        let mut out = vec![0.0f32; n * dim];
        self.batch.observe_as(kind, &mut out).map_err(to_py)?;
        Ok(numpy::PyArray1::from_vec(py, out).reshape(shape)?.into_any())
    }

    /// The info dict of episode `index` as a reset leaves it (`ButterflyRollEnv.reset`'s info).
    fn info<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyDict>> {
        let mut row = [0.0; INFO_DIM];
        self.batch.info(index, &mut row).map_err(to_py)?;
        self.info_dict(py, &row)
    }

    /// State `(q, qd)` of episode `index`.
    fn state<'py>(&self, py: Python<'py>, index: usize) -> PyResult<State<'py>> {
        let (q, qd) = self.episode(index)?.sim.state();
        Ok((array4(py, &q), array4(py, &qd)))
    }

    /// A copy of the simulator of episode `index` (for rendering and analysis).
    fn simulator(&self, index: usize) -> PyResult<PySimulator> {
        let sim = self.episode(index)?.sim.clone();
        let params = PyParams { inner: sim.model().params.clone() };
        let outline = sim.model().outline.as_ref();
        let plate = if *outline == self.plate.inner { self.plate.clone() } else { PyPlate::from_outline(outline) };
        Ok(PySimulator::from_parts(sim, params, plate))
    }

    /// Torque limit of episode `index` [N m] (randomized with domain randomization).
    fn max_torque(&self, index: usize) -> PyResult<f64> {
        Ok(self.episode(index)?.max_torque())
    }

    /// Sets the width of the robot distribution for the episodes that start from now on (a
    /// curriculum): `scale` in [0, 1], see `robot_ranges`.
    fn set_robot_scale(&mut self, scale: f64) -> PyResult<()> {
        let mut config = self.batch.config().clone();
        let Some(robot) = config.robot.as_mut() else {
            return Err(PyValueError::new_err("set_robot_scale needs domain_randomization='robot'"));
        };
        if !(0.0..=1.0).contains(&scale) {
            return Err(PyValueError::new_err(format!("scale = {scale} is invalid: must be in [0, 1]")));
        }
        robot.scale = scale;
        self.batch.set_config(config).map_err(to_py)
    }

    /// Sets the rolling speed the reward tracks [rad/s] (None: maximal progress) from the next
    /// step on, in every episode (a curriculum on the gait).
    #[pyo3(signature = (speed))]
    fn set_target_speed(&mut self, speed: Option<f64>) -> PyResult<()> {
        let mut config = self.batch.config().clone();
        config.target_speed = speed;
        self.batch.set_config(config).map_err(to_py)
    }

    /// Width of the robot distribution (None without it).
    fn robot_scale(&self) -> Option<f64> {
        self.batch.config().robot.as_ref().map(|r| r.scale)
    }

    /// Sensing delay of episode `index` [control steps] (drawn by the robot distribution).
    fn latency(&self, index: usize) -> PyResult<usize> {
        Ok(self.episode(index)?.latency())
    }

    /// Observation noise scale of episode `index` (drawn by the robot distribution).
    fn observation_noise(&self, index: usize) -> PyResult<f64> {
        Ok(self.episode(index)?.observation_noise())
    }

    /// The sensors of episode `index` (drawn by the robot distribution): `encoder_resolution`
    /// [rad], `camera_rate` [Hz], `camera_latency` [s], `camera_noise` [m].
    fn sensors<'py>(&self, py: Python<'py>, index: usize) -> PyResult<Bound<'py, PyDict>> {
        let s = self.episode(index)?.sensor_spec();
        let dict = PyDict::new(py);
        dict.set_item("encoder_resolution", s.encoder_resolution)?;
        dict.set_item("camera_rate", s.camera_rate)?;
        dict.set_item("camera_latency", s.camera_latency)?;
        dict.set_item("camera_noise", s.camera_noise)?;
        Ok(dict)
    }

    /// Pickles the whole batch (episodes, generators, bookkeeping): the copy continues bit for bit.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py.get_type::<PyBatch>().getattr("_restore")?;
        let bytes = PyBytes::new(py, &self.batch.to_bytes());
        Ok((restore, (bytes, self.params.clone(), self.plate.clone()).into_pyobject(py)?))
    }

    /// A batch from the bytes of `__reduce__` (for unpickling).
    #[staticmethod]
    fn _restore(bytes: &[u8], params: PyRef<'_, PyParams>, plate: PyRef<'_, PyPlate>) -> PyResult<Self> {
        let batch = Batch::from_bytes(bytes).map_err(to_py)?;
        Ok(PyBatch {
            raw: batch.observation() == Observation::Raw,
            batch,
            params: params.clone(),
            plate: plate.clone(),
        })
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Self> {
        let batch = self.batch.clone();
        Ok(PyBatch { batch, raw: self.raw, params: self.params.clone(), plate: self.plate.clone() })
    }

    /// Base parameters of the batch (before domain randomization).
    #[getter]
    fn params(&self) -> PyParams {
        self.params.clone()
    }
}

impl PyBatch {
    /// An info row as a dict of numpy scalars (the mode's index in `CONTACT_MODES` and the event
    /// counts as int64, `sim_error` as bool, the rest float64) and the state `q`, `qd`.
    fn info_dict<'py>(&self, py: Python<'py>, row: &[f64; INFO_DIM]) -> PyResult<Bound<'py, PyDict>> {
        let keys = InfoKeys::get(py);
        let dict = PyDict::new(py);
        for ((name, key), &value) in INFO_NAMES.iter().zip(&keys.columns).zip(row) {
            let key = key.bind(py);
            match *name {
                name if INTEGER_INFOS.contains(&name) => dict.set_item(key, numpy_scalar(py, value as i64)?)?,
                name if BOOL_INFOS.contains(&name) => dict.set_item(key, numpy_scalar(py, value != 0.0)?)?,
                _ => dict.set_item(key, numpy_scalar(py, value)?)?,
            }
        }
        dict.set_item(keys.q.bind(py), PyArray1::from_slice(py, &row[INFO_STATE..INFO_STATE + 4]))?;
        dict.set_item(keys.qd.bind(py), PyArray1::from_slice(py, &row[INFO_STATE + 4..]))?;
        Ok(dict)
    }

    fn episode(&self, index: usize) -> PyResult<&Episode> {
        self.batch.episode(index).map_err(to_py)
    }
}
