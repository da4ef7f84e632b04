//! A small allocation-free integrator: classic fixed-step RK4 on `(q, q')` and Illinois root
//! finding on the step length to locate events.
//!
//! Hand-written rather than taken from an ODE crate: each step must reuse the acceleration of
//! its start point (computed there anyway for the event functions), be restarted from the same
//! start with a shorter length while an event is located, and allocate nothing; the available
//! crates (ode_solvers, diffsol) allocate per step and offer no such restart.

use crate::dynamics::Coords;

/// One RK4 step of length `h` [s] from `(q, v)` whose acceleration `a0` is known; `accel`
/// takes the stage's time offset [s] and state.
#[inline]
pub fn rk4(q: &Coords, v: &Coords, a0: &Coords, h: f64, mut accel: impl FnMut(f64, &Coords, &Coords) -> Coords) -> (Coords, Coords) {
    let half = 0.5 * h;
    let (q2, v2) = (q + v * half, v + a0 * half);
    let a2 = accel(half, &q2, &v2);
    let (q3, v3) = (q + v2 * half, v + a2 * half);
    let a3 = accel(half, &q3, &v3);
    let (q4, v4) = (q + v3 * h, v + a3 * h);
    let a4 = accel(h, &q4, &v4);
    let sixth = h / 6.0;
    (q + (v + (v2 + v3) * 2.0 + v4) * sixth, v + (a0 + (a2 + a3) * 2.0 + a4) * sixth)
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
        let t = if secant.is_finite() { secant.clamp(lo + margin.min(0.5 * tolerance), hi - margin.min(0.5 * tolerance)) } else { 0.5 * (lo + hi) };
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
    fn rk4_is_fourth_order_on_the_harmonic_oscillator() {
        let accel = |_: f64, q: &Coords, _: &Coords| -q;
        let run = |h: f64| {
            let (mut q, mut v) = (Vector4::new(1.0, 0.0, 0.0, 0.0), Vector4::zeros());
            for _ in 0..(1.0 / h).round() as usize {
                let a0 = accel(0.0, &q, &v);
                (q, v) = rk4(&q, &v, &a0, h, accel);
            }
            (q[0] - 1f64.cos()).abs()
        };
        let ratio = run(0.02) / run(0.01);
        assert!((ratio - 16.0).abs() < 0.5, "error ratio {ratio}");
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
