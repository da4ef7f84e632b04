//! Event location against finely resolved references, and bit-for-bit determinism.

mod common;
use butterfly_core::{EventKind, FrameDrive, Params, Plate, Simulator};
use common::*;
use nalgebra::Vector4;

/// A bouncing, rolling, slipping, lifting-off run on the default plate under a torque that
/// flings the ball off: impacts, captures into rolling, slip and lift-off.
fn eventful_run(params: Params, control: f64) -> (Vec<(f64, EventKind)>, Simulator) {
    let mut sim = sim(params);
    sim.set_state(Vector4::new(0.0, 0.069 + 0.0108468 + 0.01, 0.05, 0.0), Vector4::new(0.0, 0.0, 0.0, 5.0)).unwrap();
    let mut events = Vec::new();
    let mut t = 0.0;
    while t < 1.5 {
        let torque = if t < 0.6 { 0.0 } else { 0.08 };
        sim.step(torque, control).unwrap();
        events.extend(sim.events().iter().map(|e| (e.time, e.kind)));
        t += control;
    }
    (events, sim)
}

#[test]
fn event_times_agree_with_a_run_at_a_hundredth_of_the_step() {
    let coarse = Params { frame_coulomb: 0.0, ..Params::default() };
    let coarse_step = coarse.time_step;
    let fine = Params { time_step: 1e-5, ..coarse.clone() };
    let (a, _) = eventful_run(coarse, 0.01);
    let (b, _) = eventful_run(fine, 0.01);
    let kinds: Vec<_> = a.iter().map(|e| e.1).collect();
    assert_eq!(kinds, b.iter().map(|e| e.1).collect::<Vec<_>>(), "the same sequence of events");
    for kind in [EventKind::Impact, EventKind::SlipStart, EventKind::LiftOff] {
        assert!(kinds.contains(&kind), "the run has a {kind:?}: {kinds:?}");
    }
    let worst = a.iter().zip(&b).map(|(x, y)| (x.0 - y.0).abs()).fold(0.0, f64::max);
    eprintln!("{} events at time_step {coarse_step:.1e} s vs 1e-5 s: times differ by <= {worst:.1e} s", a.len());
    assert!(worst < 1e-9, "event times differ by up to {worst} s");
}

#[test]
fn impact_time_of_a_dropped_ball_is_exact() {
    // free fall from height h above the top of a circle: t = sqrt(2 h / g)
    let p = frictionless_frame(FrameDrive::Velocity);
    let (g, r) = (p.gravity, p.effective_radius());
    let mut sim = Simulator::new(p, Plate::circle(0.1).unwrap()).unwrap();
    for h in [1e-3, 0.01, 0.05] {
        sim.set_state(Vector4::new(0.0, 0.1 + r + h, 0.0, 0.0), Vector4::zeros()).unwrap();
        let start = sim.time();
        while sim.events().is_empty() {
            sim.step(0.0, 0.013).unwrap();
        }
        let t = sim.events()[0].time - start;
        assert!((t - (2.0 * h / g).sqrt()).abs() < 1e-12, "h = {h}: impact after {t} s");
    }
}

#[test]
fn same_inputs_give_bit_identical_trajectories() {
    let p = Params::default();
    let (a, sa) = eventful_run(p.clone(), 0.01);
    let (b, sb) = eventful_run(p, 0.01);
    assert_eq!(a, b);
    let ((qa, va), (qb, vb)) = (sa.state(), sb.state());
    assert_eq!(qa.as_slice(), qb.as_slice());
    assert_eq!(va.as_slice(), vb.as_slice());
}

/// Steps `a` and `b` alike under a varying torque that drops the ball: same states, modes
/// and event counts at every step.
fn assert_continue_alike(mut a: Simulator, mut b: Simulator) {
    for i in 0..300 {
        let torque = 0.08 * (i as f64 * 0.1).sin();
        a.step(torque, 0.01).unwrap();
        b.step(torque, 0.01).unwrap();
        assert_eq!(a.state().0.as_slice(), b.state().0.as_slice(), "step {i}");
        assert_eq!(a.state().1.as_slice(), b.state().1.as_slice(), "step {i}");
        assert_eq!((a.modes(), a.time(), a.events()), (b.modes(), b.time(), b.events()), "step {i}");
    }
    assert!(a.count(EventKind::LiftOff) > 0, "the run drops the ball");
}

fn rolling_for_half_a_second() -> Simulator {
    let mut sim = sim(Params::default());
    let (q, qd) = sim.rest_state(0.2, 0.0);
    sim.set_state(q, qd).unwrap();
    for _ in 0..50 {
        sim.step(0.02, 0.01).unwrap();
    }
    sim
}

#[test]
fn a_clone_continues_bit_identically() {
    let sim = rolling_for_half_a_second();
    let twin = sim.clone();
    assert_continue_alike(sim, twin);
}

#[test]
fn a_simulator_restored_from_bytes_continues_bit_identically() {
    let sim = rolling_for_half_a_second();
    let restored = Simulator::from_bytes(&sim.to_bytes()).unwrap();
    assert_continue_alike(sim, restored);
}

#[test]
fn bad_snapshot_bytes_are_errors() {
    let bytes = rolling_for_half_a_second().to_bytes();
    for bad in [&[][..], &bytes[..bytes.len() / 2], &[0xff; 64][..]] {
        let err = Simulator::from_bytes(bad).unwrap_err();
        assert!(err.to_string().contains("not a simulator snapshot"), "{err}");
    }
    let mut other_version = bytes.clone();
    other_version[0] = 2;
    assert!(Simulator::from_bytes(&other_version).unwrap_err().to_string().contains("format 2"));
}

#[test]
fn frame_stiction_holds_under_small_torque_and_releases_above_the_limit() {
    let p = Params { frame_coulomb: 0.002, ..Params::default() };
    let mut sim = sim(p);
    sim.set_state(sim.rest_state(0.0, 0.0).0, Vector4::zeros()).unwrap();
    sim.step(0.001, 0.5).unwrap();
    assert_eq!(sim.modes().frame, butterfly_core::FrameMode::Stuck, "0.001 N m < 0.002 N m stiction");
    assert_eq!(sim.state().1[0], 0.0, "a stuck frame does not creep");
    assert!((sim.frame_torque() + 0.001).abs() < 1e-6, "bearing holds {} N m", sim.frame_torque());
    sim.step(0.01, 0.05).unwrap();
    assert!(sim.count(EventKind::FrameRelease) >= 1 && sim.state().1[0] > 0.0, "0.01 N m breaks it free");
}

#[test]
fn rolling_state_starts_rolling_with_the_requested_rates() {
    let mut sim = sim(Params::default());
    let (q, qd) = sim.rolling_state(0.3, 0.1, -1.5, 0.4);
    sim.set_state(q, qd).unwrap();
    assert_eq!(sim.modes().contact, butterfly_core::ContactMode::Stick);
    let (q1, v1) = sim.state();
    assert!(sim.slip_velocity().abs() < 1e-14, "slip {}", sim.slip_velocity());
    assert!((v1 - qd).norm() < 1e-12 && (q1 - q).norm() < 1e-15, "set_state kept the rolling state");
    assert!(v1[0] == 0.4 && (v1[2] + 1.5).abs() < 1e-15, "rates {v1:?}");
}

/// A robot of the robot distribution whose ball, captured on a frame that is just stopping,
/// lifted off, landed once the frame had stopped and set it turning again, 10,000 times in one
/// step (found by the `task` fuzz target): a frame its friction stops within a microsecond of a
/// plastic impact is stopped there.
#[test]
fn a_ball_captured_on_a_stopping_frame_does_not_chatter() {
    use butterfly_core::randomization::RobotRanges;
    use rand::SeedableRng;
    use std::sync::Arc;
    let ranges = RobotRanges { plates: vec![Arc::new(Plate::robot())], ..RobotRanges::default() };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17_096_272_963_946_812);
    let draw = ranges.draw(&mut rng, &Params::default(), &ranges.plates[0], 0.1);
    let mut sim = Simulator::with_outline(draw.params, draw.outline).unwrap();
    let (mut q, qd) = sim.rolling_state(1.0, 1.0, -3.0, 0.5058);
    q[1] += 0.0016859;
    sim.set_state(q, Vector4::new(qd[0], qd[1], qd[2], 0.0)).unwrap();
    let fractions = [1, -1, -1, -1, 59, -68, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1];
    for fraction in fractions {
        sim.step(draw.max_torque * f64::from(fraction) / 127.0, 0.006).unwrap();
        assert!(sim.events().len() < 100, "{} events in one step", sim.events().len());
    }
}
