//! The rolling task of `ButterflyRoll-v0`: reset distribution, observation, reward and episode
//! end, with domain randomization, observation noise and latency. One episode is one
//! simulator plus a seeded ChaCha generator, so a run depends only on its seeds.

pub use crate::command::Direction;
use crate::command::{Command, CommandSpec, COMMAND_SCALE};
use crate::dynamics::Coords;
use crate::error::Error;
use crate::geometry::Plate;
use crate::hybrid::{ContactMode, EventKind};
use crate::params::Params;
pub use crate::randomization::Randomization;
use crate::randomization::RobotRanges;
use crate::sensors::{SensorSpec, Sensors, SENSORS_DIM};
use crate::simulator::Simulator;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::f64::consts::PI;
use std::sync::Arc;

/// The task's time limit [control steps]: 2000, 20 s at the default 0.01 s control period.
pub const MAX_EPISODE_STEPS: usize = 2000;
/// Length of the encoded observation.
pub const ENCODED_DIM: usize = 13;
/// Length of the raw observation `(q, q')`.
pub const RAW_DIM: usize = 8;
/// Encoded observations are clipped to `[-ENCODED_BOUND, ENCODED_BOUND]` (sin and cos stay in [-1, 1]).
pub const ENCODED_BOUND: f64 = 10.0;
/// Raw observations are clipped to `[-RAW_BOUND, RAW_BOUND]`.
pub const RAW_BOUND: f64 = 1e6;
/// The largest magnitude of each encoded entry: 1 for the sines and cosines, [`ENCODED_BOUND`]
/// for the scaled lengths and rates (the bounds of the observation space).
pub const ENCODED_LIMITS: [f64; ENCODED_DIM] = {
    const B: f64 = ENCODED_BOUND;
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, B, 1.0, 1.0, B, B, B, B]
};

/// The encoded observation's `R_c` entry is `(R_c - ENCODED_RC[0]) / ENCODED_RC[1]` [m, m].
pub const ENCODED_RC: [f64; 2] = [0.1, 0.05];
/// The encoded observation's rates are `(theta', R_c', varphi', psi')` over these
/// [rad/s, m/s, rad/s, rad/s].
pub const ENCODED_RATES: [f64; 4] = [5.0, 0.5, 5.0, 50.0];

/// What an episode's observation is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Observation {
    /// The encoded state, float32 ([`ENCODED_DIM`] values).
    Encoded,
    /// The raw state `(q, q')`, float64 ([`RAW_DIM`] values).
    Raw,
    /// What the real robot measures ([`crate::sensors`], [`SENSORS_DIM`] values).
    Sensors,
}

impl Observation {
    /// The names the bindings take, in the order of the variants.
    pub const NAMES: [&'static str; 3] = ["encoded", "raw", "sensors"];

    /// The kind named `name` (one of [`Observation::NAMES`]).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "encoded" => Some(Observation::Encoded),
            "raw" => Some(Observation::Raw),
            "sensors" => Some(Observation::Sensors),
            _ => None,
        }
    }

    /// Length of the observation.
    pub fn dim(self) -> usize {
        match self {
            Observation::Encoded => ENCODED_DIM,
            Observation::Raw => RAW_DIM,
            Observation::Sensors => SENSORS_DIM,
        }
    }
}

/// A real-valued setting of [`TaskConfig`]: its name (the field's and the keyword argument's)
/// and valid range.
#[derive(Clone, Copy, Debug)]
pub struct NumberSetting {
    /// Name of the field.
    pub name: &'static str,
    /// The valid range, as error messages state it.
    pub range: &'static str,
    valid: fn(f64) -> bool,
}

/// Lists the real-valued settings once: [`TASK_NUMBERS`] and the by-name accessors follow.
macro_rules! task_numbers {
    ($($name:ident: $range:literal, |$v:ident| $valid:expr;)*) => {
        /// Every real-valued setting of [`TaskConfig`], with its range: the one list that
        /// bindings parse and export and [`TaskConfig::validate`] checks.
        pub const TASK_NUMBERS: &[NumberSetting] =
            &[$(NumberSetting { name: stringify!($name), range: $range, valid: |$v| $valid }),*];

        impl TaskConfig {
            /// The real-valued setting `name` (one of [`TASK_NUMBERS`]), None for any other name.
            pub fn number(&self, name: &str) -> Option<f64> {
                match name {
                    $(stringify!($name) => Some(self.$name),)*
                    _ => None,
                }
            }

            /// The real-valued setting `name` to change (one of [`TASK_NUMBERS`]).
            pub fn number_mut(&mut self, name: &str) -> Option<&mut f64> {
                match name {
                    $(stringify!($name) => Some(&mut self.$name),)*
                    _ => None,
                }
            }
        }
    };
}

task_numbers! {
    control_period: "in [1e-6, 1] s", |v| (1e-6..=1.0).contains(&v);
    max_torque: "in (0, 5] N m", |v| v > 0.0 && v <= 5.0;
    progress_weight: ">= 0", |v| v >= 0.0;
    torque_cost: ">= 0", |v| v >= 0.0;
    drop_penalty: ">= 0", |v| v >= 0.0;
    flight_cost: ">= 0", |v| v >= 0.0;
    slip_cost: ">= 0", |v| v >= 0.0;
    drop_distance: "> 0 m", |v| v > 0.0;
    reset_angle: "in [0, 0.5] rad", |v| (0.0..=0.5).contains(&v);
    reset_rate: "in [0, 5] rad/s", |v| (0.0..=5.0).contains(&v);
    observation_noise: ">= 0", |v| v >= 0.0;
    encoder_resolution: "in [0, 0.1] rad", |v| (0.0..=0.1).contains(&v);
    camera_rate: "in [1, 10000] Hz", |v| (1.0..=1e4).contains(&v);
    camera_latency: "in [0, 0.2] s", |v| (0.0..=0.2).contains(&v);
    camera_noise: "in [0, 0.01] m", |v| (0.0..=0.01).contains(&v);
}

/// Standard deviations of observation noise at `observation_noise = 1`, per raw component:
/// theta [rad], R_c [m], varphi [rad], psi [rad], and their rates [rad/s, m/s, rad/s, rad/s].
pub const NOISE_SCALE: [f64; RAW_DIM] = [1e-3, 1e-4, 1e-3, 1e-2, 1e-2, 1e-3, 1e-2, 1e-1];

/// Settings of the rolling task (defaults in `Default`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskConfig {
    /// Control period [s] (default 0.01).
    pub control_period: f64,
    /// Torque at action 1 [N m] (default 0.1).
    pub max_torque: f64,
    /// Which way to roll (default forward); `Both`, with `command`, draws each command's.
    pub direction: Direction,
    /// Reward per radian of progress in varphi (default 10).
    pub progress_weight: f64,
    /// Cost per step of a full-scale action, times `a^2` (default 0.01).
    pub torque_cost: f64,
    /// Penalty when the ball is dropped (default 10).
    pub drop_penalty: f64,
    /// Cost of a step that ends with the ball in flight (default 0).
    pub flight_cost: f64,
    /// Cost of a step that ends with the ball slipping (default 0).
    pub slip_cost: f64,
    /// Rolling speed to track [rad/s] instead of maximal progress (default none).
    pub target_speed: Option<f64>,
    /// A commanded speed drawn per episode (and every `period`), tracked instead of
    /// `target_speed`, its tracking reward scaled by `COMMAND_SCALE / |command|`, and appended to
    /// the observation (default none).
    pub command: Option<CommandSpec>,
    /// The ball is dropped once its gap exceeds this [m] (default 0.02, about twice R).
    pub drop_distance: f64,
    /// Half-width of the uniform reset perturbation of varphi and theta [rad] (default 0.05).
    pub reset_angle: f64,
    /// Half-width of the uniform reset perturbation of varphi' and theta' [rad/s] (default 0.05).
    pub reset_rate: f64,
    /// Domain randomization per episode by factor ranges (default off).
    pub randomization: Option<Randomization>,
    /// The robot distribution per episode (default off; excludes `randomization`): parameters,
    /// plate, observation noise and latency drawn from these ranges.
    pub robot: Option<RobotRanges>,
    /// Scale of Gaussian observation noise, times [`NOISE_SCALE`] (default 0).
    pub observation_noise: f64,
    /// The observation shows the state of this many control steps ago (default 0).
    pub latency: usize,
    /// Step of the frame's encoder [rad] (default 0.001, the real robot's).
    pub encoder_resolution: f64,
    /// Camera frames per second [Hz] (default 156.25, the real robot's).
    pub camera_rate: f64,
    /// Age of what a camera frame shows when the controller has it [s] (default 0.027, the real
    /// robot's as identified, docs/robot.md).
    pub camera_latency: f64,
    /// Standard deviation of each camera coordinate [m] (default 1.3e-5, the real robot's).
    pub camera_noise: f64,
}

impl Default for TaskConfig {
    fn default() -> Self {
        TaskConfig {
            control_period: 0.01,
            max_torque: 0.1,
            direction: Direction::Forward,
            progress_weight: 10.0,
            torque_cost: 0.01,
            drop_penalty: 10.0,
            flight_cost: 0.0,
            slip_cost: 0.0,
            target_speed: None,
            command: None,
            drop_distance: 0.02,
            reset_angle: 0.05,
            reset_rate: 0.05,
            randomization: None,
            robot: None,
            observation_noise: 0.0,
            latency: 0,
            encoder_resolution: 0.001,
            camera_rate: 156.25,
            camera_latency: 0.027,
            camera_noise: 1.3e-5,
        }
    }
}

impl TaskConfig {
    /// Length of the observation of kind `kind`: its own, and the command where there is one.
    pub fn obs_dim(&self, kind: Observation) -> usize {
        kind.dim() + usize::from(self.command.is_some())
    }

    /// The sensors as configured (before the robot distribution's draw).
    pub fn sensor_spec(&self) -> SensorSpec {
        SensorSpec {
            encoder_resolution: self.encoder_resolution,
            camera_rate: self.camera_rate,
            camera_latency: self.camera_latency,
            camera_noise: self.camera_noise,
        }
    }

    /// Checks every field; the error names the field and its valid range.
    pub fn validate(&self) -> Result<(), Error> {
        for setting in TASK_NUMBERS {
            let value = self.number(setting.name).unwrap_or(f64::NAN);
            if !(value.is_finite() && (setting.valid)(value)) {
                return Err(Error::parameter(setting.name, value, setting.range));
            }
        }
        if self.direction == Direction::Both && self.command.is_none() {
            return Err(Error::parameter_msg(
                "direction",
                "'both' needs command_speeds: the directions are drawn with the commands",
            ));
        }
        if let Some(v) = self.target_speed {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::parameter("target_speed", v, "> 0 rad/s"));
            }
        }
        if let Some(c) = &self.command {
            c.validate()?;
            if self.target_speed.is_some() {
                return Err(Error::parameter_msg(
                    "target_speed",
                    "is either fixed or commanded (command_speeds), not both",
                ));
            }
        }
        if self.latency > 100 {
            return Err(Error::parameter("latency", self.latency as f64, "an integer in [0, 100] steps"));
        }
        if let Some(r) = &self.robot {
            if self.randomization.is_some() {
                return Err(Error::parameter_msg(
                    "domain_randomization",
                    "is either the factor ranges or the robot distribution, not both",
                ));
            }
            r.validate(self.max_torque)?;
        }
        if let Some(r) = &self.randomization {
            let ranges = [
                ("ball_mass", r.ball_mass, 0.0),
                ("frame_inertia", r.frame_inertia, 0.0),
                ("friction", r.friction, 0.0),
                ("restitution", r.restitution, -1.0),
                ("frame_friction", r.frame_friction, 0.0),
                ("max_torque", r.max_torque, 0.0),
            ];
            if self.max_torque * r.max_torque[1] > crate::simulator::MAX_TORQUE {
                return Err(Error::parameter_msg(
                    "domain_randomization.max_torque",
                    &format!("max_torque times its high factor must be <= {} N m", crate::simulator::MAX_TORQUE),
                ));
            }
            for (name, [lo, hi], floor) in ranges {
                if !(lo.is_finite() && hi.is_finite() && lo <= hi && lo > floor - if floor < 0.0 { 1e-12 } else { 0.0 })
                {
                    return Err(Error::parameter_msg(
                        &format!("domain_randomization.{name}"),
                        &format!("range [{lo}, {hi}] is invalid: must be finite with low <= high and low > {floor}"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// What one control step did, beyond the observation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepInfo {
    /// Reward of the step.
    pub reward: f64,
    /// The ball was dropped (or the simulation failed) in this step.
    pub terminated: bool,
    /// The simulation refused to go on (counts as termination).
    pub failed: bool,
    /// Motor torque applied [N m].
    pub torque: f64,
    /// Impacts in this step.
    pub impacts: u32,
    /// Slip starts in this step.
    pub slip_starts: u32,
    /// Lift-offs in this step.
    pub lift_offs: u32,
    /// Impacts in this step whose impulse fell back to the frictionless one.
    pub frictionless_impacts: u32,
}

/// One episode of the rolling task.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Episode {
    base: Params,
    outline: Arc<Plate>,
    /// The simulator of this episode.
    pub sim: Simulator,
    rng: ChaCha8Rng,
    max_torque: f64,
    observation_noise: f64,
    latency: usize,
    start_varphi: f64,
    history: VecDeque<[f64; RAW_DIM]>,
    sensors: Sensors,
    command: Command,
}

impl Episode {
    /// An episode with base parameters `base` on `outline`, reset with seed 0.
    pub fn new(base: Params, outline: Arc<Plate>, config: &TaskConfig) -> Result<Self, Error> {
        config.validate()?;
        let sim = Simulator::with_outline(base.clone(), outline.clone())?;
        let mut episode = Episode {
            base,
            outline,
            sim,
            rng: ChaCha8Rng::seed_from_u64(0),
            max_torque: config.max_torque,
            observation_noise: config.observation_noise,
            latency: config.latency,
            start_varphi: 0.0,
            history: VecDeque::new(),
            sensors: Sensors::new(config.sensor_spec(), 0),
            command: Command::new(0),
        };
        episode.reset(config, Some(0), None)?;
        Ok(episode)
    }

    /// Starts an episode: reseeds the generator if `seed` is given (else continues it), draws
    /// the parameters (domain randomization) and the start state, or uses `state`.
    pub fn reset(
        &mut self,
        config: &TaskConfig,
        seed: Option<u64>,
        state: Option<(Coords, Coords)>,
    ) -> Result<(), Error> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
            self.sensors = Sensors::new(config.sensor_spec(), seed);
            self.command = Command::new(seed);
        }
        let mut sensors = config.sensor_spec();
        if let Some(r) = &config.robot {
            sensors = r.draw_sensors(self.sensors.rng(), sensors);
        }
        self.max_torque = config.max_torque;
        self.observation_noise = config.observation_noise;
        self.latency = config.latency;
        if let Some(r) = &config.robot {
            let d = r.draw(&mut self.rng, &self.base, &self.outline, config.max_torque);
            (self.max_torque, self.observation_noise, self.latency) = (d.max_torque, d.observation_noise, d.latency);
            self.sim = Simulator::with_outline(d.params, d.outline)?;
        } else if let Some(r) = &config.randomization {
            let mut p = self.base.clone();
            let mut draw = |[lo, hi]: [f64; 2]| if hi > lo { self.rng.random_range(lo..hi) } else { lo };
            let mass = draw(r.ball_mass);
            p.ball_mass *= mass;
            p.ball_inertia *= mass;
            p.frame_inertia *= draw(r.frame_inertia);
            let friction = draw(r.friction);
            p.friction_static *= friction;
            p.friction_kinetic *= friction;
            p.restitution = (p.restitution + draw(r.restitution)).clamp(0.0, 1.0);
            let bearing = draw(r.frame_friction);
            p.frame_viscous *= bearing;
            p.frame_coulomb *= bearing;
            self.max_torque = config.max_torque * draw(r.max_torque);
            self.sim = Simulator::with_outline(p, self.outline.clone())?;
        } else if self.sim.model().params != self.base || !Arc::ptr_eq(&self.sim.model().outline, &self.outline) {
            self.sim = Simulator::with_outline(self.base.clone(), self.outline.clone())?;
        }
        let (q, qd) = match state {
            Some(s) => s,
            None => {
                let (a, r) = (config.reset_angle, config.reset_rate);
                let mut uniform = |w: f64| if w > 0.0 { self.rng.random_range(-w..w) } else { 0.0 };
                let (varphi, theta, dvarphi, dtheta) = (uniform(a), uniform(a), uniform(r), uniform(r));
                self.sim.rolling_state(varphi, theta, dvarphi, dtheta)
            }
        };
        self.sim.reset_time();
        self.sim.set_state(q, qd)?;
        let (q, qd) = self.sim.state();
        self.start_varphi = q[2];
        self.sensors.reset(sensors, self.sim.time(), q.as_slice(), qd.as_slice());
        if let Some(c) = &config.command {
            self.command.start(c, config.direction);
        }
        self.history.clear();
        let raw = raw(q, qd);
        for _ in 0..=self.latency {
            self.history.push_back(raw);
        }
        Ok(())
    }

    /// Laps of progress in the task's direction (the command's, where there is one) since the
    /// episode started.
    pub fn laps(&self, config: &TaskConfig) -> f64 {
        self.direction(config) * (self.sim.state().0[2] - self.start_varphi) / (2.0 * PI)
    }

    /// The direction rolled in now: the command's, or the task's.
    fn direction(&self, config: &TaskConfig) -> f64 {
        if config.command.is_some() {
            self.command.speed().signum()
        } else {
            config.direction.sign()
        }
    }

    /// The speed the reward tracks now [rad/s], in the direction rolled in: the command's, or
    /// the task's `target_speed` (None: maximal progress).
    fn target_speed(&self, config: &TaskConfig) -> Option<f64> {
        if config.command.is_some() {
            Some(self.command.speed().abs())
        } else {
            config.target_speed
        }
    }

    /// The speed the reward tracks now, signed by its direction [rad/s] (0: maximal progress).
    pub fn commanded_speed(&self, config: &TaskConfig) -> f64 {
        self.direction(config) * self.target_speed(config).unwrap_or(0.0)
    }

    /// Torque limit of this episode [N m] (randomized with domain randomization).
    pub fn max_torque(&self) -> f64 {
        self.max_torque
    }

    /// Sensing delay of this episode [control steps] (drawn by the robot distribution).
    pub fn latency(&self) -> usize {
        self.latency
    }

    /// Observation noise scale of this episode (drawn by the robot distribution).
    pub fn observation_noise(&self) -> f64 {
        self.observation_noise
    }

    /// One control step under action `action` (clipped to [-1, 1]; NaN counts as 0).
    pub fn step(&mut self, config: &TaskConfig, action: f64) -> StepInfo {
        let a = if action.is_nan() { 0.0 } else { action.clamp(-1.0, 1.0) };
        let torque = a * self.max_torque;
        let before = self.sim.state().0[2];
        let counts = |s: &Simulator| {
            [EventKind::Impact, EventKind::SlipStart, EventKind::LiftOff, EventKind::FrictionlessImpact]
                .map(|k| s.count(k))
        };
        let c0 = counts(&self.sim);
        let failed = self.sim.step(torque, config.control_period).is_err();
        let c1 = counts(&self.sim);
        let progress = self.direction(config) * (self.sim.state().0[2] - before);
        let dropped =
            failed || (self.sim.modes().contact == ContactMode::Flight && self.sim.gap() > config.drop_distance);
        let mut reward = match self.target_speed(config) {
            None => config.progress_weight * progress,
            Some(v) => {
                let target = v * config.control_period;
                let tracking = config.progress_weight * (target - (progress - target).abs());
                // a command's tracking earns per step what tracking COMMAND_SCALE would: slow
                // paces as much as fast ones
                if config.command.is_some() {
                    tracking * COMMAND_SCALE / v
                } else {
                    tracking
                }
            }
        };
        reward -= config.torque_cost * a * a;
        match self.sim.modes().contact {
            ContactMode::Flight => reward -= config.flight_cost,
            ContactMode::Slip(_) => reward -= config.slip_cost,
            ContactMode::Stick => {}
        }
        if dropped {
            reward -= config.drop_penalty;
        }
        if let Some(c) = &config.command {
            // the command the next step tracks, which the observation shows
            self.command.advance(c, config.direction, self.sim.time());
        }
        let (q, qd) = self.sim.state();
        self.sensors.step(self.sim.time(), q.as_slice(), qd.as_slice(), a);
        self.history.push_back(raw(q, qd));
        while self.history.len() > self.latency + 1 {
            self.history.pop_front();
        }
        StepInfo {
            reward,
            terminated: dropped,
            failed,
            torque,
            impacts: (c1[0] - c0[0]) as u32,
            slip_starts: (c1[1] - c0[1]) as u32,
            lift_offs: (c1[2] - c0[2]) as u32,
            frictionless_impacts: (c1[3] - c0[3]) as u32,
        }
    }

    /// This episode's sensors (drawn by the robot distribution).
    pub fn sensor_spec(&self) -> SensorSpec {
        self.sensors.spec()
    }

    /// Writes the observation of kind `kind`: the sensors' (see [`crate::sensors`]), or raw
    /// `(q, q')` or the encoded vector (see the env's docstring) of the state `latency` steps
    /// ago, with observation noise; then, where the task commands a speed, the command over
    /// [`COMMAND_SCALE`] (`out` holds [`TaskConfig::obs_dim`] values).
    pub fn observe<T: Copy>(&mut self, kind: Observation, out: &mut [T])
    where
        f64: AsPrimitive<T>,
    {
        let (state, rest) = out.split_at_mut(kind.dim());
        self.observe_state(kind, state);
        if let Some(o) = rest.first_mut() {
            *o = (self.command.speed() / COMMAND_SCALE).as_();
        }
    }

    fn observe_state<T: Copy>(&mut self, kind: Observation, out: &mut [T])
    where
        f64: AsPrimitive<T>,
    {
        if kind == Observation::Sensors {
            let measured = self.sensors.observe(self.sim.time(), self.sim.state().0[0]);
            for (o, m) in out.iter_mut().zip(measured) {
                *o = m.as_();
            }
            return;
        }
        let raw = kind == Observation::Raw;
        let mut x = *self.history.front().unwrap_or(&[0.0; RAW_DIM]);
        if self.observation_noise > 0.0 {
            for (xi, scale) in x.iter_mut().zip(NOISE_SCALE) {
                let z: f64 = self.rng.sample(StandardNormal);
                *xi += self.observation_noise * scale * z;
            }
        }
        if raw {
            for (o, xi) in out.iter_mut().zip(x) {
                *o = xi.clamp(-RAW_BOUND, RAW_BOUND).as_();
            }
            return;
        }
        let [theta, rc, varphi, psi, dtheta, drc, dvarphi, dpsi] = x;
        let enc = [
            theta.sin(),
            theta.cos(),
            varphi.sin(),
            varphi.cos(),
            (varphi - theta).sin(),
            (varphi - theta).cos(),
            (rc - ENCODED_RC[0]) / ENCODED_RC[1],
            psi.sin(),
            psi.cos(),
            dtheta / ENCODED_RATES[0],
            drc / ENCODED_RATES[1],
            dvarphi / ENCODED_RATES[2],
            dpsi / ENCODED_RATES[3],
        ];
        for (o, e) in out.iter_mut().zip(enc) {
            *o = e.clamp(-ENCODED_BOUND, ENCODED_BOUND).as_();
        }
    }
}

/// The raw observation `(q, q')` of a state.
fn raw(q: Coords, qd: Coords) -> [f64; RAW_DIM] {
    [q[0], q[1], q[2], q[3], qd[0], qd[1], qd[2], qd[3]]
}

/// Conversion of an observation value to the output element type.
pub trait AsPrimitive<T> {
    /// The value as `T`.
    fn as_(self) -> T;
}

impl AsPrimitive<f32> for f64 {
    fn as_(self) -> f32 {
        self as f32
    }
}

impl AsPrimitive<f64> for f64 {
    fn as_(self) -> f64 {
        self
    }
}
