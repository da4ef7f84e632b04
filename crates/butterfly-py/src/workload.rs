//! The control-step workloads of `butterfly_core::workload`, timed for `butterfly_gym.bench`.

use crate::convert::{to_py, vector4};
use butterfly_core::workload::{Recorded, Regime, Workload};
use butterfly_core::Params;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Most control steps one timing may take.
const MAX_STEPS: usize = 100_000_000;

/// Wall time per 10 ms control step [s] of `steps` steps of the robot's default simulator (at
/// `tolerance`, default the default 1e-9) in the regime named `regime`: "rolling", "random" or
/// "replay" of `runs`, a list of `(q, qd, torques)` (start state and one motor torque [N m] per
/// step). Timed in Rust with the GIL released, after one step that is not timed.
#[pyfunction]
#[pyo3(signature = (regime, steps, runs = None, tolerance = None))]
pub fn control_step_seconds(
    py: Python<'_>,
    regime: &str,
    steps: usize,
    runs: Option<Vec<(Vec<f64>, Vec<f64>, Vec<f64>)>>,
    tolerance: Option<f64>,
) -> PyResult<f64> {
    if !(1..=MAX_STEPS).contains(&steps) {
        return Err(PyValueError::new_err(format!("steps = {steps} is invalid: must be in [1, {MAX_STEPS}]")));
    }
    let regime = match (regime, runs) {
        ("rolling", None) => Regime::Rolling,
        ("random", None) => Regime::Random,
        ("replay", Some(runs)) => Regime::Replay(
            runs.into_iter()
                .map(|(q, qd, torques)| Ok(Recorded { q: vector4("q", q)?, qd: vector4("qd", qd)?, torques }))
                .collect::<PyResult<_>>()?,
        ),
        (name, runs) => {
            return Err(PyValueError::new_err(format!(
                "regime = {name:?} {} is invalid: must be 'rolling' or 'random' without runs, or 'replay' with them",
                if runs.is_some() { "with runs" } else { "without runs" }
            )))
        }
    };
    let params = Params { tolerance: tolerance.unwrap_or(Params::default().tolerance), ..Params::default() };
    let mut workload = Workload::new(regime, params).map_err(to_py)?;
    py.detach(|| {
        workload.step()?;
        workload.time_per_step(steps)
    })
    .map_err(to_py)
}
