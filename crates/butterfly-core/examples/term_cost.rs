//! The cost of the real robot's model terms (rolling resistance, torque bias) per control step,
//! as the median over interleaved rounds of the time with the terms on over the time without,
//! in each regime of [`butterfly_core::workload`] (`cargo run --release --example term_cost`).

use butterfly_core::workload::{Regime, Workload};
use butterfly_core::Params;

fn main() {
    let on =
        Params { rolling_resistance: 3.8e-5, rolling_damping: 2.3e-10, frame_torque_bias: 6.3e-4, ..Params::default() };
    for (name, regime) in [("rolling", Regime::Rolling), ("random torque", Regime::Random)] {
        let mut off_run = Workload::new(regime.clone(), Params::default()).unwrap();
        let mut on_run = Workload::new(regime, on.clone()).unwrap();
        off_run.time_per_step(20_000).unwrap();
        on_run.time_per_step(20_000).unwrap();
        let mut ratios: Vec<f64> = (0..21)
            .map(|_| {
                let off = off_run.time_per_step(20_000).unwrap();
                on_run.time_per_step(20_000).unwrap() / off
            })
            .collect();
        ratios.sort_by(f64::total_cmp);
        println!("{name}: terms on / off, median {:.3} (quartiles {:.3}-{:.3})", ratios[10], ratios[5], ratios[15]);
    }
}
