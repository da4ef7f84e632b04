//! Extreme regimes: bouncing to rest, a frame spun fast enough to fling the ball off, slip under
//! a large torque.

mod common;
use butterfly_core::{ContactMode, EventKind, FrameDrive, Outline, Params, Simulator};
use common::*;
use nalgebra::Vector4;

#[test]
fn bouncing_on_the_apex_follows_the_geometric_series_and_ends_captured() {
    // dropped onto the top of a circle the ball bounces straight up and down: impact n comes at
    // t_1 + sum_{j<n} 2 e^j v0 / g, and the first rebound slower than capture_speed is plastic
    let p = Params { restitution: 0.6, capture_speed: 1e-2, ..frictionless_frame(FrameDrive::Velocity) };
    let (e, g, r, h) = (p.restitution, p.gravity, p.effective_radius(), 0.02);
    let v0 = (2.0 * g * h).sqrt();
    let capture_speed = p.capture_speed;
    let mut sim = Simulator::new(p, Outline::circle(0.1).unwrap()).unwrap();
    sim.set_state(Vector4::new(0.0, 0.1 + r + h, 0.0, 0.0), Vector4::zeros()).unwrap();
    let mut impacts = Vec::new();
    while sim.time() < 2.0 {
        sim.step(0.0, 0.01).unwrap();
        impacts.extend(sim.events().iter().filter(|ev| ev.kind == EventKind::Impact).map(|ev| ev.time));
    }
    let mut expected = vec![v0 / g];
    while e.powi(expected.len() as i32) * v0 >= capture_speed {
        let n = expected.len() as i32;
        expected.push(expected[expected.len() - 1] + 2.0 * e.powi(n) * v0 / g);
    }
    assert_eq!(impacts.len(), expected.len(), "impacts at {impacts:?}");
    for (t, want) in impacts.iter().zip(&expected) {
        assert!((t - want).abs() < 1e-9, "impact at {t} s, analytic {want} s");
    }
    assert_eq!(sim.modes().contact, ContactMode::Stick, "captured into rolling (at rest)");
    assert!(sim.state().1.norm() < 1e-12, "at rest: {:?}", sim.state().1);
}

#[test]
fn a_frame_spun_fast_flings_the_ball_off_and_the_run_goes_on() {
    // velocity drive: the frame reaches 60 rad/s within 0.3 s with the ball in the waist
    let mut sim = sim(Params { frame_drive: FrameDrive::Velocity, ..Params::default() });
    let (q, v) = sim.rest_state(0.0, 0.0);
    sim.set_state(q, v).unwrap();
    let mut events = 0;
    for i in 0..200 {
        let speed = (200.0 * 0.01 * (i + 1) as f64).min(60.0);
        sim.step(speed, 0.01).unwrap();
        events += sim.events().len();
        let (q, v) = sim.state();
        assert!(q.iter().chain(v.iter()).all(|x| x.is_finite()));
        assert!(sim.gap() > -1e-12);
    }
    assert!(sim.count(EventKind::LiftOff) >= 1, "the ball leaves the plate");
    assert!(events < 200, "{events} events");
    assert_eq!(sim.modes().contact, ContactMode::Flight);
    assert!(sim.gap() > 0.1, "flung away: gap {} m", sim.gap());
}

#[test]
fn slip_under_a_large_torque_obeys_coulomb_and_the_work_bound() {
    // 1 N m, ten times the env's limit, on a frame with the ball rolling in the waist
    let p = Params { frame_coulomb: 0.0, ..Params::default() };
    let mu = p.friction_kinetic * p.groove_factor();
    let mut sim = sim(p);
    let (q, v) = sim.rolling_state(0.0, 0.0, 0.5, 0.0);
    sim.set_state(q, v).unwrap();
    let mut slipping = 0;
    for _ in 0..30 {
        let (energy, theta) = (sim.energy(), sim.state().0[0]);
        sim.step(1.0, 0.01).unwrap();
        let work = 1.0 * (sim.state().0[0] - theta);
        assert!(sim.energy() - energy <= work + 1e-9, "energy above the motor work");
        if let ContactMode::Slip(dir) = sim.modes().contact {
            slipping += 1;
            let (friction, normal) = (sim.friction_force(), sim.normal_force());
            assert!(
                (friction + dir * mu * normal).abs() <= 1e-12 * normal.abs().max(1.0),
                "{friction} N at {normal} N"
            );
            assert!(sim.slip_velocity() * dir > 0.0, "friction opposes the slip");
        }
        if sim.modes().contact == ContactMode::Flight {
            break;
        }
    }
    assert!(sim.count(EventKind::SlipStart) >= 1 && slipping >= 1, "the torque makes the ball slip");
}
