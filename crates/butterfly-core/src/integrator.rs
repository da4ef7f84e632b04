//! A small allocation-free integrator: the fifth-order Dormand-Prince method on `(q, q')` with
//! its embedded error estimate, and Illinois root finding on the step length to locate events.
//!
//! Hand-written rather than taken from an ODE crate: each step must reuse the acceleration of
//! its start point (computed there anyway for the event functions), take the last stage of its
//! error estimate from the end point after the projection onto the constraint manifold (so the
//! estimate costs no evaluation), be restarted from the same start with a shorter length while
//! an event is located, and allocate nothing; the available crates (ode_solvers, diffsol)
//! allocate per step and offer no such restart.

use crate::dynamics::Coords;

/// Weights of the error estimate `b - b*` of stages 1..6; stage 7 (the end point) has -1/40.
const ERROR_WEIGHTS: [f64; 6] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0];
/// Weight of the end point's rate and acceleration in the error estimate.
pub const END_ERROR_WEIGHT: f64 = -1.0 / 40.0;

/// The end of one Dormand-Prince step and the part of its error estimate from stages 1..6.
#[derive(Clone, Copy, Debug)]
pub struct Dopri5Step {
    /// Coordinates at the end of the step.
    pub q: Coords,
    /// Rates at the end of the step.
    pub qd: Coords,
    /// `h sum_i e_i k_i` over stages 1..6 for the coordinates; add `h END_ERROR_WEIGHT v_end`.
    pub error_q: Coords,
    /// The same for the rates; add `h END_ERROR_WEIGHT a_end`.
    pub error_v: Coords,
}

/// One step of length `h` [s] of the fifth-order Dormand-Prince method from `(q, qd)` whose
/// acceleration `a0` is known: five new evaluations of `accel`, which takes the stage's time
/// offset [s], state and the stage value of a scalar `x` carried along, and returns the
/// acceleration and the rate of `x` (the contact angle, whose stage values are the stages'
/// contact points; `x0` and `x_rate0` at the start). Returns the end and `x` there.
#[inline]
pub fn dopri5(
    q: &Coords,
    qd: &Coords,
    a0: &Coords,
    (x0, x_rate0): (f64, f64),
    h: f64,
    mut accel: impl FnMut(f64, &Coords, &Coords, f64) -> (Coords, f64),
) -> (Dopri5Step, f64) {
    const C: [f64; 5] = [0.2, 0.3, 0.8, 8.0 / 9.0, 1.0];
    const A: [[f64; 6]; 6] = [
        [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
    ];
    let mut kq = [Coords::zeros(); 6];
    let mut kv = [Coords::zeros(); 6];
    let mut kx = [0.0; 6];
    (kq[0], kv[0], kx[0]) = (*qd, *a0, x_rate0);
    for stage in 0..5 {
        let (mut qs, mut vs, mut xs) = (*q, *qd, x0);
        for j in 0..=stage {
            qs += kq[j] * (h * A[stage][j]);
            vs += kv[j] * (h * A[stage][j]);
            xs += kx[j] * (h * A[stage][j]);
        }
        kq[stage + 1] = vs;
        (kv[stage + 1], kx[stage + 1]) = accel(C[stage] * h, &qs, &vs, xs);
    }
    let (mut q1, mut v1, mut x1) = (*q, *qd, x0);
    let (mut error_q, mut error_v) = (Coords::zeros(), Coords::zeros());
    for j in 0..6 {
        q1 += kq[j] * (h * A[5][j]);
        v1 += kv[j] * (h * A[5][j]);
        x1 += kx[j] * (h * A[5][j]);
        error_q += kq[j] * (h * ERROR_WEIGHTS[j]);
        error_v += kv[j] * (h * ERROR_WEIGHTS[j]);
    }
    (Dopri5Step { q: q1, qd: v1, error_q, error_v }, x1)
}

/// Locates the first root of `f` on `[0, h]` given `f(h) < 0`, by the Illinois variant of
/// regula falsi; returns the end of the final bracket where `f < 0` (so the event has
/// happened), the bracket being narrower than `tolerance` [s]. Returns 0 when `f(0) < 0`.
pub fn locate_event(f0: f64, fh: f64, h: f64, tolerance: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    if f0 < 0.0 {
        return 0.0;
    }
    let (mut lo, mut flo, mut hi, mut fhi) = (0.0, f0, h, fh);
    let mut side = 0i8;
    for _ in 0..200 {
        if hi - lo <= tolerance {
            break;
        }
        let secant = hi - fhi * (hi - lo) / (fhi - flo);
        // keep the trial point inside the bracket and away from its ends
        let margin = 0.01 * (hi - lo);
        let t = if secant.is_finite() {
            secant.clamp(lo + margin.min(0.5 * tolerance), hi - margin.min(0.5 * tolerance))
        } else {
            0.5 * (lo + hi)
        };
        let ft = f(t);
        if ft < 0.0 {
            hi = t;
            fhi = ft;
            if side == -1 {
                flo *= 0.5;
            }
            side = -1;
        } else {
            lo = t;
            flo = ft;
            if side == 1 {
                fhi *= 0.5;
            }
            side = 1;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector4;

    #[test]
    fn dopri5_is_fifth_order_on_a_time_dependent_oscillator() {
        // q'' = -q + cos(2 t): exercises the stage times as well as the weights
        let accel = |t: f64, q: &Coords, _: &Coords| -q + Vector4::repeat((2.0 * t).cos());
        let exact = |t: f64| (4.0 * t.cos() - (2.0 * t).cos()) / 3.0;
        let run = |h: f64| {
            let (mut q, mut qd) = (Vector4::repeat(1.0), Vector4::zeros());
            let n = (1.0 / h).round() as usize;
            for i in 0..n {
                let t0 = i as f64 * h;
                let a0 = accel(t0, &q, &qd);
                let (step, _) = dopri5(&q, &qd, &a0, (0.0, 0.0), h, |t, q, qd, _| (accel(t0 + t, q, qd), 0.0));
                (q, qd) = (step.q, step.qd);
            }
            (q[0] - exact(1.0)).abs()
        };
        let order = (run(0.05) / run(0.025)).log2();
        assert!((4.6..5.4).contains(&order), "observed order {order}");
    }

    #[test]
    fn error_estimate_is_fifth_order_and_bounds_the_actual_local_error() {
        let accel = |_: f64, q: &Coords, _: &Coords| -q;
        let (q, qd) = (Vector4::repeat(1.0), Vector4::repeat(0.7));
        let estimate = |h: f64| {
            let (step, _) = dopri5(&q, &qd, &accel(0.0, &q, &qd), (0.0, 0.0), h, |t, q, qd, _| (accel(t, q, qd), 0.0));
            let error = step.error_q + step.qd * (h * END_ERROR_WEIGHT);
            let actual = (step.q[0] - h.cos() - 0.7 * h.sin()).abs();
            (error[0].abs(), actual)
        };
        let (coarse, actual) = estimate(0.1);
        let (fine, _) = estimate(0.05);
        let order = (coarse / fine).log2();
        assert!((4.7..5.3).contains(&order), "estimate scales with order {order}");
        assert!(actual < coarse, "actual local error {actual:.2e} above its estimate {coarse:.2e}");
    }

    #[test]
    fn locates_a_root_to_the_tolerance_on_the_event_side() {
        let f = |t: f64| 0.3 - t * t;
        let t = locate_event(f(0.0), f(1.0), 1.0, 1e-13, f);
        assert!(f(t) < 0.0 && (t - 0.3f64.sqrt()).abs() < 1e-13, "{t}");
        let g = |t: f64| (10.0 * t).cos();
        let t = locate_event(g(0.0), g(0.2), 0.2, 1e-13, g);
        assert!((t - std::f64::consts::PI / 20.0).abs() < 1e-13, "{t}");
        assert_eq!(locate_event(-1e-20, -1.0, 0.1, 1e-12, |_| -1.0), 0.0);
    }
}
