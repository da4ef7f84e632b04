//! Linearization of one step: the Jacobians of the state after `step(command, duration)` with
//! respect to the state before it and the command, by central differences of the exact step.
//!
//! In contact the state lives on a manifold (zero gap and normal speed; zero slip velocity
//! while rolling; zero frame speed while the bearing holds the frame), and the step maps that
//! manifold to itself. Perturbations are therefore taken along an orthonormal basis `T` of its
//! tangent space, each perturbed start projected back onto the manifold (`Model::project`; the
//! projection's second-order offset cancels in the central difference). The perturbed and nominal steps run
//! on a copy with the error tolerance tightened to [`TOLERANCE`], so that the integration error
//! (1e-13 relative) stays far below the perturbation's effect (h = [`STATE_STEP`]); the
//! truncation error of the differences is O(h^2), about 1e-10 relative.

use super::Simulator;
use crate::contact::Kinematics;
use crate::dynamics::Coords;
use crate::error::Error;
use crate::hybrid::{ContactMode, FrameMode, Modes};
use nalgebra::{DMatrix, SMatrix, SVector, SymmetricEigen};

/// A state `(q, q')` as one vector of 8.
pub type StateVector = SVector<f64, 8>;

/// Error tolerance of the differenced steps (the default is 1e-9).
pub const TOLERANCE: f64 = 1e-13;
/// Perturbation of the state along each unit basis vector [m, rad, m/s or rad/s].
pub const STATE_STEP: f64 = 1e-5;
/// Perturbation of the command, relative to `max(1, |command|)` [N m or rad/s].
pub const COMMAND_STEP: f64 = 1e-4;
/// Step of the central differences of the constraint functions that give the tangent space.
const CONSTRAINT_STEP: f64 = 1e-7;

/// The linearized step at a state.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// `A = D T^T` [8 x 8]: the change of the end state per change of the start state, where `D`
    /// holds the derivatives along the tangent basis `T` (for a start off the manifold, the
    /// component along it).
    pub state_jacobian: SMatrix<f64, 8, 8>,
    /// `B` [8]: the change of the end state per unit of command.
    pub command_jacobian: StateVector,
    /// Orthonormal basis `T` [8 x k] of the tangent space of the state's manifold: k = 8 in
    /// flight, 6 slipping, 5 rolling (one less each with the frame held by stiction). The reduced
    /// Jacobian is `T^T A T`.
    pub tangent: DMatrix<f64>,
    /// Whether any of the differenced steps changed mode or met an event (the step is not
    /// smooth there and the differences are not its derivative).
    pub mode_change: bool,
    /// The modes at the start.
    pub modes: Modes,
}

impl Linearization {
    /// The reduced Jacobian `T^T A T` [k x k]: the step as a map of the manifold.
    pub fn reduced(&self) -> DMatrix<f64> {
        let a = DMatrix::from_iterator(8, 8, self.state_jacobian.iter().copied());
        self.tangent.transpose() * a * &self.tangent
    }
}

fn state_vector(q: &Coords, qd: &Coords) -> StateVector {
    StateVector::from_iterator(q.iter().chain(qd.iter()).copied())
}

fn split(x: &StateVector) -> (Coords, Coords) {
    (x.fixed_rows::<4>(0).into_owned(), x.fixed_rows::<4>(4).into_owned())
}

impl Simulator {
    /// The Jacobians of one `step(command, duration)` at the current state, which is left
    /// unchanged; see the module's documentation for the method and its accuracy.
    pub fn linearize(&self, command: f64, duration: f64) -> Result<Linearization, Error> {
        let mut base = self.clone();
        base.model.params.tolerance = TOLERANCE;
        let (q, qd) = self.state();
        let modes = self.modes;
        let tangent = self.tangent_basis();
        let hint = self.point.hint;
        let run = |x: &StateVector, u: f64| -> Result<(StateVector, bool), Error> {
            let mut sim = base.clone();
            let (mut q, mut qd) = split(x);
            // back onto the manifold before set_state, which takes a gap beyond 1e-9 m for flight
            base.model.project(&mut q, &mut qd, modes, hint);
            sim.set_state(q, qd)?;
            let start_modes = sim.modes;
            sim.step(u, duration)?;
            let changed = sim.modes != modes || start_modes != modes || !sim.events.is_empty();
            let (q, qd) = sim.state();
            Ok((state_vector(&q, &qd), changed))
        };
        let x = state_vector(&q, &qd);
        let mut mode_change = false;
        let mut derivatives = DMatrix::zeros(8, tangent.ncols());
        for (j, e) in tangent.column_iter().enumerate() {
            let (plus, a) = run(&(x + e * STATE_STEP), command)?;
            let (minus, b) = run(&(x - e * STATE_STEP), command)?;
            mode_change |= a || b;
            derivatives.set_column(j, &((plus - minus) / (2.0 * STATE_STEP)));
        }
        let h = COMMAND_STEP * command.abs().max(1.0);
        let (plus, a) = run(&x, command + h)?;
        let (minus, b) = run(&x, command - h)?;
        mode_change |= a || b;
        let state_jacobian = SMatrix::<f64, 8, 8>::from_iterator((&derivatives * tangent.transpose()).iter().copied());
        Ok(Linearization { state_jacobian, command_jacobian: (plus - minus) / (2.0 * h), tangent, mode_change, modes })
    }

    /// Orthonormal basis [8 x k] of the tangent space at the current state of the manifold its
    /// modes confine it to (the null space of the constraints' Jacobian, by central differences).
    pub fn tangent_basis(&self) -> DMatrix<f64> {
        let m = &self.model;
        let hint = self.point.hint;
        let modes = self.modes;
        let constraints = |x: &StateVector| -> Vec<f64> {
            let (q, qd) = split(x);
            let mut c = Vec::with_capacity(4);
            if modes.contact != ContactMode::Flight {
                let k = Kinematics::new(&m.outline, m.radius, &q, &qd, hint);
                c.extend([k.gap, k.gap_rate]);
                if modes.contact == ContactMode::Stick {
                    c.push(k.slip_velocity);
                }
            }
            if modes.frame == FrameMode::Stuck {
                c.push(qd[0]);
            }
            c
        };
        let (q, qd) = self.state();
        let x = state_vector(&q, &qd);
        let rows = constraints(&x).len();
        if rows == 0 {
            return DMatrix::identity(8, 8);
        }
        let mut jacobian = DMatrix::zeros(rows, 8);
        for i in 0..8 {
            let e = StateVector::ith(i, CONSTRAINT_STEP);
            let (plus, minus) = (constraints(&(x + e)), constraints(&(x - e)));
            for r in 0..rows {
                jacobian[(r, i)] = (plus[r] - minus[r]) / (2.0 * CONSTRAINT_STEP);
            }
        }
        let eigen = SymmetricEigen::new(jacobian.transpose() * &jacobian);
        let mut order: Vec<usize> = (0..8).collect();
        order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
        let columns: Vec<_> = order[..8 - rows].iter().map(|&i| eigen.eigenvectors.column(i).into_owned()).collect();
        DMatrix::from_columns(&columns)
    }
}
