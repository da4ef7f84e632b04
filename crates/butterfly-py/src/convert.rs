//! Conversions between Python values and core types, and core errors as Python exceptions.

use butterfly_core::Error;
use nalgebra::{Dim, Matrix, RawStorage, Vector4};
use numpy::npyffi::PY_ARRAY_API;
use numpy::{Element, PyArray1, PyArray2, PyArrayDescrMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    _native,
    SimulationError,
    PyRuntimeError,
    "The simulation met a condition it cannot integrate through (for example an unbounded number of events in one step)."
);

/// A core error as the Python exception a user expects: a bad value is a `ValueError`, a value
/// of the wrong kind a `TypeError`.
pub fn to_py(err: Error) -> PyErr {
    match err {
        Error::InvalidParameter { message, .. } => PyValueError::new_err(message),
        Error::InvalidType { message, .. } => PyTypeError::new_err(message),
        Error::InvalidState(m) => PyValueError::new_err(format!("invalid state: {m}")),
        Error::Simulation(m) => SimulationError::new_err(m),
    }
}

/// A length-4 vector from any sequence of 4 numbers; the error names the argument.
pub fn vector4(name: &str, values: Vec<f64>) -> PyResult<Vector4<f64>> {
    if values.len() != 4 {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (4,) = (theta, R_c, varphi, psi) or their rates, got {} values",
            values.len()
        )));
    }
    Ok(Vector4::from_column_slice(&values))
}

/// A vector as a new numpy float64 array of shape (4,).
pub fn array4<'py>(py: Python<'py>, v: &Vector4<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A matrix as a new numpy float64 array of its shape, row-major.
pub fn array2<'py, R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &Matrix<f64, R, C, S>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect();
    Ok(PyArray2::from_vec2(py, &rows)?)
}

/// Refuses a non-finite number, naming the argument.
pub fn finite(name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!("{name} must be a finite number, got {value}")))
    }
}

/// `value` as a numpy scalar of its type (`numpy.float64`, `numpy.int64`, `numpy.bool_`): what
/// Gymnasium's own envs put in an info dict, and what readers of infos that ask for a `dtype`
/// (TorchRL's) take.
pub fn numpy_scalar<'py, T: Element + Copy>(py: Python<'py>, value: T) -> PyResult<Bound<'py, PyAny>> {
    let descr = numpy::dtype::<T>(py);
    let mut data = value;
    // SAFETY: `data` is a valid `T` that numpy copies into the new scalar during the call; the
    // descriptor is `T`'s and outlives the call; numeric scalars need no base object.
    unsafe {
        let scalar =
            PY_ARRAY_API.PyArray_Scalar(py, (&mut data as *mut T).cast(), descr.as_dtype_ptr(), std::ptr::null_mut());
        Bound::from_owned_ptr_or_err(py, scalar)
    }
}
