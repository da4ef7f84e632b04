//! A fixed workload for instruction-count profiling: `valgrind --tool=callgrind` on 2000 control
//! steps of 10 ms of the ball rolling in the waist (tolerance from the first argument).
use butterfly_core::{Outline, Params, Simulator};
fn main() {
    let tolerance = std::env::args().nth(1).map_or(Params::default().tolerance, |a| a.parse().unwrap());
    let params = Params { tolerance, ..Params::default() };
    let mut sim = Simulator::new(params, Outline::butterfly(0.1095, 0.0405).unwrap()).unwrap();
    let (q, v) = sim.rest_state(0.3, 0.0);
    sim.set_state(q, v).unwrap();
    for _ in 0..2000 {
        sim.step(0.0, 0.01).unwrap();
    }
    println!("{:?} {:?}", sim.state(), sim.modes());
}
