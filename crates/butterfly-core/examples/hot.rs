//! A fixed workload for instruction-count profiling: `valgrind --tool=callgrind` on 2000 control
//! steps of 10 ms of a regime of [`butterfly_core::workload`]: the ball rolling in the waist
//! (`hot rolling [tolerance]`), uniform random torques within 0.1 N m with a rolling restart
//! after a drop (`hot random [tolerance]`), or the recorded policy torques of
//! `tests/data/policy_seed*.csv` from their start states, one after the other
//! (`hot policy [tolerance]`). Prints the final state and modes.
#[path = "../tests/common/mod.rs"]
mod common;

use butterfly_core::workload::{Regime, Workload};
use butterfly_core::Params;

fn main() {
    let regime = match std::env::args().nth(1).as_deref() {
        Some("random") => Regime::Random,
        Some("policy") => Regime::Replay(common::POLICY_RUNS.map(common::recorded).into()),
        _ => Regime::Rolling,
    };
    let tolerance = std::env::args().nth(2).map_or(Params::default().tolerance, |a| a.parse().unwrap());
    let mut workload = Workload::new(regime, Params { tolerance, ..Params::default() }).unwrap();
    for _ in 0..2000 {
        workload.step().unwrap();
    }
    let sim = workload.simulator();
    println!("{:?} {:?}", sim.state(), sim.modes());
}
