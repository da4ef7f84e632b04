//! `Simulator`: the event-driven simulator, stepping with the GIL released.

use crate::convert::{array2, array4, finite, to_py, vector4};
use crate::linearization::PyLinearization;
use crate::params::PyParams;
use crate::plate::PyPlate;
use butterfly_core::dynamics;
use butterfly_core::{ContactMode, EventKind, FrameMode, Simulator, EVENT_KINDS};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};

const KINDS: [(EventKind, &str); EVENT_KINDS] = [
    (EventKind::Impact, "impact"),
    (EventKind::LiftOff, "lift_off"),
    (EventKind::SlipStart, "slip_start"),
    (EventKind::StickStart, "stick_start"),
    (EventKind::SlipReversal, "slip_reversal"),
    (EventKind::FrameStick, "frame_stick"),
    (EventKind::FrameRelease, "frame_release"),
    (EventKind::Inconsistent, "inconsistent"),
    (EventKind::FrictionlessImpact, "frictionless_impact"),
];

fn kind_name(kind: EventKind) -> &'static str {
    KINDS.iter().find(|(k, _)| *k == kind).map_or("unknown", |(_, n)| n)
}

pub type State<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);
type EventRecord<'py> = (f64, &'static str, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Event-driven simulator of the Butterfly robot's polar model `q = (theta, R_c, varphi, psi)`.
#[pyclass(name = "Simulator", module = "butterfly_gym._native")]
#[derive(Clone)]
pub struct PySimulator {
    sim: Simulator,
    params: PyParams,
    plate: PyPlate,
}

impl PySimulator {
    /// Wraps a core simulator with the Python objects of its parameters and plate.
    pub fn from_parts(sim: Simulator, params: PyParams, plate: PyPlate) -> Self {
        PySimulator { sim, params, plate }
    }
}

#[pymethods]
impl PySimulator {
    #[new]
    #[pyo3(signature = (params = None, plate = None))]
    fn new(params: Option<PyRef<'_, PyParams>>, plate: Option<PyRef<'_, PyPlate>>) -> PyResult<Self> {
        let params = match params {
            Some(p) => p.clone(),
            None => PyParams { inner: Default::default() },
        };
        let plate = match plate {
            Some(p) => p.clone(),
            None => PyPlate::default_butterfly()?,
        };
        let sim = Simulator::new(params.inner.clone(), plate.inner.clone()).map_err(to_py)?;
        Ok(PySimulator { sim, params, plate })
    }

    /// Ball at rest in contact with its centre at `varphi` [rad], frame at `theta` [rad]:
    /// `(q, qd)` as numpy arrays. Does not change the simulator's state.
    #[pyo3(signature = (varphi = 0.0, theta = 0.0))]
    fn rest_state<'py>(&self, py: Python<'py>, varphi: f64, theta: f64) -> PyResult<State<'py>> {
        let (q, qd) = self.sim.rest_state(finite("varphi", varphi)?, finite("theta", theta)?);
        Ok((array4(py, &q), array4(py, &qd)))
    }

    /// Ball rolling in contact at `varphi` [rad] with rate `varphi_rate` [rad/s] relative to the
    /// plate, frame at `theta` [rad] turning at `theta_rate` [rad/s]: `(q, qd)` with the
    /// no-slip spin. Does not change the simulator's state.
    #[pyo3(signature = (varphi = 0.0, theta = 0.0, varphi_rate = 0.0, theta_rate = 0.0))]
    fn rolling_state<'py>(
        &self,
        py: Python<'py>,
        varphi: f64,
        theta: f64,
        varphi_rate: f64,
        theta_rate: f64,
    ) -> PyResult<State<'py>> {
        let (q, qd) = self.sim.rolling_state(
            finite("varphi", varphi)?,
            finite("theta", theta)?,
            finite("varphi_rate", varphi_rate)?,
            finite("theta_rate", theta_rate)?,
        );
        Ok((array4(py, &q), array4(py, &qd)))
    }

    /// Sets `q = (theta, R_c, varphi, psi)` and `qd`; ValueError on NaN or penetration.
    fn set_state(&mut self, q: Vec<f64>, qd: Vec<f64>) -> PyResult<()> {
        let (q, qd) = (vector4("q", q)?, vector4("qd", qd)?);
        self.sim.set_state(q, qd).map_err(to_py)
    }

    /// `(q, qd)` as new numpy float64 arrays of shape (4,).
    fn state<'py>(&self, py: Python<'py>) -> State<'py> {
        let (q, qd) = self.sim.state();
        (array4(py, &q), array4(py, &qd))
    }

    /// Advances by `duration` [s] under `command`: torque [N m], or frame speed [rad/s] in
    /// velocity drive. Releases the GIL while integrating.
    fn step(&mut self, py: Python<'_>, command: f64, duration: f64) -> PyResult<()> {
        let sim = &mut self.sim;
        py.detach(|| sim.step(command, duration)).map_err(to_py)
    }

    /// The Jacobians of one `step(command, duration)` at the current state, which stays as it
    /// is: a `Linearization` that unpacks as `A, B = sim.linearize(command, duration)` and
    /// carries the tangent basis of the contact manifold and whether a mode changed inside the
    /// step. Central differences of the exact step along the tangent basis (h = 1e-5) at error
    /// tolerance 1e-13: about 1e-9 relative. Releases the GIL.
    fn linearize(&self, py: Python<'_>, command: f64, duration: f64) -> PyResult<PyLinearization> {
        let sim = &self.sim;
        let lin = py.detach(|| sim.linearize(command, duration)).map_err(to_py)?;
        Ok(PyLinearization::from(lin))
    }

    /// Simulated time [s].
    #[getter]
    fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Contact mode: "flight", "stick" (rolling) or "slip".
    #[getter]
    fn mode(&self) -> &'static str {
        match self.sim.modes().contact {
            ContactMode::Flight => "flight",
            ContactMode::Stick => "stick",
            ContactMode::Slip(_) => "slip",
        }
    }

    /// Frame bearing mode: "free", "stuck" (held by stiction) or "driven" (velocity drive).
    #[getter]
    fn frame_mode(&self) -> &'static str {
        match self.sim.modes().frame {
            FrameMode::Free(_) => "free",
            FrameMode::Stuck => "stuck",
            FrameMode::Driven => "driven",
        }
    }

    /// Signed ball-plate gap [m] (0 in contact, negative would be penetration).
    fn gap(&self) -> f64 {
        self.sim.gap()
    }

    /// Contact angle `phi_p` [rad] of the outline point closest to the ball centre.
    fn contact_angle(&self) -> f64 {
        self.sim.contact_angle()
    }

    /// In-plane normal force `lambda_n` [N] (0 in flight); the edges push `lambda_n R_b / R`.
    fn normal_force(&self) -> f64 {
        self.sim.normal_force()
    }

    /// Friction force `lambda_t` [N] on the ball along the outline tangent (0 in flight).
    fn friction_force(&self) -> f64 {
        self.sim.friction_force()
    }

    /// Slip velocity [m/s] of the ball at the contact relative to the plate (0 while rolling).
    fn slip_velocity(&self) -> f64 {
        self.sim.slip_velocity()
    }

    /// Kinetic + potential energy of ball and frame [J].
    fn energy(&self) -> f64 {
        self.sim.energy()
    }

    /// Stuck frame: bearing torque holding it; velocity drive: motor torque; free frame:
    /// bearing friction torque [N m].
    fn frame_torque(&self) -> f64 {
        self.sim.frame_torque()
    }

    /// `q''` of the unconstrained model (no contact, free frame, no bearing friction) under
    /// motor torque `torque` [N m].
    #[pyo3(signature = (q, qd, torque = 0.0))]
    fn free_accelerations<'py>(
        &self,
        py: Python<'py>,
        q: Vec<f64>,
        qd: Vec<f64>,
        torque: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (vector4("q", q)?, vector4("qd", qd)?);
        Ok(array4(py, &self.sim.free_accelerations(&q, &qd, finite("torque", torque)?)))
    }

    /// Mass matrix `M(q)`, report eq. (3.26).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &dynamics::mass_matrix(&self.params.inner, &vector4("q", q)?))
    }

    /// Coriolis matrix `C(q, qd)`, report eq. (3.27).
    fn coriolis_matrix<'py>(&self, py: Python<'py>, q: Vec<f64>, qd: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array2(py, &dynamics::coriolis_matrix(&self.params.inner, &vector4("q", q)?, &vector4("qd", qd)?))
    }

    /// Gravity vector `G(q)`, report eq. (3.28).
    fn gravity_vector<'py>(&self, py: Python<'py>, q: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(array4(py, &dynamics::gravity_vector(&self.params.inner, &vector4("q", q)?)))
    }

    /// Events of the last `step`, in time order: list of `(time [s], kind, q, qd)` with the
    /// state at the event (after any impulse).
    #[getter]
    fn last_events<'py>(&self, py: Python<'py>) -> Vec<EventRecord<'py>> {
        self.sim.events().iter().map(|e| (e.time, kind_name(e.kind), array4(py, &e.q), array4(py, &e.qd))).collect()
    }

    /// Accelerations `q''` at the current state in the current modes, under the last command.
    fn accelerations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array4(py, &self.sim.accelerations())
    }

    /// Counts of each kind of event since construction.
    #[getter]
    fn event_counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (kind, name) in KINDS {
            d.set_item(name, self.sim.count(kind))?;
        }
        Ok(d)
    }

    /// The parameters.
    #[getter]
    fn params(&self) -> PyParams {
        self.params.clone()
    }

    /// The plate.
    #[getter]
    fn plate(&self) -> PyPlate {
        self.plate.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Pickles the whole simulator: the copy continues bit for bit.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py.get_type::<PySimulator>().getattr("_restore")?;
        let bytes = PyBytes::new(py, &self.sim.to_bytes());
        Ok((restore, (bytes, self.plate.clone()).into_pyobject(py)?))
    }

    /// A simulator from the bytes of `__reduce__` on `plate` (for unpickling).
    #[staticmethod]
    fn _restore(bytes: &[u8], plate: PyRef<'_, PyPlate>) -> PyResult<Self> {
        let sim = Simulator::from_bytes(bytes).map_err(to_py)?;
        let params = PyParams { inner: sim.model().params.clone() };
        Ok(PySimulator { sim, params, plate: plate.clone() })
    }

    fn __repr__(&self) -> String {
        format!("Simulator(t={:.6} s, mode={:?}, plate={})", self.sim.time(), self.mode(), self.plate.__repr__())
    }
}
