//! Soak run: `cargo run --release --example soak [STEPS]` (default 10^7) random-policy control
//! steps of the rolling task over many seeds, plates and parameter draws, on all cores.
//!
//! Each episode draws a plate (the default butterfly, a random butterfly, circle or ellipse), a
//! torque limit up to 0.5 N m (five times the env's) and the env's domain randomization of the
//! parameters, then steps uniform random actions (held for a random 1-20 steps) until the ball
//! drops or 2,000 steps pass. Every step is checked: panics (caught), simulation errors,
//! non-finite states, the contact constraints (gap in contact, slip while rolling) and the
//! energy balance (energy gained above the motor's work `u * dtheta`). Prints a markdown table.

use butterfly_core::task::{Episode, Randomization, TaskConfig};
use butterfly_core::{ContactMode, Params, Plate};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;
use std::time::Instant;

#[derive(Default, Clone, Copy)]
struct Tally {
    episodes: u64,
    refused_draws: u64,
    steps: u64,
    panics: u64,
    errors: u64,
    non_finite: u64,
    contact_steps: u64,
    impacts: u64,
    frictionless_impacts: u64,
    worst_gap: f64,
    worst_slip: f64,
    worst_energy_gain: f64,
}

impl Tally {
    fn merge(self, o: Tally) -> Tally {
        Tally {
            episodes: self.episodes + o.episodes,
            refused_draws: self.refused_draws + o.refused_draws,
            steps: self.steps + o.steps,
            panics: self.panics + o.panics,
            errors: self.errors + o.errors,
            non_finite: self.non_finite + o.non_finite,
            contact_steps: self.contact_steps + o.contact_steps,
            impacts: self.impacts + o.impacts,
            frictionless_impacts: self.frictionless_impacts + o.frictionless_impacts,
            worst_gap: self.worst_gap.max(o.worst_gap),
            worst_slip: self.worst_slip.max(o.worst_slip),
            worst_energy_gain: self.worst_energy_gain.max(o.worst_energy_gain),
        }
    }
}

fn draw_plate(rng: &mut ChaCha8Rng) -> Plate {
    match rng.random_range(0..4) {
        0 => Ok(Plate::robot()),
        1 => Plate::butterfly(rng.random_range(0.10..0.12), rng.random_range(0.03..0.045)),
        2 => Plate::circle(rng.random_range(0.08..0.15)),
        _ => Plate::ellipse(rng.random_range(0.09..0.14), rng.random_range(0.09..0.14)),
    }
    .expect("plates drawn within valid ranges")
}

/// One episode of seed `seed`, at most `budget` steps.
fn episode(seed: u64, budget: u64) -> Tally {
    let mut t = Tally { episodes: 1, ..Tally::default() };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let config = TaskConfig {
        max_torque: rng.random_range(0.02..0.5),
        randomization: Some(Randomization::default()),
        ..TaskConfig::default()
    };
    let mut ep = loop {
        match Episode::new(Params::default(), Arc::new(draw_plate(&mut rng)), &config) {
            Ok(mut ep) => match ep.reset(&config, Some(seed), None) {
                Ok(()) => break ep,
                Err(_) => t.refused_draws += 1,
            },
            Err(_) => t.refused_draws += 1,
        }
    };
    let (mut action, mut hold) = (0.0, 0);
    for _ in 0..budget.min(2000) {
        if hold == 0 {
            (action, hold) = (rng.random_range(-1.0..1.0), rng.random_range(1..=20));
        }
        hold -= 1;
        let (energy, theta) = (ep.sim.energy(), ep.sim.state().0[0]);
        let step = catch_unwind(AssertUnwindSafe(|| ep.step(&config, action)));
        t.steps += 1;
        let Ok(step) = step else {
            t.panics += 1;
            break;
        };
        let (q, qd) = ep.sim.state();
        if !q.iter().chain(qd.iter()).all(|x| x.is_finite()) || !ep.sim.energy().is_finite() {
            t.non_finite += 1;
            break;
        }
        if step.failed {
            t.errors += 1;
            break;
        }
        t.impacts += u64::from(step.impacts);
        t.frictionless_impacts += u64::from(step.frictionless_impacts);
        let gain = ep.sim.energy() - energy - step.torque * (q[0] - theta);
        t.worst_energy_gain = t.worst_energy_gain.max(gain);
        match ep.sim.modes().contact {
            ContactMode::Flight => t.worst_gap = t.worst_gap.max(-ep.sim.gap()),
            ContactMode::Stick => {
                t.contact_steps += 1;
                t.worst_gap = t.worst_gap.max(ep.sim.gap().abs());
                t.worst_slip = t.worst_slip.max(ep.sim.slip_velocity().abs());
            }
            ContactMode::Slip(_) => {
                t.contact_steps += 1;
                t.worst_gap = t.worst_gap.max(ep.sim.gap().abs());
            }
        }
        if step.terminated {
            break;
        }
    }
    t
}

fn main() {
    let target: u64 = std::env::args().nth(1).map_or(10_000_000, |s| s.parse().expect("STEPS: an integer"));
    let start = Instant::now();
    let (mut total, mut next_seed) = (Tally::default(), 0u64);
    while total.steps < target {
        // a round of episodes in parallel; each is at most 2,000 steps
        let round = ((target - total.steps) / 200).clamp(1, 4096);
        let tally = (next_seed..next_seed + round)
            .into_par_iter()
            .map(|seed| episode(seed, 2000))
            .reduce(Tally::default, Tally::merge);
        total = total.merge(tally);
        next_seed += round;
    }
    let t = total;
    println!("| quantity | value |\n|---|---|");
    println!("| control steps (10 ms) | {} |", t.steps);
    println!("| episodes (seeds) | {} |", t.episodes);
    println!("| parameter draws refused (ball does not fit) | {} |", t.refused_draws);
    println!("| steps in contact | {} |", t.contact_steps);
    println!("| impacts / of them frictionless fallbacks | {} / {} |", t.impacts, t.frictionless_impacts);
    println!("| panics | {} |", t.panics);
    println!("| simulation errors | {} |", t.errors);
    println!("| non-finite states | {} |", t.non_finite);
    println!("| worst contact gap / penetration [m] | {:.1e} |", t.worst_gap);
    println!("| worst slip speed while rolling [m/s] | {:.1e} |", t.worst_slip);
    println!("| worst energy gain above the motor work [J] | {:.1e} |", t.worst_energy_gain);
    println!("| wall time [s] | {:.0} |", start.elapsed().as_secs_f64());
}
