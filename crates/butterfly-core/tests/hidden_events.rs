//! Events that begin and end inside one sub-step: a brief slip in contact and a grazing touch in
//! flight, found at the default settings as at refined ones.

mod common;
use butterfly_core::{EventKind, FrameDrive, Params, Plate, Simulator};
use common::*;
use nalgebra::Vector4;
use proptest::prelude::*;

/// States after each of the first `steps` torques and the events seen, at `params`.
fn replay(params: Params, name: &str, steps: usize) -> (Vec<[f64; 8]>, Vec<EventKind>) {
    let run = recorded(name);
    let mut sim = sim(params);
    sim.set_state(run.q, run.qd).unwrap();
    let (mut states, mut kinds) = (Vec::new(), Vec::new());
    for &u in run.torques.iter().take(steps) {
        sim.step(u, 0.01).unwrap();
        let (q, qd) = sim.state();
        states.push(std::array::from_fn(|i| if i < 4 { q[i] } else { qd[i - 4] }));
        kinds.extend(sim.events().iter().map(|e| e.kind));
    }
    (states, kinds)
}

#[test]
fn recorded_policy_torques_give_the_refined_trajectory_at_the_defaults() {
    // seed 9 slipped for about 20 ms at step 71 where the defaults saw no slip
    for name in POLICY_RUNS {
        let refined = Params { time_step: 1e-4, tolerance: 1e-12, ..Params::default() };
        let (a, ka) = replay(Params::default(), name, 120);
        let (b, kb) = replay(refined, name, 120);
        assert_eq!(ka, kb, "{name}: the same events");
        let worst = a.iter().zip(&b).flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max);
        eprintln!("{name}: {} events, default vs refined <= {worst:.1e}", ka.len());
        assert!(worst < 1e-6, "{name}: default and refined runs differ by {worst:.3e}");
    }
}

/// A ball skimming a still or turning circle plate of 0.1 m: in the inertial frame its centre
/// passes `depth` [m] inside the contact circle at inertial angle `angle` [rad] (from the plate's
/// y axis), moving along the circle at `speed` [m/s]; returns the state `lead` [s] before that
/// deepest point, the frame turning at `omega` [rad/s], and the simulator (velocity drive).
fn skim(depth: f64, speed: f64, angle: f64, omega: f64, lead: f64) -> (Simulator, Vector4<f64>, Vector4<f64>) {
    let p = frictionless_frame(FrameDrive::Velocity);
    let (g, contact) = (p.gravity, 0.1 + p.effective_radius());
    let sim = Simulator::new(p, Plate::circle(0.1).unwrap()).unwrap();
    let (s, c) = angle.sin_cos();
    let r = contact - depth;
    let (x, y, vx, vy) = (r * s, r * c, speed * c, -speed * s);
    // back along the parabola
    let (x, y, vx, vy) = (x - vx * lead, y - vy * lead - 0.5 * g * lead * lead, vx, vy + g * lead);
    let rc = x.hypot(y);
    let beta_rate = (y * vx - x * vy) / (rc * rc);
    let q = Vector4::new(0.0, rc, x.atan2(y), 0.0);
    let qd = Vector4::new(omega, (x * vx + y * vy) / rc, beta_rate + omega, -omega);
    (sim, q, qd)
}

/// Runs `n` control periods of 10 ms in steps of `dt` [s] at frame speed `omega`; returns the
/// final state and the number of impacts.
fn run(mut sim: Simulator, q: Vector4<f64>, qd: Vector4<f64>, omega: f64, n: usize, dt: f64) -> ([f64; 8], u64) {
    sim.set_state(q, qd).unwrap();
    let per = (0.01 / dt).round() as usize;
    for _ in 0..n * per {
        sim.step(omega, dt).unwrap();
        assert!(sim.gap() > -1e-10, "penetration {}", sim.gap());
    }
    let (q, qd) = sim.state();
    (std::array::from_fn(|i| if i < 4 { q[i] } else { qd[i - 4] }), sim.count(EventKind::Impact))
}

/// Largest difference of two states `(q, qd)`, the rates' relative to `1 + |rate|`.
fn relative_difference(a: &[f64; 8], b: &[f64; 8]) -> f64 {
    (0..8).map(|i| (a[i] - b[i]).abs() / if i < 4 { 1.0 } else { 1.0 + a[i].abs() }).fold(0.0, f64::max)
}

#[test]
fn a_touch_shorter_than_the_step_is_an_impact() {
    // thrown flat at 2 m/s over the top of a held circle, 0.05 mm deep at 5 ms for about 4 ms
    let (sim, q, qd) = skim(5e-5, 2.0, 0.0, 0.0, 0.005);
    let (coarse, impacts) = run(sim.clone(), q, qd, 0.0, 1, 0.01);
    let (fine, fine_impacts) = run(sim, q, qd, 0.0, 1, 1e-5);
    assert_eq!((impacts, fine_impacts), (1, 1));
    let worst = relative_difference(&coarse, &fine);
    eprintln!("0.05 mm throw: psi' = {:.6} rad/s after one step, one step vs 1,000 differ by {worst:.1e}", coarse[7]);
    assert!(worst < 1e-9, "one step and 1,000 steps differ by {worst:.3e}: {coarse:?} vs {fine:?}");
    assert!(coarse[7] < -1.0, "the impact spun the ball: psi' = {}", coarse[7]);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn random_skims_touch_at_the_defaults_as_in_steps_of_10_us(
        log_depth in -7.0f64..-3.0,
        speed in 0.1f64..5.0,
        angle in -3.2f64..3.2,
        omega in prop_oneof![Just(0.0), -5.0f64..5.0],
    ) {
        let depth = 10f64.powf(log_depth);
        let (g, contact) = (9.81, 0.1 + Params::default().effective_radius());
        // a skim needs the path to curve away from the plate at its deepest point
        let curving = speed * speed / (contact - depth) - g * angle.cos();
        prop_assume!(curving > 1.0);
        let lead = 2.0 * (2.0 * depth / curving).sqrt();
        let n = ((2.0 * lead + 1e-3) / 0.01).ceil() as usize;
        let (sim, q, qd) = skim(depth, speed, angle, omega, lead);
        // and to start clear of the plate (the parabola is only near a circle at its deepest point)
        prop_assume!(q[1] > contact + 0.5 * depth);
        let (coarse, impacts) = run(sim.clone(), q, qd, omega, n, 0.01);
        let (fine, fine_impacts) = run(sim, q, qd, omega, n, 1e-5);
        prop_assert!(impacts >= 1 && impacts == fine_impacts, "impacts {impacts} vs {fine_impacts}");
        // rates relative to 1 + |rate|, as the integrator's tolerance
        let worst = relative_difference(&coarse, &fine);
        prop_assert!(worst < 1e-9, "10 ms and 10 us steps differ by {worst:.3e}: {coarse:?} vs {fine:?}");
    }
}
