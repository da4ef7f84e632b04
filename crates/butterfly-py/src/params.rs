//! `Params`: the robot's and integrator's parameters as an immutable Python object.

use crate::convert::to_py;
use butterfly_core::{FrameDrive, Params};
use pyo3::exceptions::{PyAttributeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// Generates the by-name access to the numeric fields of `Params`, so the list of fields
/// exists once here (their meaning, units and defaults are documented on the core struct).
macro_rules! numeric_fields {
    ($($field:ident),* $(,)?) => {
        const NUMERIC: &[&str] = &[$(stringify!($field)),*];
        fn get_numeric(p: &Params, name: &str) -> Option<f64> {
            match name { $(stringify!($field) => Some(p.$field),)* _ => None }
        }
        fn set_numeric(p: &mut Params, name: &str, value: f64) -> bool {
            match name { $(stringify!($field) => { p.$field = value; true })* _ => false }
        }
    };
}

numeric_fields!(
    ball_mass,
    ball_radius,
    plate_distance,
    ball_inertia,
    frame_inertia,
    gravity,
    friction_static,
    friction_kinetic,
    restitution,
    frame_viscous,
    frame_coulomb,
    frame_torque_bias,
    rolling_resistance,
    rolling_resistance_rate,
    rolling_damping,
    time_step,
    tolerance,
    event_tolerance,
    capture_speed,
);

fn drive_name(d: FrameDrive) -> &'static str {
    match d {
        FrameDrive::Torque => "torque",
        FrameDrive::Velocity => "velocity",
    }
}

/// Physical and numerical parameters, SI units; immutable. `Params(**fields)` with any subset
/// of the fields, the rest at their defaults; `p.replace(**changes)` gives a modified copy.
#[pyclass(name = "Params", module = "butterfly_gym._native", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyParams {
    pub inner: Params,
}

impl PyParams {
    fn with(base: &Params, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut p = base.clone();
        if let Some(kwargs) = kwargs {
            for (key, value) in kwargs.iter() {
                let name: String = key.extract()?;
                if name == "frame_drive" {
                    let drive: String = value
                        .extract()
                        .map_err(|_| PyTypeError::new_err("frame_drive must be a str: \"torque\" or \"velocity\""))?;
                    p.frame_drive = match drive.as_str() {
                        "torque" => FrameDrive::Torque,
                        "velocity" => FrameDrive::Velocity,
                        other => {
                            return Err(PyValueError::new_err(format!(
                                "frame_drive = {other:?} is invalid: must be \"torque\" or \"velocity\""
                            )))
                        }
                    };
                    continue;
                }
                if !NUMERIC.contains(&name.as_str()) {
                    return Err(PyTypeError::new_err(format!(
                        "Params got an unexpected field {name:?}; fields are {}, frame_drive",
                        NUMERIC.join(", ")
                    )));
                }
                let v: f64 = value.extract().map_err(|_| {
                    PyTypeError::new_err(format!(
                        "{name} must be a real number, got {}",
                        value.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                    ))
                })?;
                set_numeric(&mut p, &name, v);
            }
        }
        p.validate().map_err(to_py)?;
        Ok(PyParams { inner: p })
    }
}

#[pymethods]
impl PyParams {
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::with(&Params::default(), fields)
    }

    /// A copy with the given fields changed (validated).
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::with(&self.inner, changes)
    }

    /// All fields as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for name in NUMERIC {
            d.set_item(name, get_numeric(&self.inner, name))?;
        }
        d.set_item("frame_drive", drive_name(self.inner.frame_drive))?;
        Ok(d)
    }

    /// The range of each validated numeric field: name -> `(low, high, low_closed, unit)`, the
    /// field valid in `[low, high]` (`(low, high]` where not `low_closed`); a few relations
    /// between fields are checked besides (`plate_distance < 2 ball_radius`, `friction_kinetic
    /// <= friction_static`, `frame_viscous <= MAX_FRAME_DAMPING_RATE frame_inertia`).
    #[staticmethod]
    fn ranges(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        for r in Params::field_ranges() {
            d.set_item(r.name, (r.low, r.high, r.low_closed, r.unit))?;
        }
        Ok(d)
    }

    /// Names of all fields, in definition order.
    #[staticmethod]
    fn fields() -> Vec<&'static str> {
        NUMERIC.iter().copied().chain(std::iter::once("frame_drive")).collect()
    }

    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        if name == "frame_drive" {
            return Ok(drive_name(self.inner.frame_drive).into_pyobject(py)?.into_any().unbind());
        }
        match get_numeric(&self.inner, name) {
            Some(v) => Ok(v.into_pyobject(py)?.into_any().unbind()),
            None => Err(PyAttributeError::new_err(format!("'Params' object has no attribute {name:?}"))),
        }
    }

    /// Effective rolling radius `R = sqrt(R_b^2 - (d/2)^2)` [m].
    #[getter]
    fn effective_radius(&self) -> f64 {
        self.inner.effective_radius()
    }

    /// Groove factor `R_b / R` [-]: the edge normal forces add up to `lambda_n R_b / R`.
    #[getter]
    fn groove_factor(&self) -> f64 {
        self.inner.groove_factor()
    }

    /// `k = J_b / (m_b R^2)` [-].
    #[getter]
    fn inertia_ratio(&self) -> f64 {
        self.inner.inertia_ratio()
    }

    fn __getnewargs_ex__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        Ok((PyTuple::empty(py), self.to_dict(py)?))
    }

    fn __repr__(&self) -> String {
        let fields: Vec<String> =
            NUMERIC.iter().map(|n| format!("{n}={:?}", get_numeric(&self.inner, n).unwrap_or(f64::NAN))).collect();
        format!("Params({}, frame_drive={:?})", fields.join(", "), drive_name(self.inner.frame_drive))
    }
}
