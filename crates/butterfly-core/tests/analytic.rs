//! The analytic checks of docs/physics.md section 8, each against a closed-form answer computed
//! from the parameters, not against the simulator itself.

mod common;
use butterfly_core::{ContactMode, EventKind, FrameDrive, Params, Plate, Simulator};
use common::*;
use nalgebra::Vector4;
use std::f64::consts::PI;

/// Frame locked (velocity drive, command 0), ample friction so the ball rolls.
fn locked_rolling() -> Params {
    Params { friction_static: 1e6, friction_kinetic: 1e6, ..frictionless_frame(FrameDrive::Velocity) }
}

fn circle_sim(radius: f64, params: Params) -> Simulator {
    Simulator::new(params, Plate::circle(radius).unwrap()).unwrap()
}

/// Steps of `dt` until an event of `kind` (or `t_max`); the first such event.
fn run_until(sim: &mut Simulator, command: f64, dt: f64, t_max: f64, kind: EventKind) -> butterfly_core::Event {
    while sim.time() < t_max {
        sim.step(command, dt).unwrap();
        if let Some(e) = sim.events().iter().find(|e| e.kind == kind) {
            return *e;
        }
    }
    panic!("no {kind:?} before t = {t_max} s");
}

#[test]
fn small_oscillation_in_the_waist_has_the_rolling_period() {
    let p = locked_rolling();
    let mut sim = sim(p.clone());
    let r = p.effective_radius();
    let k = p.inertia_ratio();
    let period = 2.0 * PI * ((1.0 + k) * (waist_curvature_radius() - r) / p.gravity).sqrt();
    let (q, qd) = sim.rest_state(2e-4, 0.0);
    sim.set_state(q, qd).unwrap();
    let dt = 1e-4;
    let mut crossings = Vec::new();
    let mut last = sim.state().0[2];
    while crossings.len() < 21 {
        sim.step(0.0, dt).unwrap();
        let now = sim.state().0[2];
        if last > 0.0 && now <= 0.0 || last < 0.0 && now >= 0.0 {
            crossings.push(sim.time() - dt * now / (now - last));
        }
        last = now;
    }
    let measured = (crossings[20] - crossings[0]) / 10.0;
    eprintln!("waist period: {measured:.9} s, analytic {period:.9} s, relative error {:.1e}", measured / period - 1.0);
    assert!((measured / period - 1.0).abs() < 1e-6, "period {measured} s, analytic {period} s");
}

#[test]
fn ball_rolling_off_a_circle_separates_where_cos_alpha_is_2_over_3_plus_k() {
    let p = locked_rolling();
    let (k, alpha0) = (p.inertia_ratio(), 0.01f64);
    let mut sim = circle_sim(0.1, p);
    let (q, qd) = sim.rest_state(alpha0, 0.0);
    sim.set_state(q, qd).unwrap();
    let lift = run_until(&mut sim, 0.0, 0.01, 5.0, EventKind::LiftOff);
    // energy with the correct no-slip condition: v^2 (1 + k) = 2 g (r + R)(cos a0 - cos a)
    let expected = (2.0 * alpha0.cos() / (3.0 + k)).acos();
    eprintln!("rolling separation: {:.9} rad, analytic {expected:.9} rad", lift.q[2]);
    assert!((lift.q[2] - expected).abs() < 1e-6, "separated at {} rad, analytic {expected} rad", lift.q[2]);
    assert_eq!(sim.count(EventKind::LiftOff), 1, "one separation, no flicker");
}

#[test]
fn frictionless_ball_separates_where_cos_alpha_is_2_over_3() {
    let p = Params { friction_static: 0.0, friction_kinetic: 0.0, ..locked_rolling() };
    let alpha0 = 0.01f64;
    let mut sim = circle_sim(0.1, p);
    let (q, qd) = sim.rest_state(alpha0, 0.0);
    sim.set_state(q, qd).unwrap();
    assert!(matches!(sim.modes().contact, ContactMode::Slip(_)), "without friction the ball slides");
    let lift = run_until(&mut sim, 0.0, 0.01, 5.0, EventKind::LiftOff);
    let expected = (2.0 * alpha0.cos() / 3.0).acos();
    eprintln!("frictionless separation: {:.9} rad, analytic {expected:.9} rad", lift.q[2]);
    assert!((lift.q[2] - expected).abs() < 1e-6, "separated at {} rad, analytic {expected} rad", lift.q[2]);
    assert_eq!(lift.qd[3], 0.0, "no friction, no spin");
}

#[test]
fn rolling_acceleration_on_a_circle_is_g_sin_alpha_over_1_plus_k() {
    let p = locked_rolling();
    let k = p.inertia_ratio();
    let mut sim = circle_sim(0.5, p.clone());
    let (mut worst, mut radial) = (0.0f64, 0.0f64);
    for alpha in [0.1f64, 0.3, -0.7] {
        let (q, qd) = sim.rest_state(alpha, 0.0);
        sim.set_state(q, qd).unwrap();
        let a = sim.accelerations();
        let tangential = q[1] * a[2];
        let expected = p.gravity * alpha.sin() / (1.0 + k);
        worst = worst.max((tangential / expected - 1.0).abs());
        radial = radial.max(a[1].abs());
    }
    eprintln!("rolling acceleration on a circle: worst relative error {worst:.1e}, |R_c''| <= {radial:.1e} m/s^2");
    assert!(worst < 1e-12 && radial < 1e-12, "relative error {worst}, R_c'' = {radial} on a circle at rest");
}

#[test]
fn sliding_ball_starts_rolling_at_the_coulomb_time_and_speed() {
    // a circle of 1 km radius is flat to 1e-6 over the distance slid
    let p = Params { friction_static: 0.5, friction_kinetic: 0.4, ..locked_rolling() };
    let (k, mu) = (p.inertia_ratio(), p.friction_kinetic * p.groove_factor());
    let mut sim = circle_sim(1e3, p.clone());
    let (q, _) = sim.rest_state(0.0, 0.0);
    let v0 = 0.2;
    sim.set_state(q, Vector4::new(0.0, 0.0, v0 / q[1], 0.0)).unwrap();
    assert_eq!(sim.modes().contact, ContactMode::Slip(1.0));
    let stick = run_until(&mut sim, 0.0, 1e-3, 1.0, EventKind::StickStart);
    let t_star = v0 * k / (mu * p.gravity * (1.0 + k));
    let v_star = v0 / (1.0 + k);
    eprintln!(
        "slip to roll: t = {:.9} s (analytic {t_star:.9}), v = {:.9} m/s (analytic {v_star:.9})",
        stick.time,
        stick.q[1] * stick.qd[2]
    );
    assert!((stick.time / t_star - 1.0).abs() < 1e-4, "rolls from {} s, analytic {t_star} s", stick.time);
    assert!(
        (stick.q[1] * stick.qd[2] / v_star - 1.0).abs() < 1e-4,
        "speed {}, analytic {v_star}",
        stick.q[1] * stick.qd[2]
    );
}

#[test]
fn dropped_ball_rebounds_to_e_squared_h_and_comes_to_rest() {
    let p = Params { restitution: 0.6, ..locked_rolling() };
    let (e, g, r, plate) = (p.restitution, p.gravity, p.effective_radius(), 0.1);
    let mut sim = circle_sim(plate, p);
    let h = 0.02;
    sim.set_state(Vector4::new(0.0, plate + r + h, 0.0, 0.0), Vector4::zeros()).unwrap();
    let hit = run_until(&mut sim, 0.0, 0.01, 1.0, EventKind::Impact);
    assert!((hit.time / (2.0 * h / g).sqrt() - 1.0).abs() < 1e-9, "impact at {} s", hit.time);
    // free-flight apex above the contact height after the bounce
    let apex = hit.q[1] + hit.qd[1] * hit.qd[1] / (2.0 * g) - (plate + r);
    eprintln!("rebound: {apex:.12} m, analytic e^2 h = {:.12} m", e * e * h);
    assert!((apex / (e * e * h) - 1.0).abs() < 1e-9, "rebound {apex} m, analytic {} m", e * e * h);
    for _ in 0..200 {
        sim.step(0.0, 0.01).unwrap();
    }
    assert_eq!(sim.modes().contact, ContactMode::Stick, "bouncing ends in finite time");
    assert!(sim.count(EventKind::Impact) < 30, "{} impacts", sim.count(EventKind::Impact));
    assert!(sim.gap().abs() < 1e-15);
}

#[test]
fn free_flight_is_a_parabola_with_constant_spin_and_the_frame_obeys_its_torque() {
    let p = frictionless_frame(FrameDrive::Torque);
    let (g, jf) = (p.gravity, p.frame_inertia);
    let mut sim = sim(p);
    let (q0, v0) = (Vector4::new(0.2, 0.3, 0.1, 0.0), Vector4::new(1.0, 0.5, -2.0, 30.0));
    sim.set_state(q0, v0).unwrap();
    let (u, t) = (0.01, 0.05);
    sim.step(u, t).unwrap();
    assert_eq!(sim.modes().contact, ContactMode::Flight);
    let inertial = |q: &Vector4<f64>, qd: &Vector4<f64>| {
        let (beta, dbeta) = (q[2] - q[0], qd[2] - qd[0]);
        let (x, y) = (q[1] * beta.sin(), q[1] * beta.cos());
        let (vx, vy) = (qd[1] * beta.sin() + q[1] * dbeta * beta.cos(), qd[1] * beta.cos() - q[1] * dbeta * beta.sin());
        (x, y, vx, vy)
    };
    let (x0, y0, vx0, vy0) = inertial(&q0, &v0);
    let (q, qd) = sim.state();
    let (x, y, ..) = inertial(&q, &qd);
    let position = (x - (x0 + vx0 * t)).abs().max((y - (y0 + vy0 * t - 0.5 * g * t * t)).abs());
    let spin = (qd[0] + qd[3] - (v0[0] + v0[3])).abs();
    let frame = (q[0] - (q0[0] + v0[0] * t + 0.5 * u / jf * t * t)).abs();
    eprintln!("free flight: centre off the parabola by {position:.1e} m, spin by {spin:.1e} rad/s, frame angle by {frame:.1e} rad");
    assert!(position < 1e-15 && spin < 1e-13 && frame < 1e-14, "{position:e} m, {spin:e} rad/s, {frame:e} rad");
}

#[test]
fn pure_rolling_conserves_energy_for_60_s_and_stays_on_the_manifold() {
    // the frame held still (velocity drive at 0) does no work; a free frame with the ball on top
    // is an inverted pendulum and drops the ball (next test)
    let p = Params { friction_static: 1e3, friction_kinetic: 1e3, ..frictionless_frame(FrameDrive::Velocity) };
    let mut sim = sim(p);
    // released in the concave waist: the normal force stays positive (reference file 1)
    // the motion's own energy: above the ball at rest at the bottom of the waist
    let (q, qd) = sim.rest_state(0.0, 0.0);
    sim.set_state(q, qd).unwrap();
    let rest = sim.energy();
    let (q, qd) = sim.rest_state(0.23, 0.0);
    sim.set_state(q, qd).unwrap();
    let e0 = sim.energy();
    let motion = e0 - rest;
    let (mut drift, mut gap, mut slip) = (0.0f64, 0.0f64, 0.0f64);
    let mut swing = (f64::INFINITY, f64::NEG_INFINITY);
    while sim.time() < 60.0 {
        sim.step(0.0, 0.01).unwrap();
        assert_eq!(sim.modes().contact, ContactMode::Stick, "left rolling at t = {} s", sim.time());
        drift = drift.max((sim.energy() - e0).abs());
        gap = gap.max(sim.gap().abs());
        slip = slip.max(sim.slip_velocity().abs());
        let varphi = sim.state().0[2];
        swing = (swing.0.min(varphi), swing.1.max(varphi));
    }
    assert!(swing.1 - swing.0 > 0.3, "the ball moved over {swing:?} rad");
    eprintln!(
        "60 s rolling: energy drift {:.1e} of the motion's energy {motion:.2e} J, gap {gap:.1e} m, slip {slip:.1e} m/s",
        drift / motion
    );
    assert!(motion > 0.0 && drift / motion < 1e-6, "energy drift {} of the motion's energy", drift / motion);
    assert!(gap < 1e-9, "constraint drift {gap} m");
    assert!(slip < 1e-9, "slip speed {slip} m/s while rolling");
}

#[test]
fn free_frame_conserves_energy_while_rolling_and_in_flight_and_slip_only_dissipates() {
    // with the ball on top the free frame is an inverted pendulum: the ball rolls, slips
    // briefly as the normal force vanishes, lifts off and flies
    let p = Params { friction_static: 1e3, friction_kinetic: 1e3, ..frictionless_frame(FrameDrive::Torque) };
    let mut sim = sim(p.clone());
    let (q, qd) = sim.rest_state(0.23, 0.0);
    sim.set_state(q, qd).unwrap();
    let e0 = sim.energy();
    let (mut rolling, mut rolling_kinetic, mut flying, mut kinetic) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut at_lift_off: Option<f64> = None;
    while sim.time() < 10.0 {
        let before = sim.energy();
        sim.step(0.0, 0.01).unwrap();
        match (sim.modes().contact, sim.events().is_empty(), at_lift_off) {
            (ContactMode::Stick, true, None) => {
                rolling = rolling.max((sim.energy() - e0).abs());
                let (q, qd) = sim.state();
                rolling_kinetic = rolling_kinetic.max(butterfly_core::dynamics::kinetic_energy(&p, &q, &qd));
            }
            (ContactMode::Flight, true, Some(e)) => {
                flying = flying.max((sim.energy() - e).abs());
                let (q, qd) = sim.state();
                kinetic = kinetic.max(butterfly_core::dynamics::kinetic_energy(&p, &q, &qd));
            }
            (ContactMode::Flight, false, None) => {
                assert!(sim.energy() <= before, "energy rose across slip and lift-off");
                at_lift_off = Some(sim.energy());
            }
            other => panic!("unexpected sequence at t = {} s: {other:?}", sim.time()),
        }
    }
    assert!(at_lift_off.is_some(), "the ball falls off");
    // drifts relative to the motion's own energy: the kinetic energy the ball and frame reach
    // while rolling (from rest, it is the potential energy released), then while falling
    eprintln!(
        "free frame: drift while rolling {:.1e} of the kinetic energy reached ({rolling_kinetic:.2e} J), in flight {:.1e}",
        rolling / rolling_kinetic,
        flying / kinetic
    );
    assert!(rolling / rolling_kinetic < 1e-9, "relative drift while rolling {}", rolling / rolling_kinetic);
    assert!(flying / kinetic < 1e-12, "drift in flight {flying} J of {kinetic} J kinetic");
}

/// Arc length of the ball-centre curve from contact angle `a` to `b` [rad], by composite
/// Simpson quadrature of `(1 + R kappa) |P'|`.
fn centre_arc_length(o: &Plate, radius: f64, a: f64, b: f64) -> f64 {
    let n = 2 * ((b - a).abs() * 5_000.0) as usize + 2;
    let h = (b - a) / n as f64;
    let f = |x: f64| {
        let fr = o.frame(x);
        (1.0 + radius * fr.curvature) * fr.speed
    };
    let inner: f64 = (1..n).map(|i| f(a + h * i as f64) * if i % 2 == 1 { 4.0 } else { 2.0 }).sum();
    (f(a) + f(b) + inner) * h / 3.0
}

#[test]
fn rolling_turns_the_ball_by_the_centre_arc_length_over_a_lap() {
    // the ball rolls laps along the plate under a virtual holonomic constraint
    // theta = varphi - 0.3 sin(2 varphi), tracked in velocity drive
    let p = Params { friction_static: 10.0, friction_kinetic: 10.0, ..frictionless_frame(FrameDrive::Velocity) };
    let mut sim = sim(p.clone());
    let (q, _) = sim.rest_state(0.0, 0.0);
    // started with psi' = 0 the ball first slips into rolling; measure from then on
    sim.set_state(q, Vector4::new(4.0 * 0.4, 0.0, 4.0, 0.0)).unwrap();
    sim.step(1.6, 0.01).unwrap();
    assert_eq!(sim.modes().contact, ContactMode::Stick);
    let (phi0, psi0) = (sim.contact_angle(), sim.state().0[3]);
    let r = p.effective_radius();
    let mut worst = 0.0f64;
    while sim.state().0[2].abs() < 2.0 * PI + 0.5 {
        assert!(sim.time() < 40.0, "no lap in 40 s: varphi = {}", sim.state().0[2]);
        let (q, qd) = sim.state();
        let target = q[2] - 0.3 * (2.0 * q[2]).sin();
        let rate = (1.0 - 0.6 * (2.0 * q[2]).cos()) * qd[2];
        sim.step(rate + 5.0 * (target - q[0]), 0.01).unwrap();
        assert_eq!(sim.modes().contact, ContactMode::Stick, "left rolling at t = {} s", sim.time());
        if sim.events().is_empty() && ((sim.time() * 100.0).round() as u64).is_multiple_of(50) {
            let s_c = centre_arc_length(&sim.model().outline, r, phi0, sim.contact_angle());
            worst = worst.max((sim.state().0[3] + s_c / r - psi0).abs());
        }
    }
    eprintln!(
        "rolling kinematics over {:.2} rad of varphi: |psi + s_c/R - const| <= {worst:.1e} rad",
        sim.state().0[2]
    );
    assert!(worst < 1e-8, "psi + s_c / R drifted by {worst} rad over a lap");
}
