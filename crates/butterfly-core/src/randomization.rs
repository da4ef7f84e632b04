//! Per-episode draws of the physics: the factor ranges of `domain_randomization=True`
//! ([`Randomization`]) and the robot distribution ([`RobotRanges`]), which covers what is
//! uncertain about a real Butterfly robot, its plate outline, sensing noise and delay included.

use crate::error::Error;
use crate::geometry::{Plate, Shape};
use crate::params::Params;
use crate::sensors::SensorSpec;
use crate::simulator::MAX_TORQUE;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::sync::Arc;

/// Ranges of `domain_randomization=True`: each episode multiplies the parameter by a factor
/// drawn uniformly from `[low, high]` (restitution: adds an offset from the range, clipped to [0, 1]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Randomization {
    /// Factor on ball mass and ball inertia together (default [0.9, 1.1]).
    pub ball_mass: [f64; 2],
    /// Factor on frame inertia (default [0.5, 1.1]: covers the 8.80e-4 kg m^2 identified on a real robot).
    pub frame_inertia: [f64; 2],
    /// Factor on both friction coefficients (default [0.6, 1.4]).
    pub friction: [f64; 2],
    /// Offset added to the restitution (default [-0.2, 0.2]).
    pub restitution: [f64; 2],
    /// Factor on both frame bearing frictions (default [0.5, 1.5]).
    pub frame_friction: [f64; 2],
    /// Factor on the torque limit (default [0.9, 1.1]).
    pub max_torque: [f64; 2],
}

impl Default for Randomization {
    fn default() -> Self {
        Randomization {
            ball_mass: [0.9, 1.1],
            frame_inertia: [0.5, 1.1],
            friction: [0.6, 1.4],
            restitution: [-0.2, 0.2],
            frame_friction: [0.5, 1.5],
            max_torque: [0.9, 1.1],
        }
    }
}

/// The robot distribution: every episode draws each quantity uniformly from its range.
/// Ranges are absolute values unless they say factor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotRanges {
    /// Frame inertia [kg m^2] (default [7.5e-4, 1.8e-3]: the identified 8.8e-4, the literature's
    /// 1.581e-3 and around them).
    pub frame_inertia: [f64; 2],
    /// Static ball-plate friction coefficient [-] (default [0.2, 1.0]).
    pub friction_static: [f64; 2],
    /// Kinetic friction coefficient [-] (default [0.2, 1.0]), drawn no higher than the static one.
    pub friction_kinetic: [f64; 2],
    /// Restitution [-] (default [0, 0.8]).
    pub restitution: [f64; 2],
    /// Coulomb frame bearing friction [N m] (default [0, 0.005]).
    pub frame_coulomb: [f64; 2],
    /// Factor on ball mass and ball inertia together (default [0.9, 1.1]).
    pub ball_mass: [f64; 2],
    /// Factor on the torque limit (default [0.9, 1.1]).
    pub max_torque: [f64; 2],
    /// Plates drawn with equal probability (default empty: the env's own plate).
    pub plates: Vec<Arc<Plate>>,
    /// Largest deviation [m] of the drawn plate's polar radius (default 5e-4, a manufacturing
    /// tolerance): harmonics 1 to 6 with random phases and weights falling as 1/k, scaled to a
    /// peak drawn uniformly up to this; a deviation the ball does not fit is halved (at most
    /// four times, then dropped). Needs Fourier plates (others are used as they are).
    pub outline_deviation: f64,
    /// Observation noise scale, times the task's per-component scales (default [0, 2]).
    pub observation_noise: [f64; 2],
    /// Sensing delay in control steps, both ends included (default [0, 2]).
    pub latency: [usize; 2],
    /// Factor on the camera's latency (default [0.5, 1.5]).
    pub camera_latency: [f64; 2],
    /// Factor on the camera's frame rate (default [0.9, 1.1]).
    pub camera_rate: [f64; 2],
    /// Factor on the camera's noise (default [0.5, 15]: up to 0.2 mm on the real robot's).
    pub camera_noise: [f64; 2],
    /// Width of the distribution (default 1, the ranges as given; 0: the nominal robot): every
    /// range is pulled towards the nominal value (the env's parameters and plate, no noise or
    /// delay) by this factor, the outline deviation scaled and the other plates drawn with
    /// this factor times their probability. A curriculum widens it during training.
    pub scale: f64,
}

impl Default for RobotRanges {
    fn default() -> Self {
        RobotRanges {
            frame_inertia: [7.5e-4, 1.8e-3],
            friction_static: [0.2, 1.0],
            friction_kinetic: [0.2, 1.0],
            restitution: [0.0, 0.8],
            frame_coulomb: [0.0, 0.005],
            ball_mass: [0.9, 1.1],
            max_torque: [0.9, 1.1],
            plates: Vec::new(),
            outline_deviation: 5e-4,
            observation_noise: [0.0, 2.0],
            latency: [0, 2],
            camera_latency: [0.5, 1.5],
            camera_rate: [0.9, 1.1],
            camera_noise: [0.5, 15.0],
            scale: 1.0,
        }
    }
}

/// What one draw of the robot distribution gives an episode.
pub struct RobotDraw {
    /// Parameters of the episode.
    pub params: Params,
    /// Its plate.
    pub outline: Arc<Plate>,
    /// Its torque limit [N m].
    pub max_torque: f64,
    /// Its observation noise scale.
    pub observation_noise: f64,
    /// Its sensing delay [control steps].
    pub latency: usize,
}

/// Harmonics of the outline deviation.
const DEVIATION_HARMONICS: usize = 6;

fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    if hi > lo {
        rng.random_range(lo..hi)
    } else {
        lo
    }
}

fn check_range(name: &str, [lo, hi]: [f64; 2], floor: f64, ceiling: f64) -> Result<(), Error> {
    if lo.is_finite() && hi.is_finite() && floor <= lo && lo <= hi && hi <= ceiling {
        return Ok(());
    }
    Err(Error::parameter_msg(
        &format!("robot_ranges.{name}"),
        &format!("range [{lo}, {hi}] is invalid: must have {floor} <= low <= high <= {ceiling}"),
    ))
}

impl RobotRanges {
    /// Checks every range against the physical bounds of the parameters; the error names it.
    pub fn validate(&self, max_torque: f64) -> Result<(), Error> {
        check_range("frame_inertia", self.frame_inertia, 1e-6, 1e3)?;
        check_range("friction_static", self.friction_static, 0.0, 1e6)?;
        check_range("friction_kinetic", self.friction_kinetic, 0.0, 1e6)?;
        check_range("restitution", self.restitution, 0.0, 1.0)?;
        check_range("frame_coulomb", self.frame_coulomb, 0.0, 1e6)?;
        check_range("ball_mass", self.ball_mass, 1e-3, 1e3)?;
        check_range("max_torque", self.max_torque, 1e-6, MAX_TORQUE / max_torque)?;
        check_range("observation_noise", self.observation_noise, 0.0, 1e3)?;
        check_range("outline_deviation", [0.0, self.outline_deviation], 0.0, 5e-3)?;
        check_range("scale", [self.scale, self.scale], 0.0, 1.0)?;
        check_range("camera_latency", self.camera_latency, 0.0, 5.0)?;
        check_range("camera_rate", self.camera_rate, 0.1, 10.0)?;
        check_range("camera_noise", self.camera_noise, 0.0, 100.0)?;
        let [lo, hi] = self.latency;
        if lo > hi || hi > 100 {
            return Err(Error::parameter_msg(
                "robot_ranges.latency",
                &format!("range [{lo}, {hi}] is invalid: must have 0 <= low <= high <= 100 steps"),
            ));
        }
        Ok(())
    }

    /// One episode's draw around `base` parameters on the env's `outline` with torque limit
    /// `max_torque` [N m].
    pub fn draw(&self, rng: &mut ChaCha8Rng, base: &Params, outline: &Arc<Plate>, max_torque: f64) -> RobotDraw {
        let s = self.scale;
        let scaled = |[lo, hi]: [f64; 2], nominal: f64| [nominal + s * (lo - nominal), nominal + s * (hi - nominal)];
        let mut p = base.clone();
        let mass = uniform(rng, scaled(self.ball_mass, 1.0));
        p.ball_mass *= mass;
        p.ball_inertia *= mass;
        p.frame_inertia = uniform(rng, scaled(self.frame_inertia, base.frame_inertia));
        p.friction_static = uniform(rng, scaled(self.friction_static, base.friction_static));
        let [lo, hi] = scaled(self.friction_kinetic, base.friction_kinetic);
        p.friction_kinetic = uniform(rng, [lo.min(p.friction_static), hi.min(p.friction_static)]);
        p.restitution = uniform(rng, scaled(self.restitution, base.restitution));
        p.frame_coulomb = uniform(rng, scaled(self.frame_coulomb, base.frame_coulomb));
        let torque = max_torque * uniform(rng, scaled(self.max_torque, 1.0));
        // the first plate is the nominal one; each other comes with probability s / n
        let n = self.plates.len() as f64;
        let u = uniform(rng, [0.0, 1.0]);
        let plate = match self.plates.first() {
            None => outline.clone(),
            Some(first) if u >= s * (n - 1.0) / n => first.clone(),
            Some(_) => self.plates[(1 + (u * n / s) as usize).min(self.plates.len() - 1)].clone(),
        };
        let outline = self.deviate(rng, &plate, p.effective_radius());
        let observation_noise = uniform(rng, scaled(self.observation_noise, 0.0));
        let [lo, hi] = self.latency.map(|l| (s * l as f64).round() as usize);
        let latency = rng.random_range(lo..=hi);
        RobotDraw { params: p, outline, max_torque: torque, observation_noise, latency }
    }

    /// One episode's sensors around `nominal`, drawn from `rng` (the sensors' own generator).
    pub fn draw_sensors(&self, rng: &mut ChaCha8Rng, nominal: SensorSpec) -> SensorSpec {
        let s = self.scale;
        let mut factor = |[lo, hi]: [f64; 2]| uniform(rng, [1.0 + s * (lo - 1.0), 1.0 + s * (hi - 1.0)]);
        SensorSpec {
            encoder_resolution: nominal.encoder_resolution,
            camera_latency: nominal.camera_latency * factor(self.camera_latency),
            camera_rate: nominal.camera_rate * factor(self.camera_rate),
            camera_noise: nominal.camera_noise * factor(self.camera_noise),
        }
    }

    /// `plate` with a random smooth deviation of its radius (see `outline_deviation`) that a
    /// ball of effective radius `radius` [m] fits.
    fn deviate(&self, rng: &mut ChaCha8Rng, plate: &Arc<Plate>, radius: f64) -> Arc<Plate> {
        let Shape::Fourier { cos, sin } = plate.shape() else { return plate.clone() };
        if self.outline_deviation * self.scale == 0.0 {
            return plate.clone();
        }
        let terms: [(f64, f64); DEVIATION_HARMONICS] = std::array::from_fn(|i| {
            let (weight, phase) = (1.0 / (i + 1) as f64, rng.random_range(0.0..2.0 * PI));
            (weight * phase.cos(), weight * phase.sin())
        });
        // 64 samples resolve harmonics up to 6 to within a few per cent of their peak
        let peak = (0..64)
            .map(|j| {
                let phi = 2.0 * PI * j as f64 / 64.0;
                terms
                    .iter()
                    .enumerate()
                    .map(|(i, (a, b))| a * ((i + 1) as f64 * phi).cos() + b * ((i + 1) as f64 * phi).sin())
                    .sum::<f64>()
                    .abs()
            })
            .fold(0.0, f64::max);
        let mut scale = self.scale * rng.random_range(0.0..self.outline_deviation) / peak;
        for _ in 0..5 {
            let n = cos.len().max(DEVIATION_HARMONICS + 1);
            let (mut c, mut s) = (cos.clone(), sin.clone());
            c.resize(n, 0.0);
            s.resize(n, 0.0);
            for (i, (a, b)) in terms.iter().enumerate() {
                c[i + 1] += scale * a;
                s[i + 1] += scale * b;
            }
            if let Some(o) = Plate::fourier_for_ball(c, s, radius) {
                return Arc::new(o);
            }
            scale *= 0.5;
        }
        plate.clone()
    }
}
