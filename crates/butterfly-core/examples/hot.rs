//! A fixed workload for instruction-count profiling: `valgrind --tool=callgrind` on 2000 control
//! steps of 10 ms, of the ball rolling in the waist (`hot rolling [tolerance]`), under uniform
//! random torques within 0.1 N m with a rolling restart after a drop (`hot random [tolerance]`),
//! or replaying the recorded policy torques of `tests/data/policy_seed*.csv` from their start
//! states, one after the other (`hot policy [tolerance]`).
use butterfly_core::{Outline, Params, Simulator};
use nalgebra::Vector4;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Start state and torques of one recorded policy run.
fn recorded(name: &str) -> (Vector4<f64>, Vector4<f64>, Vec<f64>) {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("recorded policy run");
    let mut rows = text.lines().filter(|l| !l.starts_with('#'));
    let s: Vec<f64> = rows.next().expect("start row").split(',').map(|x| x.parse().expect("number")).collect();
    let torques = rows.map(|l| l.parse().expect("torque")).collect();
    (Vector4::new(s[0], s[1], s[2], s[3]), Vector4::new(s[4], s[5], s[6], s[7]), torques)
}

fn main() {
    let regime = std::env::args().nth(1).unwrap_or_else(|| "rolling".into());
    let tolerance = std::env::args().nth(2).map_or(Params::default().tolerance, |a| a.parse().unwrap());
    let params = Params { tolerance, ..Params::default() };
    let mut sim = Simulator::new(params, Outline::robot()).unwrap();
    let (q, v) = sim.rest_state(0.3, 0.0);
    sim.set_state(q, v).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let runs: Vec<_> = ["policy_seed9.csv", "policy_seed3.csv", "policy_seed17.csv"].map(recorded).into();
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
