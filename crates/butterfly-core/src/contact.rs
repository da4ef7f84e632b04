//! Contact between ball and plate: gap and slip-velocity Jacobians, the constraint forces of
//! rolling (stick) and slipping, and impact impulses (docs/physics.md sections 4-7).
//!
//! The plate pushes on the ball with in-plane normal force `lambda_n` along the outward normal
//! `n` and friction `lambda_t` along the tangent `tau`, both at the contact point. Their
//! generalized forces are `W_n^T lambda_n + W_t^T lambda_t` with `W_n = dg/dq` (envelope theorem:
//! `dg/dc = n`) and `W_t = d v_t / d q'`, where `v_t = c' . tau + R psi'` is the slip velocity.

use crate::dynamics::{Coords, Mobility};
use crate::geometry::{ClosestPoint, Plate};
use nalgebra::{Matrix2, Vector2, Vector4};
use serde::{Deserialize, Serialize};

/// Contact kinematics of the ball at one state.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Kinematics {
    /// The outline point closest to the ball centre.
    pub closest: ClosestPoint,
    /// Signed gap `g = (c - P) . n - R` [m], negative when penetrating.
    pub gap: f64,
    /// `W_n = dg/dq`.
    pub w_n: Coords,
    /// `W_t = d v_t / d q'`.
    pub w_t: Coords,
    /// Gap rate `g' = W_n q'` [m/s].
    pub gap_rate: f64,
    /// Slip velocity `v_t = W_t q'` [m/s] of the ball's material point at the contact, relative
    /// to the plate, along `tau`.
    pub slip_velocity: f64,
    /// `W_n' q'`: the part of `g''` not proportional to `q''` [m/s^2].
    pub bias_n: f64,
    /// `W_t' q'`: the part of `v_t'` not proportional to `q''` [m/s^2].
    pub bias_t: f64,
    /// Rate of the contact angle `phi_p'` [rad/s] (of the closest point, as the ball moves).
    pub contact_angle_rate: f64,
}

impl Kinematics {
    /// Kinematics at `(q, qd)` for a ball of effective radius `radius` [m], closest point searched
    /// from the contact-angle hint `hint` [rad].
    #[inline(always)]
    pub fn new(outline: &Plate, radius: f64, q: &Coords, qd: &Coords, hint: f64) -> Self {
        let (s, c) = q[2].sin_cos();
        let closest = outline.closest_point_near(q[1] * s, q[1] * c, hint);
        Self::at(closest, radius, q, qd, [s, c])
    }

    /// Kinematics taking the outline point at contact angle `phi` [rad] (given
    /// `(sin phi, cos phi)`) as the contact point, with no search: the distance is measured
    /// along its normal. Where `phi` is the closest point's angle these are [`Kinematics::new`];
    /// the integrator carries `phi` along with the state at the rate `contact_angle_rate`, which
    /// keeps it the closest point's angle on the exact solution.
    #[inline(always)]
    pub fn along(outline: &Plate, radius: f64, q: &Coords, qd: &Coords, phi: f64, (sp, cp): (f64, f64)) -> Self {
        let (s, c) = q[2].sin_cos();
        let frame = outline.frame_sin_cos(sp, cp);
        let distance = (q[1] * s - frame.point[0]) * frame.normal[0] + (q[1] * c - frame.point[1]) * frame.normal[1];
        Self::at(ClosestPoint { phi, frame, distance }, radius, q, qd, [s, c])
    }

    /// Kinematics given the closest outline point.
    #[inline(always)]
    pub fn with_closest(closest: ClosestPoint, radius: f64, q: &Coords, qd: &Coords) -> Self {
        Self::at(closest, radius, q, qd, q[2].sin_cos().into())
    }

    /// Kinematics with the closest point found by a global search (for a ball far from the plate).
    pub fn new_global(outline: &Plate, radius: f64, q: &Coords, qd: &Coords) -> Self {
        let (s, c) = q[2].sin_cos();
        let closest = outline.closest_point_global(q[1] * s, q[1] * c);
        Self::at(closest, radius, q, qd, [s, c])
    }

    #[inline(always)]
    fn at(closest: ClosestPoint, radius: f64, q: &Coords, qd: &Coords, [s, c]: [f64; 2]) -> Self {
        let (rc, drc, dvarphi) = (q[1], qd[1], qd[2]);
        let f = &closest.frame;
        let (n, tau) = (f.normal, f.tangent);
        let e_r = [s, c];
        let e_phi = [c, -s];
        let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
        let (n_r, n_phi) = (dot(n, e_r), dot(n, e_phi));
        let (t_r, t_phi) = (dot(tau, e_r), dot(tau, e_phi));
        let w_n = Vector4::new(0.0, n_r, rc * n_phi, 0.0);
        let w_t = Vector4::new(0.0, t_r, rc * t_phi, radius);
        // c' along n and tau; the second-order part of c'' is 2 R_c' varphi' e_phi - R_c varphi'^2 e_r
        let cn = n_r * drc + n_phi * rc * dvarphi;
        let ct = t_r * drc + t_phi * rc * dvarphi;
        let (a_phi, a_r) = (2.0 * drc * dvarphi, -rc * dvarphi * dvarphi);
        let rho = closest.distance;
        let contact_point_rate = f.curvature * ct / (1.0 + rho * f.curvature);
        Kinematics {
            closest,
            gap: rho - radius,
            w_n,
            w_t,
            gap_rate: cn,
            slip_velocity: ct + radius * qd[3],
            bias_n: n_r * a_r + n_phi * a_phi + contact_point_rate * ct,
            bias_t: t_r * a_r + t_phi * a_phi - contact_point_rate * cn,
            contact_angle_rate: ct / ((1.0 + rho * f.curvature) * f.speed),
        }
    }
}

/// Contact forces and the accelerations they give.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct ContactSolution {
    /// Accelerations `q''`.
    pub accel: Coords,
    /// In-plane normal force `lambda_n` [N] (positive pushes the ball off the plate).
    pub normal_force: f64,
    /// Friction force `lambda_t` [N] along `tau` on the ball.
    pub friction_force: f64,
    /// `false` where the slipping contact solve has no positive solution (Painleve
    /// inconsistency): the caller must resolve it by sticking.
    pub consistent: bool,
}

/// Rolling without slip: `g'' = 0` and `v_t' = 0`, given the accelerations `free` the same
/// generalized forces give without contact and the mobility `mob` of the current frame motion;
/// the normal force carries a rolling-resistance couple of `couple` [m] per newton (0 for none).
#[inline(always)]
pub fn solve_stick(k: &Kinematics, mob: &Mobility, free: &Coords, couple: f64) -> ContactSolution {
    let w_f = normal_direction(k, couple);
    let (mn, mt) = (mob.apply(&w_f), mob.apply(&k.w_t));
    let a = Matrix2::new(k.w_n.dot(&mn), k.w_n.dot(&mt), k.w_t.dot(&mn), k.w_t.dot(&mt));
    let b = -Vector2::new(k.bias_n + k.w_n.dot(free), k.bias_t + k.w_t.dot(free));
    let lambda = solve2(&a, &b);
    ContactSolution {
        accel: free + mn * lambda[0] + mt * lambda[1],
        normal_force: lambda[0],
        friction_force: lambda[1],
        consistent: true,
    }
}

/// The generalized force of a unit normal force: `W_n`, and with rolling resistance the couple
/// `couple` [m] per newton on `psi` (the couple on the ball less its reaction on the plate).
#[inline(always)]
fn normal_direction(k: &Kinematics, couple: f64) -> Coords {
    if couple == 0.0 {
        k.w_n
    } else {
        k.w_n + Vector4::new(0.0, 0.0, 0.0, couple)
    }
}

/// Slipping in direction `direction` (sign of `v_t`): `g'' = 0`, friction
/// `lambda_t = -mu direction lambda_n` with `mu` the kinetic coefficient times the groove factor;
/// `couple` as in [`solve_stick`].
#[inline(always)]
pub fn solve_slip(
    k: &Kinematics,
    mob: &Mobility,
    free: &Coords,
    mu: f64,
    direction: f64,
    couple: f64,
) -> ContactSolution {
    let sigma = -mu * direction;
    let w_f = normal_direction(k, couple) + k.w_t * sigma;
    let mf = mob.apply(&w_f);
    let denominator = k.w_n.dot(&mf);
    let lambda_n = -(k.bias_n + k.w_n.dot(free)) / denominator;
    ContactSolution {
        accel: free + mf * lambda_n,
        normal_force: lambda_n,
        friction_force: sigma * lambda_n,
        consistent: denominator > 0.0,
    }
}

/// An impact impulse and the velocity jump it gives.
#[derive(Clone, Copy, Debug)]
pub struct Impulse {
    /// Velocity change `Delta q'`.
    pub dv: Coords,
    /// Normal impulse [N s].
    pub normal: f64,
    /// Tangential impulse [N s] along `tau`.
    pub tangential: f64,
    /// Whether the contact ends the impact without slip.
    pub sticks: bool,
    /// Whether the frictional impulse was replaced by the frictionless one (the guard against
    /// an energy gain, or a sliding impact whose compression never ends).
    pub frictionless_fallback: bool,
}

/// Impact with Poisson restitution (docs/physics.md section 7): the compression impulse `P` brings
/// the gap rate to zero, restitution adds `e P` along the normal. The tangential impulse keeps
/// the contact from slipping (both phases) if the total fits the Coulomb cone `mu_static`.
/// Else the contact slides, and the impact is followed along the normal impulse (Routh's
/// method; the contact velocities are linear in the impulse between breakpoints): friction
/// `mu_kinetic` against the slip velocity, and where the slip reaches zero the contact sticks
/// if the cone holds the tangential impulse that keeps it there, else the slip reverses. A
/// frictional impulse that would add kinetic energy (possible in this coupled system, where the
/// normal and tangential responses mix) is replaced by the frictionless one and flagged, so an
/// impact never adds energy. The `mu`s include the groove factor.
pub fn impact(k: &Kinematics, mob: &Mobility, restitution: f64, mu_static: f64, mu_kinetic: f64) -> Impulse {
    let (mn, mt) = (mob.apply(&k.w_n), mob.apply(&k.w_t));
    // the Delassus matrix: contact velocities (gap rate, slip) change by `a` times the impulse
    let a = Matrix2::new(k.w_n.dot(&mn), k.w_n.dot(&mt), k.w_t.dot(&mn), k.w_t.dot(&mt));
    let before = Vector2::new(k.gap_rate, k.slip_velocity);
    let impulse = |lambda: Vector2<f64>, sticks: bool, frictionless_fallback: bool| Impulse {
        dv: mn * lambda[0] + mt * lambda[1],
        normal: lambda[0],
        tangential: lambda[1],
        sticks,
        frictionless_fallback,
    };
    // kinetic energy added by `lambda` [J]: lambda . (u + a lambda / 2)
    let gain = |lambda: Vector2<f64>| lambda.dot(&(before + a * lambda * 0.5));
    // rolling: compression stops gap rate and slip; restitution pushes e P more, slip held at 0
    let plastic = solve2(&a, &-before);
    let push = restitution * plastic[0];
    let rolling = Vector2::new(plastic[0] + push, plastic[1] - a[(1, 0)] / a[(1, 1)] * push);
    if rolling[1].abs() <= mu_static * rolling[0] {
        return impulse(rolling, true, false);
    }
    match sliding_impact(&a, &before, restitution, mu_static, mu_kinetic) {
        Some((lambda, sticks)) if gain(lambda) <= 0.0 => impulse(lambda, sticks, false),
        _ => impulse(Vector2::new((1.0 + restitution) * -k.gap_rate / a[(0, 0)], 0.0), false, true),
    }
}

/// The impulse of a sliding impact by Routh's method: along the normal impulse `P` the contact
/// velocities `u = before + a lambda` move linearly in each phase (sliding either way, or
/// sticking), to the total `(1 + e) P_c` with `P_c` where the gap rate reaches zero. Returns the
/// impulse and whether the contact sticks at the end; `None` when the gap rate stops rising with
/// the impulse (the compression would never end) or the phases do not end in the four a slip
/// can have (slide, compression's end, stick or reversal, total).
fn sliding_impact(
    a: &Matrix2<f64>,
    before: &Vector2<f64>,
    restitution: f64,
    mu_static: f64,
    mu_kinetic: f64,
) -> Option<(Vector2<f64>, bool)> {
    // the tangential impulse per normal impulse that holds the slip at zero
    let hold = -a[(1, 0)] / a[(1, 1)];
    let can_stick = hold.abs() <= mu_static;
    let mut u = *before;
    let mut lambda = Vector2::zeros();
    // sliding direction (sign of the slip); 0 while sticking. From zero slip the contact slides
    // the way the normal impulse drives it.
    let mut direction = if u[1] != 0.0 { u[1].signum() } else { a[(1, 0)].signum() };
    let mut total = f64::INFINITY;
    // each phase ends at a breakpoint: the compression's end, the slip reaching zero, the total
    for _ in 0..6 {
        let slope = if direction == 0.0 { hold } else { -mu_kinetic * direction };
        let rate = a * Vector2::new(1.0, slope);
        if total.is_infinite() && rate[0] <= 0.0 {
            return None;
        }
        let compression_end = if total.is_infinite() { lambda[0] - u[0] / rate[0] } else { f64::INFINITY };
        let slip_end =
            if direction != 0.0 && rate[1] * direction < 0.0 { lambda[0] - u[1] / rate[1] } else { f64::INFINITY };
        let next = compression_end.min(slip_end).min(total).max(lambda[0]);
        let dp = next - lambda[0];
        lambda += Vector2::new(dp, slope * dp);
        u += rate * dp;
        if next >= total {
            return Some((lambda, direction == 0.0));
        }
        if next == compression_end {
            total = (1.0 + restitution) * next;
            u[0] = 0.0;
        } else {
            u[1] = 0.0;
            direction = if can_stick { 0.0 } else { -direction };
        }
    }
    None
}

/// Solves a 2x2 system by Cramer's rule (the matrices here are symmetric positive definite).
#[inline]
fn solve2(a: &Matrix2<f64>, b: &Vector2<f64>) -> Vector2<f64> {
    let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
    Vector2::new((b[0] * a[(1, 1)] - a[(0, 1)] * b[1]) / det, (a[(0, 0)] * b[1] - a[(1, 0)] * b[0]) / det)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::FrameMotion;
    use crate::params::Params;
    use approx::assert_relative_eq;

    fn setup() -> (Params, Plate, f64) {
        let p = Params::default();
        let r = p.effective_radius();
        (p, Plate::robot(), r)
    }

    /// State in contact at contact angle `phi` moving along the outline at `rate` [rad/s] of
    /// `phi`, rolling, frame spinning at `omega`.
    fn rolling_state(o: &Plate, r: f64, phi: f64, rate: f64, omega: f64) -> (Coords, Coords) {
        let h = 1e-6;
        let (rc, varphi) = o.center_of_ball(phi, r);
        let (rc1, varphi1) = o.center_of_ball(phi + h, r);
        let (rc0, varphi0) = o.center_of_ball(phi - h, r);
        let (drc, dvarphi) = ((rc1 - rc0) / (2.0 * h) * rate, (varphi1 - varphi0) / (2.0 * h) * rate);
        let q = Vector4::new(0.3, rc, varphi, 0.0);
        let mut qd = Vector4::new(omega, drc, dvarphi, 0.0);
        let k = Kinematics::new(o, r, &q, &qd, phi);
        qd[3] = -k.slip_velocity / r;
        (q, qd)
    }

    #[test]
    fn jacobians_match_finite_differences_of_gap_and_slip() {
        let (_, o, r) = setup();
        let (q, qd) = rolling_state(&o, r, 0.4, 2.0, 0.5);
        let q = q + Vector4::new(0.0, 1e-3, 0.0, 0.0);
        let k = Kinematics::new(&o, r, &q, &qd, 0.4);
        let h = 1e-7;
        for i in 0..4 {
            let e = Coords::ith(i, h);
            let gp = Kinematics::new(&o, r, &(q + e), &qd, 0.4).gap;
            let gm = Kinematics::new(&o, r, &(q - e), &qd, 0.4).gap;
            assert_relative_eq!(k.w_n[i], (gp - gm) / (2.0 * h), epsilon = 1e-7);
            let sp = Kinematics::new(&o, r, &q, &(qd + e), 0.4).slip_velocity;
            let sm = Kinematics::new(&o, r, &q, &(qd - e), 0.4).slip_velocity;
            assert_relative_eq!(k.w_t[i], (sp - sm) / (2.0 * h), epsilon = 1e-7);
        }
    }

    #[test]
    fn kinematics_along_the_closest_angle_are_the_searched_ones() {
        // off the manifold too (2 mm out, 0.01 rad on)
        let (_, o, r) = setup();
        let (q, qd) = rolling_state(&o, r, 0.4, 2.0, 0.5);
        let q = q + Vector4::new(0.0, 2e-3, 0.01, 0.0);
        let k = Kinematics::new(&o, r, &q, &qd, 0.4);
        let a = Kinematics::along(&o, r, &q, &qd, k.closest.phi, k.closest.phi.sin_cos());
        for (x, y) in [
            (a.gap, k.gap),
            (a.gap_rate, k.gap_rate),
            (a.slip_velocity, k.slip_velocity),
            (a.bias_n, k.bias_n),
            (a.bias_t, k.bias_t),
            (a.contact_angle_rate, k.contact_angle_rate),
        ] {
            assert_relative_eq!(x, y, epsilon = 1e-14, max_relative = 1e-12);
        }
        assert!((a.w_n - k.w_n).amax() < 1e-14 && (a.w_t - k.w_t).amax() < 1e-14);
    }

    #[test]
    fn bias_terms_match_the_time_derivative_of_gap_rate_and_slip() {
        // g'' = W_n q'' + bias_n: differentiate along q(t) = q + qd t + a t^2 / 2
        let (_, o, r) = setup();
        let (q, qd) = rolling_state(&o, r, -0.7, 3.0, -0.4);
        let q = q + Vector4::new(0.0, 2e-3, 0.0, 0.0);
        let a = Vector4::new(0.5, -0.2, 1.5, 4.0);
        let k = Kinematics::new(&o, r, &q, &qd, -0.7);
        let h = 1e-6;
        let at = |t: f64| Kinematics::new(&o, r, &(q + qd * t + a * (0.5 * t * t)), &(qd + a * t), -0.7);
        let (kp, km) = (at(h), at(-h));
        assert_relative_eq!(k.w_n.dot(&a) + k.bias_n, (kp.gap_rate - km.gap_rate) / (2.0 * h), epsilon = 1e-7);
        assert_relative_eq!(
            k.w_t.dot(&a) + k.bias_t,
            (kp.slip_velocity - km.slip_velocity) / (2.0 * h),
            epsilon = 1e-7
        );
    }

    #[test]
    fn stick_solution_keeps_the_ball_on_the_outline() {
        let (p, o, r) = setup();
        let (q, qd) = rolling_state(&o, r, 0.2, 1.0, 0.8);
        let mob = Mobility::new(&p, &q, FrameMotion::Free);
        let free = crate::dynamics::free_accelerations(&p, &q, &qd, FrameMotion::Free, 0.01);
        let k = Kinematics::new(&o, r, &q, &qd, 0.2);
        let sol = solve_stick(&k, &mob, &free, 0.0);
        assert!(k.gap.abs() < 1e-15 && k.slip_velocity.abs() < 1e-12);
        assert!((k.w_n.dot(&sol.accel) + k.bias_n).abs() < 1e-12);
        assert!((k.w_t.dot(&sol.accel) + k.bias_t).abs() < 1e-12);
        assert!(sol.normal_force > 0.0);
    }

    #[test]
    fn normal_impact_on_a_locked_frame_reverses_normal_speed_by_restitution() {
        let p = Params::default();
        let o = Plate::circle(0.1).unwrap();
        let r = p.effective_radius();
        let q = Vector4::new(0.0, 0.1 + r, 0.0, 0.0);
        let qd = Vector4::new(0.0, -0.5, 0.0, 0.0);
        let k = Kinematics::new(&o, r, &q, &qd, 0.0);
        let mob = Mobility::new(&p, &q, FrameMotion::Prescribed(0.0));
        let imp = impact(&k, &mob, 0.6, 0.5, 0.4);
        assert!(imp.sticks);
        assert_relative_eq!(qd[1] + imp.dv[1], 0.3, max_relative = 1e-14);
        assert_relative_eq!(imp.normal, p.ball_mass * 0.8, max_relative = 1e-14);
    }

    #[test]
    fn sliding_impact_on_a_held_plate_takes_coulomb_friction_along_the_whole_impulse() {
        // a locked frame decouples the normal from the slip (a_nt = 0): Poisson gives the normal
        // impulse (1 + e) m |g'|, and sliding throughout takes mu_k of it off the slip velocity
        // through the ball's inverse mass along the tangent, 1/m + R^2/J_b; a slip whose
        // stopping impulse fits the static cone ends rolling
        let p = Params::default();
        let o = Plate::circle(0.1).unwrap();
        let r = p.effective_radius();
        let (m, jb, e, mu_s, mu_k) = (p.ball_mass, p.ball_inertia, 0.5, 0.3, 0.2);
        let mob = Mobility::new(&p, &Vector4::new(0.0, 0.1 + r, 0.0, 0.0), FrameMotion::Prescribed(0.0));
        for (approach, slip) in [(-0.5, 2.0), (-0.5, -2.0), (-1.0, 3.0)] {
            let q = Vector4::new(0.0, 0.1 + r, 0.0, 0.0);
            let qd = Vector4::new(0.0, approach, slip / q[1], 0.0);
            let k = Kinematics::new(&o, r, &q, &qd, 0.0);
            let imp = impact(&k, &mob, e, mu_s, mu_k);
            let after = Kinematics::new(&o, r, &q, &(qd + imp.dv), 0.0);
            let normal = (1.0 + e) * m * -approach;
            let slip_after = k.slip_velocity - k.slip_velocity.signum() * mu_k * normal * (1.0 / m + r * r / jb);
            assert!(!imp.sticks && !imp.frictionless_fallback);
            assert_relative_eq!(imp.normal, normal, max_relative = 1e-13);
            assert_relative_eq!(imp.tangential, -k.slip_velocity.signum() * mu_k * normal, max_relative = 1e-13);
            assert_relative_eq!(after.gap_rate, -e * approach, max_relative = 1e-13);
            assert_relative_eq!(after.slip_velocity, slip_after, max_relative = 1e-12);
        }
        // a slow slip: stopped within the cone, the ball rolls off
        let q = Vector4::new(0.0, 0.1 + r, 0.0, 0.0);
        let qd = Vector4::new(0.0, -0.5, 0.02 / q[1], 0.0);
        let k = Kinematics::new(&o, r, &q, &qd, 0.0);
        let imp = impact(&k, &mob, e, mu_s, mu_k);
        assert!(imp.sticks);
        assert!(Kinematics::new(&o, r, &q, &(qd + imp.dv), 0.0).slip_velocity.abs() < 1e-15);
    }

    #[test]
    fn oblique_impacts_on_a_free_frame_never_add_energy() {
        // a light free frame couples normal and tangential responses: there Newton's law with
        // a sticking impulse adds energy (found by the step property test); Poisson's does not
        let m = 4.3e-3;
        let p = Params {
            ball_mass: m,
            ball_inertia: 2.0 / 3.0 * m * 16.55e-3f64.powi(2),
            frame_inertia: 5e-4,
            ..Params::default()
        };
        let (o, r) = (Plate::robot(), p.effective_radius());
        let energy = |q: &Coords, qd: &Coords| crate::dynamics::kinetic_energy(&p, q, qd);
        let (mut worst, mut impacts, mut fallbacks) = (f64::NEG_INFINITY, 0, 0);
        for i in 0..4000 {
            let x = i as f64;
            let varphi = -1.2 + 2.4 * (0.37 * x).sin().abs();
            let phi = o.contact_angle(varphi, r);
            let (rc, varphi) = o.center_of_ball(phi, r);
            let q = Vector4::new(0.0, rc, varphi, 0.0);
            let qd = Vector4::new(5.0 * (0.13 * x).sin(), -0.5 * (0.71 * x).cos().abs(), 3.0 * (0.29 * x).sin(), 0.0);
            let k = Kinematics::new(&o, r, &q, &qd, phi);
            if k.gap_rate >= 0.0 {
                continue;
            }
            impacts += 1;
            let mob = Mobility::new(&p, &q, FrameMotion::Free);
            let (e, mu) = ((0.47 * x).sin().abs(), 1.5 * (0.11 * x).cos().abs());
            let imp = impact(&k, &mob, e, mu, mu * (0.23 * x).sin().abs());
            fallbacks += imp.frictionless_fallback as usize;
            let after = qd + imp.dv;
            worst = worst.max(energy(&q, &after) - energy(&q, &qd));
            let kin = Kinematics::new(&o, r, &q, &after, phi);
            assert!(kin.gap_rate >= -1e-12, "still closing at {} m/s", kin.gap_rate);
        }
        assert!(impacts > 1000);
        eprintln!("{impacts} oblique impacts on a free frame: largest energy change {worst:.1e} J, {fallbacks} frictionless fallbacks");
        assert!(worst <= 1e-15, "an impact added {worst:.3e} J");
        assert_eq!(fallbacks, 0, "the sliding impulse needed the frictionless guard");
    }
}
