//! A fixed workload for instruction-count profiling: `valgrind --tool=callgrind` on 2000 control
//! steps of 10 ms, of the ball rolling in the waist (`hot rolling [tolerance]`), under uniform
//! random torques within 0.1 N m with a rolling restart after a drop (`hot random [tolerance]`),
//! or replaying the recorded policy torques of `tests/data/policy_seed*.csv` from their start
//! states, one after the other (`hot policy [tolerance]`).
#[path = "../tests/common/mod.rs"]
mod common;

use butterfly_core::{Outline, Params, Simulator};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() {
    let regime = std::env::args().nth(1).unwrap_or_else(|| "rolling".into());
    let tolerance = std::env::args().nth(2).map_or(Params::default().tolerance, |a| a.parse().unwrap());
    let params = Params { tolerance, ..Params::default() };
    let mut sim = Simulator::new(params, Outline::robot()).unwrap();
    let (q, v) = sim.rest_state(0.3, 0.0);
    sim.set_state(q, v).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let runs: Vec<_> = common::POLICY_RUNS.map(common::recorded).into();
    let (mut run, mut step) = (0, usize::MAX);
    for _ in 0..2000 {
        let torque = match regime.as_str() {
            "random" => {
                if sim.gap() > 0.02 {
                    let (q, v) =
                        sim.rolling_state(rng.random_range(-0.05..0.05), 0.0, rng.random_range(-2.0..2.0), 0.0);
                    sim.set_state(q, v).unwrap();
                }
                rng.random_range(-0.1..0.1)
            }
            "policy" => {
                if step >= runs[run].2.len() {
                    run = (run + 1) % runs.len();
                    sim.set_state(runs[run].0, runs[run].1).unwrap();
                    step = 0;
                }
                step += 1;
                runs[run].2[step - 1]
            }
            _ => 0.0,
        };
        sim.step(torque, 0.01).unwrap();
    }
    println!("{:?} {:?}", sim.state(), sim.modes());
}
