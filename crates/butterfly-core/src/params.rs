//! Physical and numerical parameters, with defaults and their sources (docs/physics.md section 2).

use crate::error::Error;
use serde::{Deserialize, Serialize};

/// How the motor drives the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrameDrive {
    /// The command is the motor torque `u` [N m]; the frame is free with bearing friction.
    Torque,
    /// The command is the frame's angular velocity [rad/s]. Over one step the speed ramps
    /// linearly from its current value to the command (constant angular acceleration), so a
    /// constant command holds a constant speed and 0 locks the frame.
    Velocity,
}

/// Parameters of the robot and of the integrator, all SI. Build with `Params::default()` and
/// change fields, then call [`Params::validate`] (the simulator does so on construction).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Ball mass `m_b` [kg] (default 3.0e-3, literature values used by the robot's builders).
    pub ball_mass: f64,
    /// Ball radius `R_b` [m] (default 16.55e-3, report appendix D).
    pub ball_radius: f64,
    /// Distance between the two plates `d` [m] (default 25e-3, report appendix D).
    pub plate_distance: f64,
    /// Ball moment of inertia `J_b` [kg m^2] (default (2/3) m_b R_b^2 = 5.478e-7 for the default
    /// mass and radius: a thin hollow sphere, the literature's 5.48e-7 before rounding).
    pub ball_inertia: f64,
    /// Frame moment of inertia about the motor axis `J_f` [kg m^2] (default 1.581e-3, literature;
    /// 8.80e-4 was identified on one real robot).
    pub frame_inertia: f64,
    /// Gravitational acceleration `g` [m/s^2] (default 9.81).
    pub gravity: f64,
    /// Static ball-plate friction coefficient `mu_s` [-] (default 0.5; not published, chosen).
    pub friction_static: f64,
    /// Kinetic ball-plate friction coefficient `mu_k` [-] (default 0.4; not published, chosen;
    /// must not exceed `friction_static`).
    pub friction_kinetic: f64,
    /// Coefficient of restitution of ball-plate impacts `e` [-] (default 0.5; chosen): Poisson's,
    /// the restitution impulse is `e` times the compression impulse.
    pub restitution: f64,
    /// Viscous frame bearing friction [N m s/rad] (default 0; at most [`MAX_FRAME_DAMPING_RATE`] times
    /// `frame_inertia`).
    pub frame_viscous: f64,
    /// Coulomb frame bearing friction, also the stiction limit [N m] (default 0.002, thesis code).
    pub frame_coulomb: f64,
    /// Constant torque on the frame besides the motor's [N m] (default 0): a bearing or motor
    /// offset. With Coulomb friction `c` it makes the friction the motor must overcome
    /// direction-dependent: `c - b` turning forward, `c + b` backward.
    pub frame_torque_bias: f64,
    /// Rolling resistance of the ball: the lever arm [m] of the couple `-d (R_b/R) lambda_n
    /// sign(psi')` between ball and plate, Coulomb's law with the spin's reversals located as
    /// events (default 0; docs/physics.md section 6).
    pub rolling_resistance: f64,
    /// Creep band `w_0` [rad/s] of a ball the rolling resistance holds (default 1, where the
    /// ball's centre moves at about 10 mm/s): held, the couple's sign is regularized linearly,
    /// `s(w) = w / w_0`, so that the ball creeps at `w_0` times the ratio of the couple it needs
    /// to the largest the resistance gives instead of sticking; it rolls by Coulomb's law again
    /// once its relative spin leaves the band.
    pub rolling_resistance_rate: f64,
    /// Viscous rolling resistance of the ball: the couple `-c psi'` between ball and plate
    /// while they touch [N m s/rad] (default 0).
    pub rolling_damping: f64,
    /// How the command drives the frame (default torque).
    pub frame_drive: FrameDrive,
    /// Largest integrator sub-step in contact [s] (default 1e-2, at least [`MIN_TIME_STEP`]):
    /// fifth-order Dormand-Prince,
    /// its length set by the error control, shortened to land on events and on the end of each
    /// call to `step`.
    pub time_step: f64,
    /// Local error tolerance of each contact sub-step (default 1e-9, at least [`MIN_TOLERANCE`]):
    /// on every coordinate [m or rad], and on every rate [m/s or rad/s] relative to `1 + |rate|`.
    pub tolerance: f64,
    /// Event times are located to this width [s] (default 1e-14: an impact located to it meets the
    /// plate at a normal speed known to its normal acceleration times 1e-14 s).
    pub event_tolerance: f64,
    /// Impacts whose rebound normal speed would be below this are plastic and the ball stays in
    /// contact [m/s] (default 1e-2): this ends bouncing in finite time (no Zeno chatter).
    pub capture_speed: f64,
}

/// The range of a numeric field of [`Params`]: `[low, high]`, or `(low, high]` where not
/// `low_closed`, in `unit` (empty: dimensionless).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldRange {
    /// The field's name.
    pub name: &'static str,
    /// Lowest value.
    pub low: f64,
    /// Whether `low` itself is allowed.
    pub low_closed: bool,
    /// Highest value (allowed).
    pub high: f64,
    /// Unit of the field.
    pub unit: &'static str,
}

impl FieldRange {
    /// Whether `value` is finite and in the range.
    pub fn contains(&self, value: f64) -> bool {
        let above = if self.low_closed { value >= self.low } else { value > self.low };
        value.is_finite() && above && value <= self.high
    }
}

impl std::fmt::Display for FieldRange {
    /// As "[0, 1e3] kg" or "(0, 0.1] s".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let bracket = if self.low_closed { '[' } else { '(' };
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        write!(f, "{bracket}{}, {}]{unit}", short(self.low), short(self.high))
    }
}

/// Largest magnitude of `frame_torque_bias` [N m] (a tenth of the motor's torque range).
pub const MAX_TORQUE_BIAS: f64 = 1.0;
/// Shortest `time_step` [s]: a control step of 1 s then takes at most 1e6 sub-steps.
pub const MIN_TIME_STEP: f64 = 1e-6;
/// Tightest `tolerance`: a few hundred times the round-off of the coordinates, which a step's
/// error estimate cannot go below.
pub const MIN_TOLERANCE: f64 = 1e-14;
/// Largest `frame_viscous / frame_inertia` [1/s]: a viscous time constant under 1 ms would make
/// the frame's equation stiff for the explicit integrator.
pub const MAX_FRAME_DAMPING_RATE: f64 = 1e3;

/// A bound as people write it: `0`, `0.1`, `1e-6`, `1e3`.
fn short(v: f64) -> String {
    if v == 0.0 || (1e-3..1e3).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

impl Default for Params {
    fn default() -> Self {
        Params {
            ball_mass: 3.0e-3,
            ball_radius: 16.55e-3,
            plate_distance: 25e-3,
            ball_inertia: 2.0 / 3.0 * 3.0e-3 * 16.55e-3 * 16.55e-3,
            frame_inertia: 1.581e-3,
            gravity: 9.81,
            friction_static: 0.5,
            friction_kinetic: 0.4,
            restitution: 0.5,
            frame_viscous: 0.0,
            frame_coulomb: 0.002,
            frame_torque_bias: 0.0,
            rolling_resistance: 0.0,
            rolling_resistance_rate: 1.0,
            rolling_damping: 0.0,
            frame_drive: FrameDrive::Torque,
            time_step: 1e-2,
            tolerance: 1e-9,
            event_tolerance: 1e-14,
            capture_speed: 1e-2,
        }
    }
}

impl Params {
    /// Effective rolling radius `R = sqrt(R_b^2 - (d/2)^2)` [m] of the ball in the groove.
    pub fn effective_radius(&self) -> f64 {
        (self.ball_radius * self.ball_radius - 0.25 * self.plate_distance * self.plate_distance).sqrt()
    }

    /// Groove factor `R_b / R` [-]: the real edge forces add up to `lambda_n R_b / R`.
    pub fn groove_factor(&self) -> f64 {
        self.ball_radius / self.effective_radius()
    }

    /// `k = J_b / (m_b R^2)` [-], the ball's rolling inertia ratio.
    pub fn inertia_ratio(&self) -> f64 {
        let r = self.effective_radius();
        self.ball_inertia / (self.ball_mass * r * r)
    }

    /// Checks every field; the error names the field and its valid range. Upper bounds keep
    /// the numbers physical (the robot is 0.1 m and grams): beyond them floating point cannot
    /// resolve a step's motion, and such values are typos, not experiments.
    /// The range of each validated numeric field (its own; [`Params::validate`] checks a few
    /// relations between fields besides), in definition order, with the field's value.
    fn ranges(&self) -> [(FieldRange, f64); 19] {
        let range = |name, low, low_closed, high, unit| FieldRange { name, low, low_closed, high, unit };
        [
            (range("ball_mass", 1e-6, true, 1e3, "kg"), self.ball_mass),
            (range("ball_radius", 1e-4, true, 10.0, "m"), self.ball_radius),
            (range("plate_distance", 0.0, true, 20.0, "m"), self.plate_distance),
            (range("ball_inertia", 1e-15, true, 1e3, "kg m^2"), self.ball_inertia),
            (range("frame_inertia", 1e-6, true, 1e3, "kg m^2"), self.frame_inertia),
            (range("gravity", 0.0, true, 1e3, "m/s^2"), self.gravity),
            (range("friction_static", 0.0, true, 1e6, ""), self.friction_static),
            (range("friction_kinetic", 0.0, true, 1e6, ""), self.friction_kinetic),
            (range("restitution", 0.0, true, 1.0, ""), self.restitution),
            (range("frame_viscous", 0.0, true, 1e6, "N m s/rad"), self.frame_viscous),
            (range("frame_coulomb", 0.0, true, 1e6, "N m"), self.frame_coulomb),
            (range("frame_torque_bias", -MAX_TORQUE_BIAS, true, MAX_TORQUE_BIAS, "N m"), self.frame_torque_bias),
            (range("rolling_resistance", 0.0, true, 1e-2, "m"), self.rolling_resistance),
            (range("rolling_resistance_rate", 0.0, false, 1e3, "rad/s"), self.rolling_resistance_rate),
            (range("rolling_damping", 0.0, true, 1e-3, "N m s/rad"), self.rolling_damping),
            (range("time_step", MIN_TIME_STEP, true, 0.1, "s"), self.time_step),
            (range("tolerance", MIN_TOLERANCE, true, 1e-3, ""), self.tolerance),
            (range("event_tolerance", 0.0, false, 1e-6, "s"), self.event_tolerance),
            (range("capture_speed", 0.0, true, 1e3, "m/s"), self.capture_speed),
        ]
    }

    /// The range of each validated numeric field, in definition order.
    pub fn field_ranges() -> Vec<FieldRange> {
        Params::default().ranges().into_iter().map(|(r, _)| r).collect()
    }

    /// Checks every field against its range and the relations between fields.
    pub fn validate(&self) -> Result<(), Error> {
        for (r, v) in self.ranges() {
            if !r.contains(v) {
                return Err(Error::parameter(r.name, v, &format!("in {r}")));
            }
        }
        if self.plate_distance >= 2.0 * self.ball_radius {
            return Err(Error::parameter(
                "plate_distance",
                self.plate_distance,
                &format!("< 2 ball_radius = {} m (the ball must reach between the plates)", 2.0 * self.ball_radius),
            ));
        }
        if self.frame_viscous > MAX_FRAME_DAMPING_RATE * self.frame_inertia {
            return Err(Error::parameter(
                "frame_viscous",
                self.frame_viscous,
                &format!(
                    "<= {MAX_FRAME_DAMPING_RATE} frame_inertia = {} N m s/rad (the frame's viscous time constant at \
                     least {} ms)",
                    MAX_FRAME_DAMPING_RATE * self.frame_inertia,
                    1e3 / MAX_FRAME_DAMPING_RATE
                ),
            ));
        }
        if self.friction_kinetic > self.friction_static {
            return Err(Error::parameter(
                "friction_kinetic",
                self.friction_kinetic,
                &format!("<= friction_static = {}", self.friction_static),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn defaults_give_the_effective_radius_and_inertia_ratio_of_physics_md() {
        let p = Params::default();
        p.validate().unwrap();
        assert_relative_eq!(p.effective_radius(), 10.8468e-3, max_relative = 1e-5);
        assert_relative_eq!(p.inertia_ratio(), 1.552, max_relative = 1e-3);
        assert_relative_eq!(p.ball_inertia, 2.0 / 3.0 * p.ball_mass * p.ball_radius.powi(2), max_relative = 1e-3);
    }

    #[test]
    fn each_invalid_field_is_named() {
        type Mutation = Box<dyn Fn(&mut Params)>;
        let cases: Vec<(&str, Mutation)> = vec![
            ("ball_mass", Box::new(|p| p.ball_mass = 0.0)),
            ("ball_inertia", Box::new(|p| p.ball_inertia = -1.0)),
            ("frame_inertia", Box::new(|p| p.frame_inertia = f64::NAN)),
            ("friction_static", Box::new(|p| p.friction_static = -0.1)),
            ("friction_kinetic", Box::new(|p| p.friction_kinetic = 0.9)),
            ("restitution", Box::new(|p| p.restitution = 1.5)),
            ("plate_distance", Box::new(|p| p.plate_distance = 0.04)),
            ("time_step", Box::new(|p| p.time_step = 0.0)),
            // below the shortest: a 10 ms step would take more sub-steps than a step may
            ("time_step", Box::new(|p| p.time_step = 0.5 * MIN_TIME_STEP)),
            ("tolerance", Box::new(|p| p.tolerance = 1e-2)),
            ("tolerance", Box::new(|p| p.tolerance = 0.5 * MIN_TOLERANCE)),
            // stiffer than the explicit integrator takes: the state went non-finite at 4e3
            ("frame_viscous", Box::new(|p| p.frame_viscous = 1.01 * MAX_FRAME_DAMPING_RATE * p.frame_inertia)),
            ("capture_speed", Box::new(|p| p.capture_speed = f64::INFINITY)),
        ];
        for (name, mutate) in cases {
            let mut p = Params::default();
            mutate(&mut p);
            match p.validate() {
                Err(Error::InvalidParameter { name: n, message }) => {
                    assert_eq!(n, name);
                    assert!(message.contains("must be"), "{message}");
                }
                other => panic!("{name}: expected InvalidParameter, got {other:?}"),
            }
        }
    }
}
