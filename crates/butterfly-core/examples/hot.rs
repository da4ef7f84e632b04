use butterfly_core::{Outline, Params, Simulator};
fn main() {
    let mut sim = Simulator::new(Params::default(), Outline::butterfly(0.1095, 0.0405).unwrap()).unwrap();
    let (q, v) = sim.rest_state(0.3, 0.0);
    sim.set_state(q, v).unwrap();
    for _ in 0..2000 {
        sim.step(0.0, 0.01).unwrap();
    }
    println!("{:?} {:?}", sim.state(), sim.modes());
}
