//! One 10 ms control step in the default rolling regime, at the default tolerance (1e-9) and
//! at the reference-grade 1e-11.

use butterfly_core::{Outline, Params, Simulator};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench_rolling(c: &mut Criterion, name: &str, params: Params) {
    let outline = Outline::butterfly(0.1095, 0.0405).unwrap();
    let mut sim = Simulator::new(params, outline).unwrap();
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

fn control_step(c: &mut Criterion) {
    bench_rolling(c, "control_step_10ms_rolling", Params::default());
    bench_rolling(c, "control_step_10ms_rolling_tolerance_1e-11", Params { tolerance: 1e-11, ..Params::default() });
}

criterion_group!(benches, control_step);
criterion_main!(benches);
