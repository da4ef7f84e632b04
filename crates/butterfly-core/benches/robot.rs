//! What the robot distribution adds to training: a plate drawn as an episode's reset draws it
//! (the outline with a random deviation, its ball-fit check and its outer reach, which the
//! first flight near the plate needs), and one step of 16 rolling-task episodes under the
//! distribution's default ranges with seeded uniform random actions, resets included.

use butterfly_core::batch::{Batch, BatchOptions, BufferSet};
use butterfly_core::randomization::RobotRanges;
use butterfly_core::task::TaskConfig;
use butterfly_core::{Params, Plate};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

fn plate_draw(c: &mut Criterion) {
    let (ranges, base, plate) = (RobotRanges::default(), Params::default(), Arc::new(Plate::robot()));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    c.bench_function("robot_plate_draw_with_outer_reach", |b| {
        b.iter(|| ranges.draw(&mut rng, &base, &plate, 0.1).outline.outer_reach())
    });
}

fn batch_step(c: &mut Criterion) {
    const N: usize = 16;
    let task = TaskConfig { robot: Some(RobotRanges::default()), ..TaskConfig::default() };
    let options = BatchOptions { max_steps: Some(2000), threads: Some(1), ..BatchOptions::default() };
    let mut batch = Batch::new(N, Params::default(), Plate::robot(), task, options).unwrap();
    let dim = batch.obs_dim();
    let mut out = BufferSet::<f32>::new(N, dim);
    for i in 0..N {
        batch.reset(i, Some(i as u64), None, &mut out.obs[i * dim..(i + 1) * dim]).unwrap();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut actions = [0.0; N];
    c.bench_function("robot_batch_step_16_random_actions", |b| {
        b.iter(|| {
            actions.iter_mut().for_each(|a| *a = rng.random_range(-1.0..1.0));
            batch.step(&actions, out.view()).unwrap();
        })
    });
}

criterion_group!(benches, plate_draw, batch_step);
criterion_main!(benches);
