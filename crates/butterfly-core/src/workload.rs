//! The control-step workloads that the benchmarks time (criterion's `benches/step.rs` and the
//! Python `butterfly_gym.bench`) and the profiling example `examples/hot.rs` runs: 10 ms
//! control steps of the robot's default simulator in three regimes that training produces.

use crate::dynamics::Coords;
use crate::error::Error;
use crate::geometry::Plate;
use crate::params::Params;
use crate::simulator::Simulator;
use crate::task::MAX_EPISODE_STEPS;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Length of one control step [s].
pub const CONTROL_PERIOD: f64 = 0.01;
/// Largest motor torque of the random regime [N m] (the env's default `max_torque`).
pub const RANDOM_TORQUE: f64 = 0.1;
/// Gap [m] beyond which the random regime counts the ball as dropped and restarts it.
pub const DROP_GAP: f64 = 0.02;

/// An open-loop run: a start state and one motor torque per control step.
#[derive(Clone, Debug)]
pub struct Recorded {
    /// Start coordinates `q`.
    pub q: Coords,
    /// Start rates `q'`.
    pub qd: Coords,
    /// Motor torques [N m], one per control step.
    pub torques: Vec<f64>,
}

/// What the motor does in a workload.
#[derive(Clone, Debug)]
pub enum Regime {
    /// No torque; the ball rolls in the waist from rest at `varphi = 0.3` rad, restarted every
    /// 200 steps (2 s) so that it keeps rolling there.
    Rolling,
    /// The recorded runs (of a trained policy), each from its start state, one after the other.
    Replay(Vec<Recorded>),
    /// Uniform random torques within `RANDOM_TORQUE` (seeded), with a rolling start near the
    /// waist after a drop (`DROP_GAP`) or `task::MAX_EPISODE_STEPS`, as the env resets.
    Random,
}

/// A simulator stepped through a [`Regime`].
#[derive(Clone, Debug)]
pub struct Workload {
    sim: Simulator,
    start: Simulator,
    regime: Regime,
    rng: ChaCha8Rng,
    run: usize,
    steps: usize,
}

impl Workload {
    /// The workload of `regime` on the robot's plate with `params`; refuses a replay without
    /// runs or with an empty or invalid run.
    pub fn new(regime: Regime, params: Params) -> Result<Self, Error> {
        let mut sim = Simulator::new(params, Plate::robot())?;
        if let Regime::Replay(runs) = &regime {
            if runs.is_empty() || runs.iter().any(|r| r.torques.is_empty()) {
                return Err(Error::parameter_msg("runs", "a replay needs at least one run of at least one torque"));
            }
            for run in runs {
                sim.set_state(run.q, run.qd)?;
                if let Some(torque) = run.torques.iter().find(|t| !t.is_finite()) {
                    return Err(Error::parameter("torques", *torque, "finite"));
                }
            }
        }
        let (q, qd) = sim.rest_state(0.3, 0.0);
        sim.set_state(q, qd)?;
        let start = sim.clone();
        Ok(Workload { sim, start, regime, rng: ChaCha8Rng::seed_from_u64(7), run: 0, steps: usize::MAX })
    }

    /// One control step, after the restart the regime calls for.
    pub fn step(&mut self) -> Result<(), Error> {
        let torque = match &self.regime {
            Regime::Rolling => {
                if self.steps >= 200 {
                    self.sim = self.start.clone();
                    self.steps = 0;
                }
                0.0
            }
            Regime::Replay(runs) => {
                if self.steps >= runs[self.run].torques.len() {
                    self.run = (self.run + 1) % runs.len();
                    self.sim.set_state(runs[self.run].q, runs[self.run].qd)?;
                    self.steps = 0;
                }
                runs[self.run].torques[self.steps]
            }
            Regime::Random => {
                if self.steps >= MAX_EPISODE_STEPS || self.sim.gap() > DROP_GAP {
                    let rng = &mut self.rng;
                    let (varphi, rate) = (rng.random_range(-0.05..0.05), rng.random_range(-2.0..2.0));
                    let (q, qd) = self.sim.rolling_state(varphi, 0.0, rate, 0.0);
                    self.sim.set_state(q, qd)?;
                    self.steps = 0;
                }
                self.rng.random_range(-RANDOM_TORQUE..RANDOM_TORQUE)
            }
        };
        self.steps += 1;
        self.sim.step(torque, CONTROL_PERIOD)
    }

    /// Wall time per control step [s] over `steps` steps.
    pub fn time_per_step(&mut self, steps: usize) -> Result<f64, Error> {
        let start = Instant::now();
        for _ in 0..steps {
            self.step()?;
        }
        Ok(start.elapsed().as_secs_f64() / steps.max(1) as f64)
    }

    /// The simulator in its current state.
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::ContactMode;

    #[test]
    fn each_regime_runs_as_it_says() {
        let mut rolling = Workload::new(Regime::Rolling, Params::default()).unwrap();
        for _ in 0..450 {
            rolling.step().unwrap();
        }
        assert_eq!(rolling.simulator().modes().contact, ContactMode::Stick);
        let restarted = Workload::new(Regime::Rolling, Params::default()).unwrap();
        let mut fresh = restarted.clone();
        for _ in 0..50 {
            fresh.step().unwrap();
        }
        assert_eq!(rolling.simulator().state(), fresh.simulator().state(), "restarted every 200 steps");

        let (q, qd) = rolling.simulator().rolling_state(0.1, 0.0, 1.0, 0.0);
        let run = Recorded { q, qd, torques: vec![0.05, -0.05] };
        let mut replay = Workload::new(Regime::Replay(vec![run.clone()]), Params::default()).unwrap();
        for _ in 0..3 {
            replay.step().unwrap();
        }
        let mut by_hand = Simulator::new(Params::default(), Plate::robot()).unwrap();
        by_hand.set_state(q, qd).unwrap();
        by_hand.step(0.05, CONTROL_PERIOD).unwrap();
        assert_eq!(replay.simulator().state(), by_hand.state(), "the run restarts after its last torque");

        let mut random = Workload::new(Regime::Random, Params::default()).unwrap();
        for _ in 0..3000 {
            random.step().unwrap();
            assert!(random.simulator().gap() < 1.0, "restarted after a drop");
        }
        assert!(Workload::new(Regime::Replay(vec![]), Params::default()).is_err());
        let nan = Recorded { torques: vec![f64::NAN], ..run.clone() };
        assert!(Workload::new(Regime::Replay(vec![nan]), Params::default()).is_err());
        let nowhere = Recorded { q: Coords::zeros(), ..run };
        assert!(Workload::new(Regime::Replay(vec![nowhere]), Params::default()).is_err(), "R_c = 0 is no state");
    }
}
