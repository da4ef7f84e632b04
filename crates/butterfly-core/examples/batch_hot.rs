//! A fixed batch workload for profiling: `batch_hot N STEPS THREADS [ACTIONS]` steps N
//! rolling-task episodes (default task) under seeded actions, `uniform` in [-1, 1] (the default)
//! or `gaussian`: a standard normal clipped to [-1, 1], what an untrained PPO policy (action std
//! 1) samples, which throws the ball more often. Prints the time per env step.
use butterfly_core::batch::{Batch, BatchOptions, BufferSet};
use butterfly_core::task::TaskConfig;
use butterfly_core::{Params, Plate};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use std::time::Instant;

fn main() {
    let arg = |i: usize, d: usize| std::env::args().nth(i).map_or(d, |a| a.parse().unwrap());
    let (n, steps, threads) = (arg(1, 256), arg(2, 200), arg(3, 1));
    let gaussian = match std::env::args().nth(4).as_deref() {
        None | Some("uniform") => false,
        Some("gaussian") => true,
        Some(other) => panic!("actions {other:?}: uniform or gaussian"),
    };
    let options = BatchOptions { max_steps: Some(2000), threads: Some(threads), ..BatchOptions::default() };
    let outline = Plate::robot();
    let mut batch = Batch::new(n, Params::default(), outline, TaskConfig::default(), options).unwrap();
    let dim = batch.obs_dim();
    let mut out = BufferSet::<f32>::new(n, dim);
    for i in 0..n {
        batch.reset(i, Some(i as u64), None, &mut out.obs[i * dim..(i + 1) * dim]).unwrap();
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut actions = vec![0.0; n];
    let start = Instant::now();
    let mut ended = 0;
    for _ in 0..steps {
        for a in actions.iter_mut() {
            *a = if gaussian {
                rng.sample::<f64, _>(StandardNormal).clamp(-1.0, 1.0)
            } else {
                rng.random_range(-1.0..1.0)
            };
        }
        batch.step(&actions, out.view()).unwrap();
        ended += out.terminated.iter().filter(|&&t| t).count();
    }
    let per = start.elapsed().as_secs_f64() / (n * steps) as f64;
    println!("{n} envs x {steps} steps, {threads} threads: {:.2} us per env step, {ended} terminations", per * 1e6);
}
