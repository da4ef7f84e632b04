//! A commanded rolling speed: drawn per episode (and again every `period` seconds of it), tracked
//! by the reward as `target_speed` is, and shown to the policy at the end of its observation as
//! `command / COMMAND_SCALE` (signed: positive forward, varphi increasing).

use crate::error::Error;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The observation shows the command over this [rad/s].
pub const COMMAND_SCALE: f64 = 5.0;
/// Fastest speed a command may ask for [rad/s].
pub const MAX_COMMAND_SPEED: f64 = 50.0;

/// Which way the ball is to roll: the task's `direction` (default forward).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Direction {
    /// Towards increasing varphi.
    #[default]
    Forward,
    /// Towards decreasing varphi.
    Backward,
    /// Each command draws its own direction, forward or backward at even odds (needs commands).
    Both,
}

impl Direction {
    /// The names, as the keyword argument spells them.
    pub const NAMES: [&'static str; 3] = ["forward", "backward", "both"];

    /// The direction of a name of [`Self::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "forward" => Some(Direction::Forward),
            "backward" => Some(Direction::Backward),
            "both" => Some(Direction::Both),
            _ => None,
        }
    }

    /// The sign of progress in a fixed direction: -1 backward, +1 otherwise.
    pub fn sign(self) -> f64 {
        if self == Direction::Backward {
            -1.0
        } else {
            1.0
        }
    }
}

/// What commands an episode draws.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandSpec {
    /// Range of the commanded speed [rad/s], drawn uniformly (`[lo, hi]`, `0 < lo <= hi`).
    pub speeds: [f64; 2],
    /// Seconds between draws within an episode [s] (None: one command per episode).
    pub period: Option<f64>,
}

impl CommandSpec {
    /// Checks the ranges; the error names the setting.
    pub fn validate(&self) -> Result<(), Error> {
        let [lo, hi] = self.speeds;
        if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo <= hi && hi <= MAX_COMMAND_SPEED) {
            return Err(Error::parameter_msg(
                "command_speeds",
                &format!(
                    "({lo}, {hi}) is invalid: must be (low, high) rad/s with 0 < low <= high <= {MAX_COMMAND_SPEED}"
                ),
            ));
        }
        if let Some(p) = self.period {
            if !(p.is_finite() && p > 0.0) {
                return Err(Error::parameter("command_period", p, "> 0 s or None"));
            }
        }
        Ok(())
    }
}

/// The command of one episode, with a generator stream of its own (the episode's other draws
/// are the same with and without commands).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Command {
    rng: ChaCha8Rng,
    speed: f64,
    next_draw: f64,
}

impl Command {
    /// A command drawn from the episode's `seed` (stream 2).
    pub fn new(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(2);
        Command { rng, speed: 0.0, next_draw: f64::INFINITY }
    }

    /// The commanded speed [rad/s], signed by its direction.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Draws the episode's first command, in the task's `direction`.
    pub fn start(&mut self, spec: &CommandSpec, direction: Direction) {
        self.draw(spec, direction);
        self.next_draw = spec.period.unwrap_or(f64::INFINITY);
    }

    /// At episode time `time` [s]: a new command if one is due.
    pub fn advance(&mut self, spec: &CommandSpec, direction: Direction, time: f64) {
        // within a nanosecond: the control steps' sum of durations rounds
        while time >= self.next_draw - 1e-9 {
            self.draw(spec, direction);
            self.next_draw += spec.period.unwrap_or(f64::INFINITY);
        }
    }

    fn draw(&mut self, spec: &CommandSpec, direction: Direction) {
        let [lo, hi] = spec.speeds;
        let speed = if hi > lo { self.rng.random_range(lo..hi) } else { lo };
        let sign = if direction == Direction::Both {
            if self.rng.random_bool(0.5) {
                1.0
            } else {
                -1.0
            }
        } else {
            direction.sign()
        };
        self.speed = sign * speed;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_stay_in_range_switch_on_time_and_repeat_from_the_seed() {
        let spec = CommandSpec { speeds: [1.5, 6.0], period: Some(0.5) };
        let mut a = Command::new(7);
        a.start(&spec, Direction::Both);
        let mut seen = vec![a.speed()];
        for k in 1..=400 {
            a.advance(&spec, Direction::Both, 0.01 * k as f64);
            if a.speed() != *seen.last().unwrap() {
                seen.push(a.speed());
            }
        }
        // 4 s at one draw every 0.5 s: 9 commands (consecutive equal draws have probability 0)
        assert_eq!(seen.len(), 9, "{seen:?}");
        assert!(seen.iter().all(|v| (1.5..=6.0).contains(&v.abs())));
        assert!(seen.iter().any(|v| *v > 0.0) && seen.iter().any(|v| *v < 0.0));
        let mut b = Command::new(7);
        b.start(&spec, Direction::Both);
        assert_eq!(b.speed(), seen[0]);
        let one_way = CommandSpec { period: None, ..spec };
        let mut c = Command::new(3);
        c.start(&one_way, Direction::Backward);
        let first = c.speed();
        c.advance(&one_way, Direction::Backward, 100.0);
        assert!(first < 0.0 && c.speed() == first);
    }

    #[test]
    fn bad_specs_are_named() {
        let bad = CommandSpec { speeds: [2.0, 1.0], period: None };
        assert!(bad.validate().unwrap_err().to_string().contains("command_speeds"));
        let bad = CommandSpec { speeds: [1.0, 2.0], period: Some(0.0) };
        assert!(bad.validate().unwrap_err().to_string().contains("command_period"));
    }
}
