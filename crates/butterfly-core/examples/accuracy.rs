//! Accuracy against cost of the error control: `cargo run --release --example accuracy`.
//!
//! For each local error tolerance, the worst coordinate error against the two reference
//! trajectories (tests/data, an independent DOP853 solution at rtol 1e-12) over 3 s of 10 ms
//! steps, the relative energy drift of 200 s of rolling in the waist (frame held by stiction),
//! and the wall time per 10 ms step of each.

use butterfly_core::{FrameDrive, Params, Plate, Simulator};
use nalgebra::Vector4;
use std::time::Instant;

type Row = (f64, Vector4<f64>, Vector4<f64>);

fn reference(name: &str) -> Vec<Row> {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("reference CSV");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            let x: Vec<f64> = l.split(',').map(|qd| qd.parse().expect("number")).collect();
            (x[0], Vector4::new(x[1], x[2], x[3], x[4]), Vector4::new(x[5], x[6], x[7], x[8]))
        })
        .collect()
}

fn plate() -> Plate {
    Plate::robot()
}

/// Worst coordinate error against `rows` and microseconds per step.
fn against_reference(rows: &[Row], command: f64, tolerance: f64) -> (f64, f64) {
    let params = Params {
        tolerance,
        friction_static: 10.0,
        friction_kinetic: 10.0,
        frame_coulomb: 0.0,
        frame_drive: FrameDrive::Velocity,
        ..Params::default()
    };
    let mut sim = Simulator::new(params, plate()).expect("simulator");
    sim.set_state(rows[0].1, rows[0].2).expect("reference start");
    let (mut worst, start) = (0.0f64, Instant::now());
    for pair in rows.windows(2) {
        sim.step(command, pair[1].0 - pair[0].0).expect("step");
        let q = sim.state().0;
        worst = (0..4).map(|i| (q[i] - pair[1].1[i]).abs()).fold(worst, f64::max);
    }
    (worst, start.elapsed().as_secs_f64() / (rows.len() - 1) as f64 * 1e6)
}

/// Worst relative energy drift over 200 s rolling in the waist and microseconds per step.
fn waist_drift(tolerance: f64) -> (f64, f64) {
    let mut sim = Simulator::new(Params { tolerance, ..Params::default() }, plate()).expect("simulator");
    let (q, qd) = sim.rest_state(0.3, 0.0);
    sim.set_state(q, qd).expect("rest state");
    let (e0, mut worst, start) = (sim.energy(), 0.0f64, Instant::now());
    for _ in 0..20_000 {
        sim.step(0.0, 0.01).expect("step");
        worst = worst.max((sim.energy() - e0).abs());
    }
    (worst / e0.abs(), start.elapsed().as_secs_f64() / 20_000.0 * 1e6)
}

fn main() {
    let locked: Vec<Row> = reference("waist_oscillation_locked_frame.csv").into_iter().step_by(10).collect();
    let turning: Vec<Row> = reference("waist_start_frame_turning.csv").into_iter().step_by(10).collect();
    println!("| tolerance | locked frame: error | us/step | turning frame: error | us/step | waist: energy drift | us/step |");
    println!("|---|---|---|---|---|---|---|");
    for tolerance in [1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12] {
        let (a, ta) = against_reference(&locked, 0.0, tolerance);
        let (b, tb) = against_reference(&turning, 0.5, tolerance);
        let (d, td) = waist_drift(tolerance);
        println!("| {tolerance:.0e} | {a:.1e} | {ta:.2} | {b:.1e} | {tb:.2} | {d:.1e} | {td:.2} |");
    }
}
