//! The unconstrained polar model `M(q) q'' + C(q, q') q' + G(q) = tau` of report eqs.
//! (3.26)-(3.28), with `q = (theta, R_c, varphi, psi)`:
//!
//! - `theta` [rad]: plate angle, counter-clockwise positive;
//! - `R_c` [m], `varphi` [rad]: ball centre in the plate frame, `c = R_c (sin varphi, cos varphi)`;
//! - `psi` [rad]: ball rotation relative to the plate.
//!
//! Lagrangian: `L = 1/2 J_f th'^2 + 1/2 J_b (th' + psi')^2 + 1/2 m (R_c'^2 + R_c^2 (varphi' - th')^2)
//! - m g R_c cos(varphi - theta)`.

use crate::params::Params;
use nalgebra::{Matrix4, Vector4};

/// Generalized coordinates `(theta [rad], R_c [m], varphi [rad], psi [rad])`.
pub type Coords = Vector4<f64>;

/// How the frame's acceleration is determined while integrating.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FrameMotion {
    /// The frame is free: its acceleration follows from the torques on it.
    Free,
    /// The frame's angular acceleration is prescribed [rad/s^2] (velocity drive, or a frame
    /// held by stiction with 0).
    Prescribed(f64),
}

/// Mass matrix `M(q)`, eq. (3.26).
pub fn mass_matrix(p: &Params, q: &Coords) -> Matrix4<f64> {
    let (m, jb, jf) = (p.ball_mass, p.ball_inertia, p.frame_inertia);
    let mr2 = m * q[1] * q[1];
    Matrix4::new(
        jf + jb + mr2,
        0.0,
        -mr2,
        jb, //
        0.0,
        m,
        0.0,
        0.0, //
        -mr2,
        0.0,
        mr2,
        0.0, //
        jb,
        0.0,
        0.0,
        jb,
    )
}

/// Coriolis and centripetal matrix `C(q, q')`, eq. (3.27).
pub fn coriolis_matrix(p: &Params, q: &Coords, qd: &Coords) -> Matrix4<f64> {
    let m = p.ball_mass;
    let (rc, drc) = (q[1], qd[1]);
    let w = qd[2] - qd[0];
    m * Matrix4::new(
        rc * drc,
        -rc * w,
        -rc * drc,
        0.0, //
        rc * w,
        0.0,
        -rc * w,
        0.0, //
        -rc * drc,
        rc * w,
        rc * drc,
        0.0, //
        0.0,
        0.0,
        0.0,
        0.0,
    )
}

/// Gravity vector `G(q) = dV/dq`, eq. (3.28), with `V = m g R_c cos(varphi - theta)`.
pub fn gravity_vector(p: &Params, q: &Coords) -> Coords {
    let mg = p.ball_mass * p.gravity;
    let (s, c) = (q[2] - q[0]).sin_cos();
    Vector4::new(mg * q[1] * s, mg * c, -mg * q[1] * s, 0.0)
}

/// `C(q, q') q' + G(q)` in closed form (what the integrator uses).
#[inline]
pub fn bias(p: &Params, q: &Coords, qd: &Coords) -> Coords {
    let m = p.ball_mass;
    let (rc, drc) = (q[1], qd[1]);
    let w = qd[2] - qd[0];
    let (s, c) = (q[2] - q[0]).sin_cos();
    let g = p.gravity;
    let coriolis = 2.0 * m * rc * drc * w;
    Vector4::new(-coriolis + m * g * rc * s, -m * rc * w * w + m * g * c, coriolis - m * g * rc * s, 0.0)
}

/// The inverse of the mass matrix as a linear map, for the frame free or held.
///
/// Hand-written rather than a Cholesky factorisation: the kinetic energy is diagonal in the
/// absolute rates `(theta', R_c', varphi' - theta', theta' + psi')`, so `M = T^T D T` with a
/// unit triangular `T` and the solve is exact and a handful of flops.
#[derive(Clone, Copy, Debug)]
pub struct Mobility {
    inv_jf: f64,
    inv_m: f64,
    inv_mr2: f64,
    inv_jb: f64,
    free: bool,
}

impl Mobility {
    /// The map at configuration `q` for the given frame motion.
    #[inline]
    pub fn new(p: &Params, q: &Coords, frame: FrameMotion) -> Self {
        Mobility {
            inv_jf: 1.0 / p.frame_inertia,
            inv_m: 1.0 / p.ball_mass,
            inv_mr2: 1.0 / (p.ball_mass * q[1] * q[1]),
            inv_jb: 1.0 / p.ball_inertia,
            free: matches!(frame, FrameMotion::Free),
        }
    }

    /// Accelerations caused by generalized force `f`: `M^-1 f` for a free frame; with the frame
    /// held, the ball's response alone (the frame row is 0).
    #[inline]
    pub fn apply(&self, f: &Coords) -> Coords {
        if self.free {
            let z0 = (f[0] + f[2] - f[3]) * self.inv_jf;
            let z2 = f[2] * self.inv_mr2;
            let z3 = f[3] * self.inv_jb;
            Vector4::new(z0, f[1] * self.inv_m, z2 + z0, z3 - z0)
        } else {
            Vector4::new(0.0, f[1] * self.inv_m, f[2] * self.inv_mr2, f[3] * self.inv_jb)
        }
    }
}

/// Accelerations of the unconstrained model (no contact) under frame torque `torque` [N m]
/// (all torques on the frame, motor and friction) or a prescribed frame acceleration.
#[inline]
pub fn free_accelerations(p: &Params, q: &Coords, qd: &Coords, frame: FrameMotion, torque: f64) -> Coords {
    let mut f = -bias(p, q, qd);
    let mob = Mobility::new(p, q, frame);
    match frame {
        FrameMotion::Free => {
            f[0] += torque;
            mob.apply(&f)
        }
        // a held frame leaves the ball's absolute motion alone: varphi'' and psi'' pick up alpha
        FrameMotion::Prescribed(alpha) => mob.apply(&f) + Vector4::new(alpha, 0.0, alpha, -alpha),
    }
}

/// Kinetic energy `1/2 q'^T M q'` [J].
pub fn kinetic_energy(p: &Params, q: &Coords, qd: &Coords) -> f64 {
    let w = qd[2] - qd[0];
    let spin = qd[0] + qd[3];
    0.5 * (p.frame_inertia * qd[0] * qd[0]
        + p.ball_inertia * spin * spin
        + p.ball_mass * (qd[1] * qd[1] + q[1] * q[1] * w * w))
}

/// Potential energy `m g R_c cos(varphi - theta)` [J] (zero at the axis height).
pub fn potential_energy(p: &Params, q: &Coords) -> f64 {
    p.ball_mass * p.gravity * q[1] * (q[2] - q[0]).cos()
}

/// Frame torque that produces accelerations `a` at state `(q, qd)`: row 0 of `M a + C qd + G` [N m].
/// Contact forces act on the relative coordinates only, so they do not enter it.
pub fn frame_torque(p: &Params, q: &Coords, qd: &Coords, a: &Coords) -> f64 {
    let m = mass_matrix(p, q);
    (m.row(0) * a)[0] + bias(p, q, qd)[0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn state(i: usize) -> (Coords, Coords) {
        let x = i as f64;
        (
            Vector4::new((0.7 * x).sin() * 3.0, 0.06 + 0.05 * (1.3 * x).cos().abs(), (0.4 * x).cos() * 4.0, 0.9 * x),
            Vector4::new((1.1 * x).cos(), 0.2 * (0.3 * x).sin(), 2.0 * (0.8 * x).sin(), -5.0 * (0.5 * x).cos()),
        )
    }

    fn lagrangian(p: &Params, q: &Coords, qd: &Coords) -> f64 {
        kinetic_energy(p, q, qd) - potential_energy(p, q)
    }

    /// Euler-Lagrange residual by central finite differences of the Lagrangian, independent of
    /// the closed-form matrices: d/dt dL/dq' - dL/dq along the trajectory through (q, qd, a).
    fn lagrange_residual(p: &Params, q: &Coords, qd: &Coords, a: &Coords) -> Coords {
        let (h, dt) = (1e-5, 1e-4);
        let mut out = Coords::zeros();
        for i in 0..4 {
            let e = Coords::ith(i, h);
            let dl_dv =
                |q: &Coords, qd: &Coords| (lagrangian(p, q, &(qd + e)) - lagrangian(p, q, &(qd - e))) / (2.0 * h);
            let path = |t: f64| (q + qd * t + a * (0.5 * t * t), qd + a * t);
            let ((qp, vp), (qm, vm)) = (path(dt), path(-dt));
            let ddt = (dl_dv(&qp, &vp) - dl_dv(&qm, &vm)) / (2.0 * dt);
            let dl_dq = (lagrangian(p, &(q + e), qd) - lagrangian(p, &(q - e), qd)) / (2.0 * h);
            out[i] = ddt - dl_dq;
        }
        out
    }

    #[test]
    fn matrices_satisfy_euler_lagrange_by_finite_differences() {
        let p = Params::default();
        for i in 0..40 {
            let (q, qd) = state(i);
            let a = Vector4::new((0.3 * i as f64).sin(), 0.5, -1.0, 2.0);
            let lhs = mass_matrix(&p, &q) * a + coriolis_matrix(&p, &q, &qd) * qd + gravity_vector(&p, &q);
            let fd = lagrange_residual(&p, &q, &qd, &a);
            for k in 0..4 {
                assert!(
                    (lhs[k] - fd[k]).abs() < 1e-9 + 1e-6 * lhs[k].abs(),
                    "state {i} row {k}: {} vs {}",
                    lhs[k],
                    fd[k]
                );
            }
            let closed = bias(&p, &q, &qd);
            let matrices = coriolis_matrix(&p, &q, &qd) * qd + gravity_vector(&p, &q);
            for k in 0..4 {
                assert_relative_eq!(closed[k], matrices[k], epsilon = 1e-15, max_relative = 1e-12);
            }
        }
    }

    #[test]
    fn frame_torque_is_row_zero_of_the_equations_of_motion() {
        let p = Params::default();
        for i in 0..20 {
            let (q, qd) = state(i);
            let a = Vector4::new(0.4 * (i as f64).cos(), -0.3, 1.2, 5.0 * (0.7 * i as f64).sin());
            let rows = mass_matrix(&p, &q) * a + coriolis_matrix(&p, &q, &qd) * qd + gravity_vector(&p, &q);
            assert_relative_eq!(frame_torque(&p, &q, &qd, &a), rows[0], epsilon = 1e-15, max_relative = 1e-12);
        }
    }

    #[test]
    fn mobility_inverts_the_mass_matrix() {
        let p = Params::default();
        for i in 0..20 {
            let (q, _) = state(i);
            let f = Vector4::new(0.01, -0.02, 0.003, 1e-4 * i as f64);
            let a = Mobility::new(&p, &q, FrameMotion::Free).apply(&f);
            let lu = mass_matrix(&p, &q).lu().solve(&f).unwrap();
            for k in 0..4 {
                assert_relative_eq!(a[k], lu[k], max_relative = 1e-10);
            }
            let back = mass_matrix(&p, &q) * a;
            for k in 0..4 {
                assert_relative_eq!(back[k], f[k], epsilon = 1e-15, max_relative = 1e-12);
            }
        }
    }

    #[test]
    fn prescribed_frame_accelerations_solve_the_ball_rows() {
        let p = Params::default();
        let (q, qd) = state(3);
        let alpha = 1.7;
        let a = free_accelerations(&p, &q, &qd, FrameMotion::Prescribed(alpha), 0.0);
        assert_eq!(a[0], alpha);
        let residual = mass_matrix(&p, &q) * a + bias(&p, &q, &qd);
        for k in 1..4 {
            assert!(residual[k].abs() < 1e-15, "row {k}: {}", residual[k]);
        }
    }

    #[test]
    fn free_frame_obeys_its_torque_when_ball_is_absent_of_coupling() {
        // J_f theta'' = u in free flight: the ball's rows carry no torque onto the frame
        let p = Params::default();
        let (q, qd) = state(5);
        let u = 0.02;
        let a = free_accelerations(&p, &q, &qd, FrameMotion::Free, u);
        assert_relative_eq!(a[0] * p.frame_inertia, u, max_relative = 1e-12);
    }
}
