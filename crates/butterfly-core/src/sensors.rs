//! What the real robot measures: an encoder on the frame, read every control step, and a camera
//! that sees the ball's centre at its own rate, late and noisy (docs/physics.md section 11).
//!
//! The camera's frames come at times `phase + k / camera_rate` (the phase drawn per episode);
//! frame `k` shows the ball as it was `camera_latency` earlier and is held until the next one.
//! The ball's position at a time between two control steps is the cubic Hermite interpolation
//! of the states (positions and rates) at the steps around it: its error is of fourth order in
//! the control period, under 1e-6 m at 0.01 s while rolling.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Length of the sensor observation.
pub const SENSORS_DIM: usize = 8;
/// Number of past actions in the sensor observation.
pub const ACTION_HISTORY: usize = 3;
/// Length scale of the camera's coordinates in the observation [m].
pub const CAMERA_SCALE: f64 = 0.1;
/// Time scale of the frame's age in the observation [s].
pub const AGE_SCALE: f64 = 0.01;
/// Bounds of the sensor observation's entries (sines, cosines, positions and actions stay
/// within 1; the age within 10).
pub const SENSORS_LIMITS: [f64; SENSORS_DIM] = [1.0, 1.0, 10.0, 10.0, 10.0, 1.0, 1.0, 1.0];

/// The sensors of one episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorSpec {
    /// Step of the frame's encoder [rad]; 0 reads the exact angle.
    pub encoder_resolution: f64,
    /// Camera frames per second [Hz].
    pub camera_rate: f64,
    /// Time from what a frame shows to when the controller has it [s].
    pub camera_latency: f64,
    /// Standard deviation of each camera coordinate [m].
    pub camera_noise: f64,
}

/// The frame state at one control step: time [s], (theta, R_c, varphi) and their rates.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct Sample {
    time: f64,
    q: [f64; 3],
    qd: [f64; 3],
}

/// The sensors' state within an episode: this episode's spec, the camera's phase, the recent
/// states the camera's late frames show, the held frame and the last actions.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Sensors {
    spec: SensorSpec,
    phase: f64,
    rng: ChaCha8Rng,
    history: VecDeque<Sample>,
    frame: Option<(i64, [f64; 2])>,
    actions: [f64; ACTION_HISTORY],
}

impl Sensors {
    /// Sensors with `spec` and a generator seeded with `seed` (a stream of its own, so that
    /// drawing frames leaves the task's other draws as they are).
    pub fn new(spec: SensorSpec, seed: u64) -> Self {
        Sensors {
            spec,
            phase: 0.0,
            rng: Self::generator(seed),
            history: VecDeque::new(),
            frame: None,
            actions: [0.0; ACTION_HISTORY],
        }
    }

    fn generator(seed: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        rng
    }

    /// The sensors' generator, for the episode's draws of their spec.
    pub fn rng(&mut self) -> &mut ChaCha8Rng {
        &mut self.rng
    }

    /// This episode's sensors.
    pub fn spec(&self) -> SensorSpec {
        self.spec
    }

    /// Starts an episode at time `time` [s] in state `(q, qd)` (the first three coordinates are
    /// used) with sensors `spec`: draws the camera's phase; the ball is taken to have been at its
    /// start before.
    pub fn reset(&mut self, spec: SensorSpec, time: f64, q: &[f64], qd: &[f64]) {
        self.spec = spec;
        self.phase = self.rng.random_range(0.0..1.0) / spec.camera_rate;
        self.history.clear();
        self.record(time, q, qd);
        self.frame = None;
        self.actions = [0.0; ACTION_HISTORY];
    }

    /// Records the state at a control step and the action `action` (clipped) that led to it.
    pub fn step(&mut self, time: f64, q: &[f64], qd: &[f64], action: f64) {
        self.actions.rotate_right(1);
        self.actions[0] = action;
        self.record(time, q, qd);
    }

    fn record(&mut self, time: f64, q: &[f64], qd: &[f64]) {
        self.history.push_back(Sample { time, q: [q[0], q[1], q[2]], qd: [qd[0], qd[1], qd[2]] });
        let oldest = time - self.spec.camera_latency - 1.0 / self.spec.camera_rate;
        while self.history.len() > 2 && self.history[1].time <= oldest {
            self.history.pop_front();
        }
    }

    /// The ball's centre in the inertial frame (x right, y up) [m] at time `time` [s].
    fn ball_at(&self, time: f64) -> [f64; 2] {
        let q = match self.history.iter().position(|s| s.time >= time) {
            Some(0) => self.history[0].q,
            None => self.history[self.history.len() - 1].q,
            Some(i) => hermite(&self.history[i - 1], &self.history[i], time),
        };
        let angle = q[2] - q[0];
        [q[1] * angle.sin(), q[1] * angle.cos()]
    }

    /// Writes the sensor observation at time `time` [s] with the frame angle `theta` [rad] (see
    /// the env's docstring): the encoder's angle as sine and cosine, the held camera frame's
    /// ball position over [`CAMERA_SCALE`], its age over [`AGE_SCALE`] and the last actions,
    /// newest first. Observing twice at one time gives the same values.
    pub fn observe(&mut self, time: f64, theta: f64) -> [f64; SENSORS_DIM] {
        let s = self.spec;
        let k = ((time - self.phase) * s.camera_rate).floor() as i64;
        let arrived = self.phase + k as f64 / s.camera_rate;
        let [x, y] = match self.frame {
            Some((index, xy)) if index == k => xy,
            _ => {
                let [x, y] = self.ball_at(arrived - s.camera_latency);
                let mut noise = || {
                    if s.camera_noise > 0.0 {
                        s.camera_noise * self.rng.sample::<f64, _>(StandardNormal)
                    } else {
                        0.0
                    }
                };
                let xy = [x + noise(), y + noise()];
                self.frame = Some((k, xy));
                xy
            }
        };
        let encoder = if s.encoder_resolution > 0.0 {
            (theta / s.encoder_resolution).round() * s.encoder_resolution
        } else {
            theta
        };
        let [a0, a1, a2] = self.actions;
        let out = [
            encoder.sin(),
            encoder.cos(),
            x / CAMERA_SCALE,
            y / CAMERA_SCALE,
            (time - arrived) / AGE_SCALE,
            a0,
            a1,
            a2,
        ];
        std::array::from_fn(|i| out[i].clamp(-SENSORS_LIMITS[i], SENSORS_LIMITS[i]))
    }
}

/// Positions at `time` between samples `a` and `b`, by cubic Hermite interpolation.
fn hermite(a: &Sample, b: &Sample, time: f64) -> [f64; 3] {
    let h = b.time - a.time;
    if h <= 0.0 {
        return b.q;
    }
    let t = (time - a.time) / h;
    let (t2, t3) = (t * t, t * t * t);
    let (h00, h10, h01, h11) = (2.0 * t3 - 3.0 * t2 + 1.0, t3 - 2.0 * t2 + t, -2.0 * t3 + 3.0 * t2, t3 - t2);
    std::array::from_fn(|i| h00 * a.q[i] + h10 * h * a.qd[i] + h01 * b.q[i] + h11 * h * b.qd[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> SensorSpec {
        SensorSpec { encoder_resolution: 0.001, camera_rate: 150.0, camera_latency: 0.025, camera_noise: 0.0 }
    }

    /// A ball at R_c = 0.1 m whose inertial angle is `w t^2` (a cubic Hermite reproduces a
    /// quadratic exactly), sampled at 0.01 s steps: every frame shows the angle at its arrival
    /// less the latency, and its age is the time since the frame's arrival.
    #[test]
    fn frames_show_the_ball_latency_earlier() {
        let w = 3.0;
        let mut sensors = Sensors::new(spec(), 7);
        sensors.reset(spec(), 0.0, &[0.0, 0.1, 0.0], &[0.0, 0.0, 0.0]);
        let period = 1.0 / 150.0;
        for k in 1..200 {
            let t = k as f64 * 0.01;
            sensors.step(t, &[0.0, 0.1, w * t * t], &[0.0, 0.0, 2.0 * w * t], 0.5);
            let obs = sensors.observe(t, 0.0);
            let age = obs[4] * AGE_SCALE;
            assert!((0.0..period + 1e-12).contains(&age), "age {age}");
            let shown = (t - age - 0.025).max(0.0);
            let angle = (obs[2]).atan2(obs[3]);
            let expected = w * shown * shown;
            let wrapped =
                (angle - expected + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
            if t > 0.05 {
                assert!(wrapped.abs() < 1e-9, "t {t}: angle {angle}, expected {expected}");
            }
            assert_eq!(obs[5], 0.5);
        }
    }

    #[test]
    fn encoder_is_quantized_and_frames_are_held() {
        let mut sensors = Sensors::new(spec(), 1);
        sensors.reset(spec(), 0.0, &[0.0, 0.1, 0.3], &[0.0; 3]);
        let a = sensors.observe(0.0, 0.12345);
        assert!((a[0].atan2(a[1]) - 0.123).abs() < 1e-12);
        let b = sensors.observe(0.0, 0.12345);
        assert_eq!(a, b);
    }

    #[test]
    fn noise_has_the_spec_standard_deviation() {
        let noisy = SensorSpec { camera_noise: 1e-3, ..spec() };
        let mut sensors = Sensors::new(noisy, 3);
        sensors.reset(noisy, 0.0, &[0.0, 0.1, 0.0], &[0.0; 3]);
        let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
        for k in 1..20000 {
            let t = k as f64 * 0.01;
            sensors.step(t, &[0.0, 0.1, 0.0], &[0.0; 3], 0.0);
            let x = sensors.observe(t, 0.0)[2] * CAMERA_SCALE;
            sum += x;
            sum2 += x * x;
            n += 1.0;
        }
        let sd = (sum2 / n - (sum / n).powi(2)).sqrt();
        assert!((sd - 1e-3).abs() < 3e-5, "sd {sd}");
    }
}
