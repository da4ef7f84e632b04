//! The batch against single episodes: every output of every step, bit for bit, for batches
//! large enough to step in parallel (67 episodes, which no thread count divides), on 1, 2 and 3
//! threads, in both autoreset modes, under the robot distribution and a time limit.

use butterfly_core::batch::{Autoreset, Batch, BatchOptions, BufferSet, INFO_DIM};
use butterfly_core::randomization::RobotRanges;
use butterfly_core::task::TaskConfig;
use butterfly_core::{Params, Plate};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn batch(num_envs: usize, threads: usize, autoreset: Autoreset) -> Batch {
    let config = TaskConfig { robot: Some(RobotRanges::default()), ..TaskConfig::default() };
    let options = BatchOptions { max_steps: Some(40), autoreset, threads: Some(threads), ..BatchOptions::default() };
    Batch::new(num_envs, Params::default(), Plate::robot(), config, options).unwrap()
}

fn step(b: &mut Batch, actions: &[f64]) -> BufferSet<f64> {
    let mut out = BufferSet::new(b.len(), b.obs_dim());
    b.step(actions, out.view()).unwrap();
    out
}

/// Row `i` of a step's outputs, as a one-episode batch writes it.
fn row(o: &BufferSet<f64>, i: usize, dim: usize) -> BufferSet<f64> {
    let rows = |qd: &[f64], w: usize| qd[i * w..(i + 1) * w].to_vec();
    BufferSet {
        obs: rows(&o.obs, dim),
        final_obs: rows(&o.final_obs, dim),
        rewards: vec![o.rewards[i]],
        terminated: vec![o.terminated[i]],
        truncated: vec![o.truncated[i]],
        reset: vec![o.reset[i]],
        info: rows(&o.info, INFO_DIM),
    }
}

#[test]
fn parallel_batches_equal_single_episodes_bit_for_bit() {
    const N: usize = 67;
    const STEPS: usize = 120;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    // held random torques, so that balls roll, slip, fly and drop
    let actions: Vec<Vec<f64>> = (0..STEPS)
        .map(|t| (0..N).map(|i| ((t / 7 + i) as f64 * 0.77).sin() * rng.random_range(0.5..1.0)).collect())
        .collect();
    for autoreset in [Autoreset::SameStep, Autoreset::NextStep] {
        let mut singles: Vec<Batch> = (0..N).map(|_| batch(1, 1, autoreset)).collect();
        let mut scratch = vec![0.0; singles[0].obs_dim()];
        for (i, s) in singles.iter_mut().enumerate() {
            s.reset(0, Some(1000 + i as u64), None, &mut scratch).unwrap();
        }
        let reference: Vec<Vec<BufferSet<f64>>> =
            actions.iter().map(|a| singles.iter_mut().zip(a).map(|(s, &u)| step(s, &[u])).collect()).collect();
        let (mut ended, mut resets) = (0, 0);
        for threads in [1, 2, 3] {
            let mut b = batch(N, threads, autoreset);
            let dim = b.obs_dim();
            for i in 0..N {
                b.reset(i, Some(1000 + i as u64), None, &mut scratch).unwrap();
            }
            for (t, a) in actions.iter().enumerate() {
                let o = step(&mut b, a);
                for (i, want) in reference[t].iter().enumerate() {
                    assert_eq!(&row(&o, i, dim), want, "{autoreset:?}, {threads} threads, step {t}, episode {i}");
                }
                ended += o.terminated.iter().zip(&o.truncated).filter(|(a, b)| **a || **b).count();
                resets += o.reset.iter().filter(|r| **r).count();
            }
        }
        // the comparison covered drops, time limits and resets
        assert!(ended > 3 * N && resets > 3 * N, "{autoreset:?}: {ended} endings, {resets} resets");
    }
}

#[test]
fn bad_indices_and_buffers_are_errors_not_panics() {
    let mut b = batch(3, 2, Autoreset::SameStep);
    let dim = b.obs_dim();
    assert!(b.episode(2).is_ok());
    let named = |e: butterfly_core::Error, name: &str| assert!(e.to_string().starts_with(name), "{e}");
    named(b.episode(3).err().unwrap(), "index");
    named(b.info(3, &mut [0.0; INFO_DIM]).unwrap_err(), "index");
    named(b.info(0, &mut [0.0; 2]).unwrap_err(), "info");
    named(b.reset(3, None, None, &mut vec![0.0; dim]).unwrap_err(), "index");
    named(b.reset(0, None, None, &mut vec![0.0; dim - 1]).unwrap_err(), "obs");
    step(&mut b, &[0.0; 3]);
    // a step with `actions` actions and `info_rows` rows of info buffer, the rest right
    let mut refused = |actions: usize, info_rows: usize| {
        let mut out = BufferSet::<f64>::new(3, dim);
        out.info.truncate(info_rows * INFO_DIM);
        b.step(&vec![0.0; actions], out.view()).unwrap_err()
    };
    named(refused(2, 3), "actions");
    named(refused(3, 2), "info");
    // a refused step changes nothing: the next one continues from where the last good one left
    let mut twin = batch(3, 2, Autoreset::SameStep);
    step(&mut twin, &[0.0; 3]);
    assert_eq!(step(&mut b, &[0.3; 3]), step(&mut twin, &[0.3; 3]));
}

#[test]
fn disabled_autoreset_refuses_to_step_a_finished_episode_until_it_is_reset() {
    // a time limit of 40 steps ends every episode at step 40
    let mut b = batch(2, 1, Autoreset::Disabled);
    let mut scratch = vec![0.0; b.obs_dim()];
    for _ in 0..40 {
        step(&mut b, &[0.0, 0.0]);
    }
    let mut out = BufferSet::<f64>::new(2, b.obs_dim());
    let err = b.step(&[0.0, 0.0], out.view()).unwrap_err().to_string();
    assert!(err.contains("episode 0 has ended") && err.contains("reset it"), "{err}");
    b.reset(0, None, None, &mut scratch).unwrap();
    let err = b.step(&[0.0, 0.0], out.view()).unwrap_err().to_string();
    assert!(err.contains("episode 1 has ended"), "{err}");
    b.reset(1, None, None, &mut scratch).unwrap();
    assert!(b.step(&[0.0, 0.0], out.view()).is_ok());
}

#[test]
fn the_info_row_ends_with_the_state() {
    use butterfly_core::batch::INFO_STATE;
    let mut b = batch(1, 1, Autoreset::NextStep);
    let o = step(&mut b, &[0.4]);
    let (q, qd) = b.episode(0).unwrap().sim.state();
    assert_eq!(&o.info[INFO_STATE..INFO_STATE + 4], q.as_slice());
    assert_eq!(&o.info[INFO_STATE + 4..], qd.as_slice());
}
