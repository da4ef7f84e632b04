//! Closest points, signed gaps and the report's two maps between the contact angle `phi_p` and
//! the ball-centre angle `varphi`, solved numerically to round-off.
//!
//! The Newton iterations here are hand-written: they run at every accepted integrator step
//! and every flight point and must be allocation-free, warm-started and safeguarded (step
//! clamped, global fallback), which no general root-finding crate offers at this cost.

use super::outline::{box_distance2, sample_angles, Frame, Plate, SAMPLE_BLOCK};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Largest Newton step on the contact angle [rad]; larger steps are clamped.
const MAX_STEP: f64 = 0.2;
/// Newton iterations before falling back to the global search.
const MAX_ITER: usize = 12;

/// The outline point closest to a point in the plate frame.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct ClosestPoint {
    /// Contact angle of the closest outline point [rad], continuous with the hint given.
    pub phi: f64,
    /// Plate geometry at `phi`.
    pub frame: Frame,
    /// Signed distance along the outward normal from the outline to the point [m]
    /// (negative inside the plate).
    pub distance: f64,
}

/// Wraps an angle difference to `(-pi, pi]`.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    a - 2.0 * PI * ((a + PI) / (2.0 * PI)).floor()
}

/// `(sin, cos)` of `phi + step` from those of `phi`: for small steps by the Taylor series of
/// `sin step`, `cos step` (terms to step^8, exact to round-off below 1e-2 rad), else by libm.
#[inline]
pub fn rotate(s: f64, c: f64, step: f64) -> (f64, f64) {
    let (ds, dc) = if step.abs() < 1e-2 {
        let t2 = step * step;
        (
            step * (1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0))),
            1.0 - t2 / 2.0 * (1.0 - t2 / 12.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0))),
        )
    } else {
        step.sin_cos()
    };
    (s * dc + c * ds, c * dc - s * ds)
}

/// Index of the sample nearest to `(x, y)` in squared distance, the lowest index among equals
/// (0 when none compares, as for a NaN point). The blocks are searched from the one at the
/// point's polar angle outwards; a block whose bounding box lies farther than the nearest
/// sample so far is passed over. The box's rounded squared distance is never above a sample's
/// inside it ([`box_distance2`]), so a block passed over holds no sample as near or nearer: the
/// result is that of the scan over every sample, bit for bit.
fn nearest_sample(samples: &[[f64; 3]], boxes: &[[f64; 4]], x: f64, y: f64) -> usize {
    let mut best = (f64::INFINITY, 0usize);
    let blocks = boxes.len();
    let around = x.atan2(y).rem_euclid(2.0 * PI) / (2.0 * PI) * blocks as f64;
    let first = if around.is_finite() { (around as usize).min(blocks - 1) } else { 0 };
    for k in 0..blocks {
        let block = (first + k) % blocks;
        if box_distance2(&boxes[block], x, y) > best.0 {
            continue;
        }
        let start = block * SAMPLE_BLOCK;
        for (i, s) in samples[start..start + SAMPLE_BLOCK].iter().enumerate() {
            let d2 = (x - s[1]).powi(2) + (y - s[2]).powi(2);
            if d2 < best.0 || (d2 == best.0 && start + i < best.1) {
                best = (d2, start + i);
            }
        }
    }
    best.1
}

/// Root of an increasing function on `[lo, hi]` (`f` returns value and slope) by Newton's
/// method from `x`, falling back to bisection whenever a step would leave the bracket;
/// stops when a step is below `tolerance` relative to `1 + |x|`.
fn bracketed_newton(mut f: impl FnMut(f64) -> (f64, f64), mut lo: f64, mut hi: f64, mut x: f64, tolerance: f64) -> f64 {
    for _ in 0..200 {
        let (value, slope) = f(x);
        if value > 0.0 {
            hi = hi.min(x);
        } else {
            lo = lo.max(x);
        }
        let newton = x - value / slope;
        let next = if slope > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        let done = (next - x).abs() <= tolerance * (1.0 + x.abs());
        x = next;
        if done {
            break;
        }
    }
    x
}

impl Plate {
    /// Closest outline point to `(x, y)` by Newton's method on `(c - P) . P' = 0` from `hint`,
    /// with clamped steps; falls back to [`Plate::closest_point_global`] where Newton does not
    /// converge or lands on a maximum of the distance.
    #[inline]
    pub fn closest_point_near(&self, x: f64, y: f64, hint: f64) -> ClosestPoint {
        let mut phi = hint;
        let (mut s, mut c) = hint.sin_cos();
        for _ in 0..MAX_ITER {
            let f = self.frame_sin_cos(s, c);
            let d = [x - f.point[0], y - f.point[1]];
            let grad = -(d[0] * f.dpoint[0] + d[1] * f.dpoint[1]);
            let hess = f.speed * f.speed - (d[0] * f.ddpoint[0] + d[1] * f.ddpoint[1]);
            if hess.is_nan() || hess <= 0.0 {
                break;
            }
            let step = (-grad / hess).clamp(-MAX_STEP, MAX_STEP);
            phi += step;
            (s, c) = rotate(s, c, step);
            // quadratic convergence: after a step this small the error is at round-off
            if step.abs() <= 1e-8 {
                let f = self.frame_sin_cos(s, c);
                let distance = (x - f.point[0]) * f.normal[0] + (y - f.point[1]) * f.normal[1];
                return ClosestPoint { phi, frame: f, distance };
            }
        }
        let mut global = self.closest_point_global(x, y);
        global.phi = hint + wrap_angle(global.phi - hint);
        global
    }

    /// Global closest outline point: the nearest of 1024 samples (the first of equals), refined
    /// by safeguarded Newton inside the bracket of its two neighbours.
    pub fn closest_point_global(&self, x: f64, y: f64) -> ClosestPoint {
        let samples = self.samples();
        let best = nearest_sample(samples, self.sample_boxes(), x, y);
        let h = 2.0 * PI / samples.len() as f64;
        let (lo, hi) = (samples[best][0] - h, samples[best][0] + h);
        let grad = |phi: f64| {
            let f = self.frame(phi);
            let d = [x - f.point[0], y - f.point[1]];
            let g = -(d[0] * f.dpoint[0] + d[1] * f.dpoint[1]);
            let hess = f.speed * f.speed - (d[0] * f.ddpoint[0] + d[1] * f.ddpoint[1]);
            (g, hess)
        };
        let phi = bracketed_newton(grad, lo, hi, samples[best][0], 1e-14);
        let f = self.frame(phi);
        let distance = (x - f.point[0]) * f.normal[0] + (y - f.point[1]) * f.normal[1];
        ClosestPoint { phi, frame: f, distance }
    }

    /// Ball-centre position `(R_c [m], varphi [rad])` of a disk of radius `radius` [m] touching
    /// the outline at contact angle `phi` [rad]: `c = P + R n`. `varphi` is continuous with `phi`.
    pub fn center_of_ball(&self, phi: f64, radius: f64) -> (f64, f64) {
        let f = self.frame(phi);
        let c = [f.point[0] + radius * f.normal[0], f.point[1] + radius * f.normal[1]];
        let varphi = phi + wrap_angle(c[0].atan2(c[1]) - phi);
        (c[0].hypot(c[1]), varphi)
    }

    /// `d varphi / d phi_p` along the ball-centre curve of a disk of radius `radius` [m].
    fn center_angle_rate(&self, f: &Frame, radius: f64) -> f64 {
        let c = [f.point[0] + radius * f.normal[0], f.point[1] + radius * f.normal[1]];
        let scale = (1.0 + radius * f.curvature) * f.speed;
        let dc = [scale * f.tangent[0], scale * f.tangent[1]];
        (c[1] * dc[0] - c[0] * dc[1]) / (c[0] * c[0] + c[1] * c[1])
    }

    /// Contact angle `phi_p` [rad] at which a disk of radius `radius` [m] touching the outline
    /// has its centre at angle `varphi` [rad]: the report's open inverse problem, solved by
    /// Newton's method from `phi_p = varphi` with a bisection safeguard. Requires the
    /// ball-centre curve to be star-shaped (checked by [`Plate::check_ball_fits`]).
    pub fn contact_angle(&self, varphi: f64, radius: f64) -> f64 {
        let residual = |phi: f64| {
            let (_, angle) = self.center_of_ball(phi, radius);
            (angle - varphi, self.center_angle_rate(&self.frame(phi), radius))
        };
        bracketed_newton(residual, varphi - 0.5 * PI, varphi + 0.5 * PI, varphi, 1e-15)
    }

    /// Checks that a disk of radius `radius` [m] touches the outline at one point everywhere
    /// (R times the largest concave curvature < 1) and that its centre curve is star-shaped
    /// about the axis (so `varphi <-> phi_p` is one-to-one). Returns a message naming the cause.
    pub fn check_ball_fits(&self, radius: f64) -> Result<(), String> {
        if self.fitting_radius.get() == Some(&radius) {
            return Ok(());
        }
        self.check_fit(radius, sample_angles().iter().map(|&[phi, sin, cos]| (phi, self.frame_sin_cos(sin, cos))))
    }

    /// [`Plate::check_ball_fits`] given the frames at the sample angles, with their angles.
    pub(crate) fn check_fit(&self, radius: f64, frames: impl Iterator<Item = (f64, Frame)>) -> Result<(), String> {
        let (kmin, _) = self.curvature_range();
        if radius * (-kmin) >= 1.0 {
            return Err(format!(
                "the ball (effective radius R = {radius:.6e} m) does not fit the outline's tightest concave part \
                 (radius of curvature {:.6e} m): R times the largest concave curvature must be < 1",
                -1.0 / kmin
            ));
        }
        for (phi, frame) in frames {
            let rate = self.center_angle_rate(&frame, radius);
            if rate.is_nan() || rate <= 0.0 {
                return Err(format!(
                    "the ball-centre curve of a ball with effective radius R = {radius:.6e} m is not star-shaped \
                     about the axis near phi_p = {phi:.4} rad"
                ));
            }
        }
        // the first radius that fits is remembered (a set lock keeps its value)
        let _ = self.fitting_radius.set(radius);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::outline::tests::random_fourier;
    use approx::assert_relative_eq;

    fn butterfly() -> Plate {
        Plate::robot()
    }

    #[test]
    fn waist_centre_is_radius_plus_ball() {
        let o = butterfly();
        let (rc, varphi) = o.center_of_ball(0.0, 0.0108468);
        assert_relative_eq!(rc, 0.069 + 0.0108468, max_relative = 1e-15);
        assert_eq!(varphi, 0.0);
    }

    #[test]
    fn reference_start_point_maps_to_its_centre() {
        // waist_oscillation_locked_frame.csv: phi_p = 0.3 rad -> R_c, varphi on its first row
        let r = (16.55e-3f64.powi(2) - (12.5e-3f64).powi(2)).sqrt();
        let (rc, varphi) = butterfly().center_of_ball(0.3, r);
        assert_relative_eq!(rc, 8.555273747750698e-02, max_relative = 1e-13);
        assert_relative_eq!(varphi, 2.346270056904517e-01, max_relative = 1e-13);
    }

    #[test]
    fn global_closest_point_of_a_far_point() {
        let o = Plate::circle(0.1).unwrap();
        let cp = o.closest_point_global(0.3, -0.4);
        assert_relative_eq!(cp.distance, 0.4, max_relative = 1e-14);
        assert_relative_eq!(wrap_angle(cp.phi - 0.3f64.atan2(-0.4)), 0.0, epsilon = 1e-13);
    }

    /// The block search finds the sample the scan over every sample finds (the first of the
    /// nearest), for points near and far from random outlines, on their axes, at the origin and
    /// not finite.
    #[test]
    fn nearest_sample_is_the_first_nearest_of_every_sample() {
        use rand::{RngExt, SeedableRng};
        let every = |o: &Plate, x: f64, y: f64| {
            let mut best = (f64::INFINITY, 0usize);
            for (i, s) in o.samples().iter().enumerate() {
                let d2 = (x - s[1]).powi(2) + (y - s[2]).powi(2);
                if d2 < best.0 {
                    best = (d2, i);
                }
            }
            best.1
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let mut outlines = vec![butterfly(), Plate::circle(0.1).unwrap(), Plate::ellipse(0.12, 0.07).unwrap()];
        while outlines.len() < 60 {
            let (cos, sin) = random_fourier(&mut rng);
            outlines.extend(Plate::fourier(cos, sin).ok());
        }
        let special =
            [(0.0, 0.0), (0.0, 0.1), (0.1, 0.0), (-0.2, 0.0), (0.0, -1e-300), (f64::NAN, 0.1), (f64::INFINITY, 0.0)];
        for o in &outlines {
            let (_, r_max) = o.radius_range();
            let points = (0..400).map(|_| {
                let (phi, r) = (rng.random_range(-PI..PI), r_max * rng.random_range(0.0f64..3.0).powi(2));
                (r * phi.sin(), r * phi.cos())
            });
            for (x, y) in points.chain(special).chain(o.samples().iter().step_by(37).map(|s| (s[1], s[2]))) {
                assert_eq!(nearest_sample(o.samples(), o.sample_boxes(), x, y), every(o, x, y), "({x}, {y})");
            }
        }
    }

    #[test]
    fn ball_fit_check_refuses_large_balls() {
        let o = butterfly();
        assert!(o.check_ball_fits(0.0108).is_ok());
        let msg = o.check_ball_fits(0.06).unwrap_err();
        assert!(msg.contains("concave"), "{msg}");
    }

    #[test]
    fn rotation_matches_libm() {
        for (phi, step) in [(0.3, 1e-3), (-2.0, 9e-3), (1.0, -5e-3), (4.0, 0.15), (0.1, 1e-12)] {
            let (s, c) = rotate(f64::sin(phi), f64::cos(phi), step);
            assert_relative_eq!(s, (phi + step).sin(), epsilon = 4e-16);
            assert_relative_eq!(c, (phi + step).cos(), epsilon = 4e-16);
        }
    }

    #[test]
    fn wrap_angle_range() {
        for a in [-10.0, -PI, -1.0, 0.0, 1.0, PI, 7.0] {
            let w = wrap_angle(a);
            assert!((-PI..PI).contains(&w));
            assert_relative_eq!((a - w) / (2.0 * PI), ((a - w) / (2.0 * PI)).round(), epsilon = 1e-12);
        }
    }
}
