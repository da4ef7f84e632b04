//! Fuzz target of the documented ranges: robots drawn by the core's own robot distribution
//! (`RobotRanges::default()`, its frame inertia, friction, restitution, bearing friction, ball
//! mass and torque limit, on the nominal or the measured outline with smooth deviations), with a
//! rolling resistance's lever arm up to 0.2 mm (identification's bound, 5 times the real
//! robot's) on half of them, the ball started in the waist region rolling or lifted into flight, driven by torques within the
//! episode's limit held for 1-50 ms. Inside these ranges every step must succeed: any error,
//! a simulation error included, is a failure, as are a non-finite state, penetration, a gap in
//! contact and energy above the motor's work.
#![no_main]

use arbitrary::Arbitrary;
use butterfly_core::randomization::RobotRanges;
use butterfly_core::{ContactMode, Plate, Params, Simulator};
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector4;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

#[derive(Arbitrary, Debug)]
struct Input {
    seed: u64,
    measured_plate: bool,
    /// Rolling resistance: on or off, and its lever arm (a fraction of 0.2 mm).
    resistance: (bool, u16),
    /// Start: ball angle, frame angle, their rates, and a lift off the plate (fractions of the
    /// ranges below).
    start: [u16; 5],
    /// Commands: a fraction of the torque limit (-127..127 of it) and a duration (1-50 ms).
    commands: Vec<(i8, u8)>,
}

/// `x` (0..=65535) mapped onto `[low, high]`.
fn within(x: u16, low: f64, high: f64) -> f64 {
    low + (high - low) * f64::from(x) / 65535.0
}

fuzz_target!(|input: Input| {
    let nominal = Params::default();
    let plate = if input.measured_plate {
        Plate::measured()
    } else {
        Plate::robot()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(input.seed);
    let ranges = RobotRanges { plates: vec![Arc::new(plate)], ..RobotRanges::default() };
    let draw = ranges.draw(&mut rng, &nominal, &ranges.plates[0], 0.1);
    let (resisting, lever) = input.resistance;
    let rolling_resistance = if resisting { within(lever, 0.0, 2e-4) } else { 0.0 };
    let params = Params { rolling_resistance, ..draw.params };
    let mut sim = Simulator::with_outline(params, draw.outline).expect("a drawn robot is valid");
    let [a, b, c, d, e] = input.start;
    let (mut q, mut qd) = sim.rolling_state(within(a, -1.0, 1.0), within(b, -1.0, 1.0), within(c, -3.0, 3.0), within(d, -3.0, 3.0));
    // a lift of up to 10 mm along the radius: the ball then falls back onto the plate
    let lift = within(e, -0.01, 0.01).max(0.0);
    q[1] += lift;
    if lift > 0.0 {
        qd[3] = 0.0;
    }
    sim.set_state(Vector4::from(q), Vector4::from(qd)).expect("a rolling or lifted start is valid");
    for (fraction, length) in input.commands.into_iter().take(200) {
        let torque = draw.max_torque * f64::from(fraction) / 127.0;
        let duration = 1e-3 * f64::from(1 + length % 50);
        let (energy, theta) = (sim.energy(), sim.state().0[0]);
        if let Err(e) = sim.step(torque, duration) {
            panic!("step failed inside the documented ranges: {e}");
        }
        let (q, qd) = sim.state();
        assert!(q.iter().chain(qd.iter()).all(|x| x.is_finite()), "non-finite state {q:?} {qd:?}");
        assert!(sim.gap() > -1e-9, "penetration {} m in {:?}", sim.gap(), sim.modes());
        if sim.modes().contact != ContactMode::Flight {
            assert!(sim.gap().abs() < 1e-9, "gap {} m in contact", sim.gap());
        }
        let work = torque * (q[0] - theta);
        let scale = energy.abs() + work.abs() + sim.energy().abs();
        assert!(sim.energy() - energy - work <= 1e-9 + 1e-6 * scale, "energy above the motor work");
        if sim.gap() > 0.1 {
            // dropped far away: the rest is free fall
            return;
        }
    }
});
