//! One 10 ms control step in the three regimes of [`butterfly_core::workload`]: the ball
//! rolling in the waist (and at the reference-grade tolerance 1e-11), a trained policy's
//! recorded torques (`tests/data/policy_seed*.csv`, replayed from their start states), and
//! uniform random torques within the env's 0.1 N m with a reset to a rolling start after a drop;
//! the first and the last with the rolling resistance and torque bias of a real robot on.

#[path = "../tests/common/mod.rs"]
mod common;

use butterfly_core::workload::{Regime, Workload};
use butterfly_core::Params;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion, name: &str, regime: Regime, params: Params) {
    let mut workload = Workload::new(regime, params).unwrap();
    c.bench_function(name, |b| b.iter(|| workload.step().unwrap()));
}

fn control_step(c: &mut Criterion) {
    let runs = common::POLICY_RUNS.map(common::recorded).into();
    bench(c, "control_step_10ms_rolling", Regime::Rolling, Params::default());
    let reference = Params { tolerance: 1e-11, ..Params::default() };
    bench(c, "control_step_10ms_rolling_tolerance_1e-11", Regime::Rolling, reference);
    bench(c, "control_step_10ms_policy_replay", Regime::Replay(runs), Params::default());
    bench(c, "control_step_10ms_random_torque", Regime::Random, Params::default());
    // the terms a real robot's logs called for, switched on (docs/robot.md: the identified robot)
    let real =
        Params { rolling_resistance: 3.8e-5, rolling_damping: 2.3e-10, frame_torque_bias: 6.3e-4, ..Params::default() };
    bench(c, "control_step_10ms_rolling_resistance_bias", Regime::Rolling, real.clone());
    bench(c, "control_step_10ms_random_torque_resistance_bias", Regime::Random, real);
}

criterion_group!(benches, control_step);
criterion_main!(benches);
