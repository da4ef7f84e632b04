//! `Linearization`: the Jacobians of one step as numpy arrays.

use crate::convert::array2;
use butterfly_core::simulator::Linearization;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyList;

/// The linearized step of `Simulator.linearize`: unpacks as `A, B`.
#[pyclass(name = "Linearization", module = "butterfly_gym._native", frozen)]
pub struct PyLinearization {
    inner: Linearization,
}

impl From<Linearization> for PyLinearization {
    fn from(inner: Linearization) -> Self {
        PyLinearization { inner }
    }
}

#[pymethods]
impl PyLinearization {
    /// `A` (8, 8): change of the end state `(q, qd)` per change of the start state; on the
    /// contact manifold `A = D T^T` with `D` the derivatives along the tangent basis `T`.
    #[getter(A)]
    fn state_jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.inner.state_jacobian)
    }

    /// `B` (8,): change of the end state per unit of command [per N m, or per rad/s in velocity
    /// drive].
    #[getter(B)]
    fn command_jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        Ok(numpy::PyArray1::from_slice(py, self.inner.command_jacobian.as_slice()))
    }

    /// Orthonormal basis `T` (8, k) of the tangent space of the start state's manifold: k = 8 in
    /// flight, 6 slipping, 5 rolling, one less with the frame held by stiction.
    #[getter]
    fn tangent<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.inner.tangent)
    }

    /// The reduced Jacobian `T^T A T` (k, k): the step as a map of the manifold.
    #[getter]
    fn reduced<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &self.inner.reduced())
    }

    /// Whether a perturbed step changed mode or met an event (the step is not smooth there).
    #[getter]
    fn mode_change(&self) -> bool {
        self.inner.mode_change
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pair = PyList::new(py, [self.state_jacobian(py)?.into_any(), self.command_jacobian(py)?.into_any()])?;
        pair.try_iter().map(|it| it.into_any())
    }

    fn __repr__(&self) -> String {
        format!(
            "Linearization(tangent dimension {}, mode_change={})",
            self.inner.tangent.ncols(),
            if self.inner.mode_change { "True" } else { "False" }
        )
    }
}
