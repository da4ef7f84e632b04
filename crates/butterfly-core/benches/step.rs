//! One 10 ms control step in three regimes that training produces: the ball rolling in the
//! waist (and at the reference-grade tolerance 1e-11), a trained policy's recorded torques
//! (`tests/data/policy_seed*.csv`, replayed from their start states), and uniform random
//! torques within the env's 0.1 N m with a reset to a rolling start after a drop.

#[path = "../tests/common/mod.rs"]
mod common;

use butterfly_core::{Outline, Params, Simulator};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn simulator(params: Params) -> Simulator {
    Simulator::new(params, Outline::robot()).unwrap()
}

fn bench_rolling(c: &mut Criterion, name: &str, params: Params) {
    let mut sim = simulator(params);
    let (q, v) = sim.rest_state(0.3, 0.0);
    sim.set_state(q, v).unwrap();
    let start = sim.clone();
    let mut steps = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            // restart every 2 s so the ball keeps rolling in the waist instead of wandering
            if steps == 200 {
                sim = start.clone();
                steps = 0;
            }
            steps += 1;
            sim.step(black_box(0.0), 0.01).unwrap();
        })
    });
}

fn bench_policy(c: &mut Criterion) {
    let runs: Vec<_> = common::POLICY_RUNS.map(common::recorded).into();
    let mut sim = simulator(Params::default());
    let (mut run, mut step) = (0, usize::MAX);
    c.bench_function("control_step_10ms_policy_replay", |b| {
        b.iter(|| {
            if step >= runs[run].2.len() {
                run = (run + 1) % runs.len();
                sim.set_state(runs[run].0, runs[run].1).unwrap();
                step = 0;
            }
            sim.step(black_box(runs[run].2[step]), 0.01).unwrap();
            step += 1;
        })
    });
}

fn bench_random(c: &mut Criterion) {
    let mut sim = simulator(Params::default());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut steps = usize::MAX;
    c.bench_function("control_step_10ms_random_torque", |b| {
        b.iter(|| {
            // a rolling start near the waist after a drop or 20 s, as the env resets
            if steps >= 2000 || sim.gap() > 0.02 {
                let (q, v) = sim.rolling_state(rng.random_range(-0.05..0.05), 0.0, rng.random_range(-2.0..2.0), 0.0);
                sim.set_state(q, v).unwrap();
                steps = 0;
            }
            sim.step(black_box(rng.random_range(-0.1..0.1)), 0.01).unwrap();
            steps += 1;
        })
    });
}

fn control_step(c: &mut Criterion) {
    bench_rolling(c, "control_step_10ms_rolling", Params::default());
    bench_rolling(c, "control_step_10ms_rolling_tolerance_1e-11", Params { tolerance: 1e-11, ..Params::default() });
    bench_policy(c);
    bench_random(c);
}

criterion_group!(benches, control_step);
criterion_main!(benches);
