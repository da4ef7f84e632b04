//! Rolling trajectories against an independent reduced model (tests/data/waist_*.csv, written by
//! tests/data/generate_waist.py: DOP853 at rtol 1e-12): the error follows the local error
//! tolerance, within 100 times it on the coordinates and 1000 times it on the rates over 3 s, at
//! the default and at 1e-11.

mod common;
use butterfly_core::{ContactMode, FrameDrive, Params};
use common::*;

/// Steps of 10 ms (the default control period), compared every 10 ms.
fn compare(name: &str, command: f64, tolerance: f64) -> (f64, f64) {
    let rows: Vec<_> = reference(name).into_iter().step_by(10).collect();
    // the reference rolls without slip whatever the friction force: give the contact ample friction
    let params =
        Params { friction_static: 10.0, friction_kinetic: 10.0, tolerance, ..frictionless_frame(FrameDrive::Velocity) };
    let mut sim = sim(params);
    sim.set_state(rows[0].1, rows[0].2).unwrap();
    let (mut worst_q, mut worst_v) = (0.0f64, 0.0f64);
    for pair in rows.windows(2) {
        sim.step(command, pair[1].0 - pair[0].0).unwrap();
        assert_eq!(sim.modes().contact, ContactMode::Stick, "{name}: left rolling at t = {}", pair[1].0);
        let (q, qd) = sim.state();
        for i in 0..4 {
            worst_q = worst_q.max((q[i] - pair[1].1[i]).abs());
            worst_v = worst_v.max((qd[i] - pair[1].2[i]).abs());
        }
    }
    (worst_q, worst_v)
}

fn check(name: &str, label: &str, command: f64) {
    for tolerance in [Params::default().tolerance, 1e-11] {
        let (q, qd) = compare(name, command, tolerance);
        eprintln!("{label}, tolerance {tolerance:.0e}: worst |dq| = {q:.3e}, worst |dqd| = {qd:.3e}");
        assert!(q < 100.0 * tolerance, "{label}: worst coordinate error {q:.3e} at tolerance {tolerance:.0e}");
        assert!(qd < 1000.0 * tolerance, "{label}: worst rate error {qd:.3e} at tolerance {tolerance:.0e}");
    }
}

#[test]
fn waist_oscillation_with_the_frame_locked_matches_the_reference() {
    check("waist_oscillation_locked_frame.csv", "locked frame", 0.0);
}

#[test]
fn frame_turning_at_constant_speed_matches_the_reference() {
    check("waist_start_frame_turning.csv", "turning frame", 0.5);
}
