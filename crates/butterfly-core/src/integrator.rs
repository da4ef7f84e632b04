//! A small allocation-free integrator: the fifth-order Dormand-Prince method at a fixed step
//! on `(q, q')`, and Illinois root finding on the step length to locate events.
//!
//! Hand-written rather than taken from an ODE crate: each step must reuse the acceleration of
//! its start point (computed there anyway for the event functions), be restarted from the same
//! start with a shorter length while an event is located, be followed by a projection onto the
//! constraint manifold, and allocate nothing; the available crates (ode_solvers, diffsol)
//! allocate per step and offer no such restart. A fixed step keeps runs bit-reproducible and
//! their cost predictable; at the default 2.5 ms it matches the reference trajectories to 1e-9.

use crate::dynamics::Coords;

/// One fixed step of length `h` [s] of the fifth-order Dormand-Prince method from `(q, v)`
/// whose acceleration `a0` is known: five new evaluations of `accel`, which takes the stage's
/// time offset [s] and state (the embedded error estimate is not used).
#[inline]
pub fn dopri5(
    q: &Coords,
    v: &Coords,
    a0: &Coords,
    h: f64,
    mut accel: impl FnMut(f64, &Coords, &Coords) -> Coords,
) -> (Coords, Coords) {
    const C: [f64; 6] = [0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
    const A: [[f64; 6]; 6] = [
        [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
        [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
        [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
    ];
    let mut kq = [Coords::zeros(); 7];
    let mut kv = [Coords::zeros(); 7];
    kq[0] = *v;
    kv[0] = *a0;
    for stage in 0..6 {
        let (mut qs, mut vs) = (*q, *v);
        for j in 0..=stage {
            qs += kq[j] * (h * A[stage][j]);
            vs += kv[j] * (h * A[stage][j]);
        }
        if stage == 5 {
            return (qs, vs);
        }
        kq[stage + 1] = vs;
        kv[stage + 1] = accel(C[stage] * h, &qs, &vs);
    }
    unreachable!()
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
            let (mut q, mut v) = (Vector4::repeat(1.0), Vector4::zeros());
            let n = (1.0 / h).round() as usize;
            for i in 0..n {
                let t0 = i as f64 * h;
                let a0 = accel(t0, &q, &v);
                (q, v) = dopri5(&q, &v, &a0, h, |t, q, v| accel(t0 + t, q, v));
            }
            (q[0] - exact(1.0)).abs()
        };
        let order = (run(0.05) / run(0.025)).log2();
        assert!((4.6..5.4).contains(&order), "observed order {order}");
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
