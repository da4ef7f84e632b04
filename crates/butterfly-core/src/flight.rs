//! Exact propagation in flight: without contact the ball's centre follows a parabola in the
//! inertial frame, its absolute spin is constant, and the frame turns under a constant torque
//! with viscous bearing friction. No integrator error, so flight conserves energy to round-off.

use crate::dynamics::Coords;
use crate::geometry::wrap_angle;

/// How the frame moves while the ball flies.
#[derive(Clone, Copy, Debug)]
pub enum FrameLaw {
    /// `J_f theta'' = torque - viscous theta'` (free frame; `torque` includes Coulomb friction).
    Free {
        /// Constant torque on the frame [N m].
        torque: f64,
        /// Viscous coefficient [N m s/rad].
        viscous: f64,
        /// Frame inertia [kg m^2].
        inertia: f64,
    },
    /// Constant angular acceleration [rad/s^2] (velocity drive; 0 when held).
    Accel(f64),
}

/// Frame angle and rate after time `t` [s] from `(theta, omega)`.
fn frame_after(law: FrameLaw, theta: f64, omega: f64, t: f64) -> (f64, f64) {
    match law {
        FrameLaw::Accel(alpha) => (theta + omega * t + 0.5 * alpha * t * t, omega + alpha * t),
        FrameLaw::Free { torque, viscous, inertia } => {
            let rate = viscous / inertia;
            if rate * t < 1e-8 {
                // series of the exponential solution; the terms left out are below round-off
                let alpha = (torque - viscous * omega) / inertia;
                let rt = rate * t;
                (theta + omega * t + 0.5 * alpha * t * t * (1.0 - rt / 3.0), omega + alpha * t * (1.0 - 0.5 * rt))
            } else {
                let terminal = torque / viscous;
                let decay = (-rate * t).exp_m1();
                (
                    theta + terminal * t - (omega - terminal) * decay / rate,
                    terminal + (omega - terminal) * (1.0 + decay),
                )
            }
        }
    }
}

/// Bounds of the ball centre's motion relative to the plate over a flight.
#[derive(Clone, Copy, Debug)]
pub struct RelativeBounds {
    /// Largest speed [m/s].
    pub speed: f64,
    /// Largest acceleration [m/s^2].
    pub accel: f64,
    /// Largest jerk [m/s^3].
    pub jerk: f64,
}

/// Bounds over a flight of `h` [s] from `(q, qd)` under gravity `g` [m/s^2] of the ball centre's
/// motion relative to the plate. With `z` the centre in the inertial frame as a complex number
/// (a parabola: `|z''| = g` and no jerk), `w`, `a` and `a'` the frame's rate, acceleration and
/// the rate of that, the relative centre `e^{-i theta} z` has the derivatives `z' - i w z`,
/// `z'' - 2 i w z' - i a z - w^2 z` and `-3 i w z'' - 3 (i a + w^2) z' - (i a' + 3 w a - i w^3) z`
/// (each turned by `e^{-i theta}`), bounded term by term; the frame's rate and acceleration are
/// monotone over the flight under either law, so their largest values are at the ends.
pub fn relative_bounds(q: &Coords, qd: &Coords, h: f64, g: f64, law: FrameLaw) -> RelativeBounds {
    let (rc, drc, dbeta) = (q[1], qd[1], qd[2] - qd[0]);
    let speed0 = drc.hypot(rc * dbeta);
    let centre = rc + speed0 * h + 0.5 * g * h * h;
    let speed = speed0 + g * h;
    let (_, omega1) = frame_after(law, q[0], qd[0], h);
    let omega = qd[0].abs().max(omega1.abs());
    let (alpha, alpha_rate) = match law {
        FrameLaw::Accel(alpha) => (alpha.abs(), 0.0),
        FrameLaw::Free { torque, viscous, inertia } => {
            let alpha = (torque - viscous * qd[0]).abs().max((torque - viscous * omega1).abs()) / inertia;
            (alpha, viscous / inertia * alpha)
        }
    };
    RelativeBounds {
        speed: speed + omega * centre,
        accel: g + 2.0 * omega * speed + (alpha + omega * omega) * centre,
        jerk: 3.0 * omega * g
            + 3.0 * (alpha + omega * omega) * speed
            + (alpha_rate + 3.0 * omega * alpha + omega * omega * omega) * centre,
    }
}

/// State after flying for `t` [s] from `(q, qd)` under gravity `g` [m/s^2].
#[inline(always)]
pub fn propagate(q: &Coords, qd: &Coords, t: f64, g: f64, law: FrameLaw) -> (Coords, Coords) {
    let (rc, beta) = (q[1], q[2] - q[0]);
    let (drc, dbeta) = (qd[1], qd[2] - qd[0]);
    let (s, c) = beta.sin_cos();
    let (x, y) = (rc * s, rc * c);
    let (vx, vy) = (drc * s + rc * dbeta * c, drc * c - rc * dbeta * s);
    let (x1, y1) = (x + vx * t, y + vy * t - 0.5 * g * t * t);
    let (vx1, vy1) = (vx, vy - g * t);
    let (theta, omega) = frame_after(law, q[0], qd[0], t);
    let spin = qd[0] + qd[3];
    let r2 = x1 * x1 + y1 * y1;
    let rc1 = r2.sqrt();
    let beta1 = beta + wrap_angle(x1.atan2(y1) - beta);
    let drc1 = (x1 * vx1 + y1 * vy1) / rc1;
    let dbeta1 = (y1 * vx1 - x1 * vy1) / r2;
    (
        Coords::new(theta, rc1, beta1 + theta, q[0] + q[3] + spin * t - theta),
        Coords::new(omega, drc1, dbeta1 + omega, spin - omega),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn viscous_frame_matches_its_exponential_solution_and_its_series() {
        let law = FrameLaw::Free { torque: 0.01, viscous: 2e-3, inertia: 1.5e-3 };
        let (theta, omega) = frame_after(law, 0.3, -1.0, 0.7);
        let rate: f64 = 2e-3 / 1.5e-3;
        let terminal = 5.0;
        assert_relative_eq!(omega, terminal + (-1.0 - terminal) * (-rate * 0.7).exp(), max_relative = 1e-14);
        assert_relative_eq!(
            theta,
            0.3 + terminal * 0.7 + (-1.0 - terminal) * (1.0 - (-rate * 0.7).exp()) / rate,
            max_relative = 1e-14
        );
        let tiny = FrameLaw::Free { torque: 0.01, viscous: 1e-12, inertia: 1.5e-3 };
        let (a, b) = frame_after(tiny, 0.3, -1.0, 0.01);
        let (c, d) = frame_after(FrameLaw::Accel((0.01 + 1e-12) / 1.5e-3), 0.3, -1.0, 0.01);
        assert_relative_eq!(a, c, max_relative = 1e-12);
        assert_relative_eq!(b, d, max_relative = 1e-12);
    }

    #[test]
    fn relative_bounds_hold_along_a_flight_with_a_turning_frame() {
        let (q, qd) = (Coords::new(0.4, 0.12, 0.9, 1.0), Coords::new(-3.0, 1.5, 4.0, -3.0));
        // the acceleration bound within 3 times the largest acceleration under slight bearing
        // friction, within 4 where the frame's acceleration changes fast or is prescribed
        let laws = [
            (FrameLaw::Free { torque: 0.05, viscous: 1e-3, inertia: 1.5e-3 }, 3.0),
            (FrameLaw::Free { torque: 0.05, viscous: 1e-1, inertia: 1.5e-3 }, 4.0),
            (FrameLaw::Accel(-40.0), 4.0),
        ];
        for (law, accel_factor) in laws {
            let h = 0.05;
            let b = relative_bounds(&q, &qd, h, 9.81, law);
            // the centre in the plate frame, by finite differences of the exact flight
            let centre = |t: f64| {
                let (q, _) = propagate(&q, &qd, t, 9.81, law);
                [q[1] * q[2].sin(), q[1] * q[2].cos()]
            };
            let dt = 1e-4;
            let (mut top_speed, mut top_accel, mut top_jerk) = (0.0f64, 0.0f64, 0.0f64);
            for i in 1..500 {
                let t = h * i as f64 / 500.0;
                let p: Vec<_> = (-2..=2).map(|k| centre(t + k as f64 * dt)).collect();
                let norm = |f: &dyn Fn(usize) -> f64| f(0).hypot(f(1));
                top_speed = top_speed.max(norm(&|j| (p[3][j] - p[1][j]) / (2.0 * dt)));
                top_accel = top_accel.max(norm(&|j| (p[3][j] - 2.0 * p[2][j] + p[1][j]) / (dt * dt)));
                top_jerk =
                    top_jerk.max(norm(&|j| (p[4][j] - 2.0 * p[3][j] + 2.0 * p[1][j] - p[0][j]) / (2.0 * dt * dt * dt)));
            }
            let (s, a, j) = (b.speed, b.accel, b.jerk);
            assert!(top_speed <= s && top_accel <= a && top_jerk <= j, "{top_speed} {top_accel} {top_jerk} {b:?}");
            // and they are bounds, not guesses: within a few times the largest values
            assert!(
                s < 3.0 * top_speed && a < accel_factor * top_accel && j < 8.0 * top_jerk,
                "{top_speed} {top_accel} {top_jerk} {b:?}"
            );
        }
    }

    #[test]
    fn flight_round_trip_keeps_energy_of_the_ball() {
        let (q, qd) = (Coords::new(0.4, 0.1, 0.2, 1.0), Coords::new(2.0, 6.0, 13.0, -3.0));
        let (q1, v1) = propagate(&q, &qd, 0.05, 9.81, FrameLaw::Accel(0.0));
        let energy = |q: &Coords, qd: &Coords| {
            let w = qd[2] - qd[0];
            0.5 * (qd[1] * qd[1] + q[1] * q[1] * w * w) + 9.81 * q[1] * (q[2] - q[0]).cos()
        };
        assert_relative_eq!(energy(&q, &qd), energy(&q1, &v1), max_relative = 1e-14);
        assert_eq!(v1[0] + v1[3], qd[0] + qd[3]);
    }
}
