//! Python bindings of `butterfly-core`: type conversion and validation at the boundary only.
//! The physics lives in the core crate; this crate never computes any.
#![warn(missing_docs)]

mod batch;
mod convert;
mod linearization;
mod params;
mod plate;
mod simulator;
mod workload;

use pyo3::prelude::*;

/// The native module `butterfly_gym._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<batch::PyBatch>()?;
    m.add_class::<linearization::PyLinearization>()?;
    m.add_class::<params::PyParams>()?;
    m.add_class::<plate::PyPlate>()?;
    m.add_class::<simulator::PySimulator>()?;
    m.add("SimulationError", m.py().get_type::<convert::SimulationError>())?;
    m.add("BUTTERFLY_A", butterfly_core::geometry::BUTTERFLY_A)?;
    m.add("BUTTERFLY_B", butterfly_core::geometry::BUTTERFLY_B)?;
    m.add("MEASURED_COS", butterfly_core::geometry::MEASURED_COS.to_vec())?;
    m.add("MAX_TORQUE", butterfly_core::simulator::MAX_TORQUE)?;
    m.add_function(wrap_pyfunction!(workload::control_step_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(batch::check_task, m)?)?;
    batch::add_task_schema(m)?;
    Ok(())
}
