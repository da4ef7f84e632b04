//! The rolling task's keyword arguments by name: the one place that knows each argument, the
//! kind of value it takes and the [`TaskConfig`] it sets. A binding converts its language's
//! values into [`Arg`] without interpreting them and hands the list to
//! [`TaskConfig::from_args`], which checks them once (names, kinds, ranges).

use crate::command::{CommandSpec, Direction};
use crate::error::Error;
use crate::geometry::Plate;
use crate::randomization::{Randomization, RobotRanges};
use crate::task::TaskConfig;
use std::sync::Arc;

/// A keyword argument's value as a binding gives it.
#[derive(Clone, Debug)]
pub enum Arg {
    /// No value (Python's None).
    None,
    /// A bool.
    Bool(bool),
    /// A real number (integers included).
    Number(f64),
    /// A string.
    Text(String),
    /// A sequence.
    List(Vec<Arg>),
    /// A mapping of names to values, in order.
    Map(Vec<(String, Arg)>),
    /// A plate outline.
    Plate(Arc<Plate>),
    /// A value of any other kind (its description, for messages): every argument refuses it.
    Other(String),
}

/// The names of [`Randomization`]'s factor ranges, in the order error messages list them.
pub const RANDOMIZATION_NAMES: [&str; 6] =
    ["ball_mass", "frame_inertia", "friction", "restitution", "frame_friction", "max_torque"];
/// The names of [`RobotRanges`]' entries, in the order error messages list them.
pub const ROBOT_RANGE_NAMES: [&str; 15] = [
    "frame_inertia",
    "friction_static",
    "friction_kinetic",
    "restitution",
    "frame_coulomb",
    "ball_mass",
    "max_torque",
    "observation_noise",
    "latency",
    "camera_latency",
    "camera_rate",
    "camera_noise",
    "outline_deviation",
    "plates",
    "scale",
];

impl Arg {
    fn number(&self, name: &str, what: &str) -> Result<f64, Error> {
        match self {
            Arg::Number(v) => Ok(*v),
            _ => Err(Error::kind(name, format!("{name} must be {what}"))),
        }
    }

    /// A `(low, high)` pair of numbers.
    fn pair(&self, name: &str, what: &str) -> Result<[f64; 2], Error> {
        match self {
            Arg::List(v) if v.len() == 2 => Ok([v[0].number(name, what)?, v[1].number(name, what)?]),
            _ => Err(Error::kind(name, format!("{name} must be {what}"))),
        }
    }

    /// A whole number >= 0: a kind error for anything but a number, a value error for other numbers.
    fn count(&self, name: &str, what: &str) -> Result<usize, Error> {
        let v = self.number(name, what)?;
        if v.fract() != 0.0 || !(0.0..=1e9).contains(&v) {
            return Err(Error::parameter(name, v, what));
        }
        Ok(v as usize)
    }

    fn entries(&self, name: &str, what: &str) -> Result<&[(String, Arg)], Error> {
        match self {
            Arg::Map(m) => Ok(m),
            _ => Err(Error::kind(name, format!("{name} must be {what}"))),
        }
    }
}

impl Randomization {
    /// The default factor ranges with those of `entries` (name -> `(low, high)`).
    fn from_entries(entries: &[(String, Arg)]) -> Result<Self, Error> {
        let mut r = Randomization::default();
        for (name, value) in entries {
            let slot = match name.as_str() {
                "ball_mass" => &mut r.ball_mass,
                "frame_inertia" => &mut r.frame_inertia,
                "friction" => &mut r.friction,
                "restitution" => &mut r.restitution,
                "frame_friction" => &mut r.frame_friction,
                "max_torque" => &mut r.max_torque,
                other => {
                    return Err(Error::parameter_msg(
                        "domain_randomization",
                        &format!("has no range {other:?}; ranges are {}", RANDOMIZATION_NAMES.join(", ")),
                    ))
                }
            };
            *slot = value.pair(&format!("domain_randomization['{name}']"), "a (low, high) pair of numbers")?;
        }
        Ok(r)
    }
}

impl RobotRanges {
    /// The default ranges with the entries of `entries` (name -> `(low, high)`; `latency` a pair
    /// of step counts, `outline_deviation` and `scale` numbers, `plates` a list of plates).
    fn from_entries(entries: &[(String, Arg)]) -> Result<Self, Error> {
        let mut r = RobotRanges::default();
        for (name, value) in entries {
            let key = format!("robot_ranges['{name}']");
            let pair = || value.pair(&key, "a (low, high) pair of numbers");
            match name.as_str() {
                "frame_inertia" => r.frame_inertia = pair()?,
                "friction_static" => r.friction_static = pair()?,
                "friction_kinetic" => r.friction_kinetic = pair()?,
                "restitution" => r.restitution = pair()?,
                "frame_coulomb" => r.frame_coulomb = pair()?,
                "ball_mass" => r.ball_mass = pair()?,
                "max_torque" => r.max_torque = pair()?,
                "observation_noise" => r.observation_noise = pair()?,
                "camera_latency" => r.camera_latency = pair()?,
                "camera_rate" => r.camera_rate = pair()?,
                "camera_noise" => r.camera_noise = pair()?,
                "latency" => {
                    let what = "a (low, high) pair of step counts >= 0";
                    let steps = match value {
                        Arg::List(v) if v.len() == 2 => [v[0].count(&key, what)?, v[1].count(&key, what)?],
                        _ => return Err(Error::kind(&key, format!("{key} must be {what}"))),
                    };
                    r.latency = steps;
                }
                "scale" => r.scale = value.number(&key, "a number")?,
                "outline_deviation" => r.outline_deviation = value.number(&key, "a number [m]")?,
                "plates" => {
                    let what = "a list of butterfly_gym.Plate";
                    let Arg::List(items) = value else {
                        return Err(Error::kind(&key, format!("{key} must be {what}")));
                    };
                    r.plates = items
                        .iter()
                        .map(|p| match p {
                            Arg::Plate(p) => Ok(p.clone()),
                            _ => Err(Error::kind(&key, format!("{key} must be {what}"))),
                        })
                        .collect::<Result<_, _>>()?;
                }
                other => {
                    return Err(Error::parameter_msg(
                        "robot_ranges",
                        &format!("has no entry {other:?}; entries are {}", ROBOT_RANGE_NAMES.join(", ")),
                    ))
                }
            }
        }
        Ok(r)
    }
}

impl TaskConfig {
    /// The task of keyword arguments `args` (names as the fields', [`crate::task::TASK_NUMBERS`] and
    /// `direction` (a name of [`Direction::NAMES`]), `target_speed`, `command_speeds`,
    /// `command_period`, `latency`, `domain_randomization` (None, a bool, a map of factor ranges
    /// or `"robot"`), `robot_ranges`), the rest at their defaults; checked as
    /// [`TaskConfig::validate`] does. The error names the argument and what it takes.
    pub fn from_args(args: &[(String, Arg)]) -> Result<Self, Error> {
        let mut c = TaskConfig::default();
        let get = |name: &str| args.iter().find(|(n, _)| n == name).map(|(_, v)| v);
        let robot = matches!(get("domain_randomization"), Some(Arg::Text(t)) if t == "robot");
        for (name, value) in args {
            if let Some(setting) = c.number_mut(name) {
                *setting = value.number(name, "a real number")?;
                continue;
            }
            match name.as_str() {
                "direction" => {
                    let what = format!("one of {:?}", Direction::NAMES);
                    c.direction = match value {
                        Arg::Text(t) => Direction::from_name(t).ok_or_else(|| {
                            Error::parameter_msg("direction", &format!("{t:?} is invalid: must be {what}"))
                        })?,
                        _ => return Err(Error::kind(name, format!("direction must be {what}"))),
                    };
                }
                "command_speeds" => {
                    if !matches!(value, Arg::None) {
                        let speeds = value.pair(name, "a (low, high) pair of speeds [rad/s] or None")?;
                        c.command = Some(CommandSpec { speeds, period: None });
                    }
                }
                "command_period" => {}
                "target_speed" => {
                    c.target_speed = match value {
                        Arg::None => None,
                        v => Some(v.number(name, "a real number [rad/s] or None")?),
                    }
                }
                "latency" => c.latency = value.count(name, "an integer in [0, 100] steps")?,
                "domain_randomization" => {
                    c.randomization = match value {
                        Arg::None | Arg::Bool(false) => None,
                        Arg::Bool(true) => Some(Randomization::default()),
                        Arg::Text(t) if t == "robot" => None,
                        Arg::Map(entries) => Some(Randomization::from_entries(entries)?),
                        Arg::Text(t) => {
                            return Err(Error::parameter_msg(
                                name,
                                &format!("{t:?} is invalid: must be None, True, a dict of factor ranges or 'robot'"),
                            ))
                        }
                        _ => {
                            return Err(Error::kind(
                                name,
                                "domain_randomization must be None, True (default factor ranges), a dict of name -> \
                                 (low, high) or 'robot'"
                                    .to_string(),
                            ))
                        }
                    };
                    if robot {
                        let entries = match get("robot_ranges") {
                            None | Some(Arg::None) => &[][..],
                            Some(v) => v.entries("robot_ranges", "a dict")?,
                        };
                        c.robot = Some(RobotRanges::from_entries(entries)?);
                    }
                }
                "robot_ranges" => {
                    if !robot && !matches!(value, Arg::None) {
                        return Err(Error::parameter_msg("robot_ranges", "needs domain_randomization='robot'"));
                    }
                }
                other => return Err(Error::kind(other, format!("unexpected task argument {other:?}"))),
            }
        }
        match get("command_period") {
            None | Some(Arg::None) => {}
            Some(p) => {
                let Some(spec) = c.command.as_mut() else {
                    return Err(Error::parameter_msg("command_period", "needs command_speeds"));
                };
                spec.period = Some(p.number("command_period", "a number [s] or None")?);
            }
        }
        c.validate()?;
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(pairs: &[(&str, Arg)]) -> Vec<(String, Arg)> {
        pairs.iter().map(|(n, v)| (n.to_string(), v.clone())).collect()
    }

    fn pair(lo: f64, hi: f64) -> Arg {
        Arg::List(vec![Arg::Number(lo), Arg::Number(hi)])
    }

    #[test]
    fn arguments_set_their_fields() {
        let c = TaskConfig::from_args(&args(&[
            ("max_torque", Arg::Number(0.2)),
            ("direction", Arg::Text("both".into())),
            ("command_speeds", pair(1.5, 6.0)),
            ("command_period", Arg::Number(5.0)),
            ("latency", Arg::Number(2.0)),
            ("domain_randomization", Arg::Text("robot".into())),
            ("robot_ranges", Arg::Map(vec![("latency".into(), pair(0.0, 3.0)), ("scale".into(), Arg::Number(0.5))])),
        ]))
        .unwrap();
        assert_eq!(c.max_torque, 0.2);
        assert_eq!(c.direction, Direction::Both);
        assert_eq!(c.command, Some(CommandSpec { speeds: [1.5, 6.0], period: Some(5.0) }));
        assert_eq!(c.latency, 2);
        let robot = c.robot.unwrap();
        assert_eq!((robot.latency, robot.scale), ([0, 3], 0.5));
        assert_eq!(robot.frame_inertia, RobotRanges::default().frame_inertia);
        assert_eq!(TaskConfig::from_args(&[]).unwrap(), TaskConfig::default());
    }

    #[test]
    fn wrong_kinds_and_values_are_named() {
        let kind = |a: &[(&str, Arg)]| match TaskConfig::from_args(&args(a)) {
            Err(Error::InvalidType { message, .. }) => message,
            other => panic!("expected a kind error, got {other:?}"),
        };
        let value = |a: &[(&str, Arg)]| match TaskConfig::from_args(&args(a)) {
            Err(Error::InvalidParameter { message, .. }) => message,
            other => panic!("expected a value error, got {other:?}"),
        };
        assert!(kind(&[("max_torque", Arg::Text("big".into()))]).contains("max_torque must be a real number"));
        assert!(kind(&[("latency", Arg::Text("two".into()))]).contains("latency must be an integer in [0, 100] steps"));
        assert!(value(&[("latency", Arg::Number(1.5))]).contains("latency = 1.5 is invalid"));
        assert!(kind(&[("spin", Arg::Number(1.0))]).contains("unexpected task argument \"spin\""));
        assert!(kind(&[("direction", Arg::Other("<object>".into()))]).contains("direction must be one of"));
        assert!(kind(&[("domain_randomization", Arg::Map(vec![("friction".into(), Arg::Number(1.0))]))])
            .contains("domain_randomization['friction'] must be a (low, high) pair"));
        assert!(value(&[("direction", Arg::Text("up".into()))]).contains("direction: \"up\" is invalid"));
        assert!(value(&[("direction", Arg::Text("both".into()))]).contains("'both' needs command_speeds"));
        assert!(value(&[("command_period", Arg::Number(1.0))]).contains("command_period: needs command_speeds"));
        assert!(value(&[("robot_ranges", Arg::Map(vec![]))]).contains("needs domain_randomization='robot'"));
        assert!(value(&[("max_torque", Arg::Number(-1.0))]).contains("max_torque = -1 is invalid"));
        let robot = [
            ("domain_randomization", Arg::Text("robot".into())),
            ("robot_ranges", Arg::Map(vec![("spin".into(), pair(0.0, 1.0))])),
        ];
        assert!(value(&robot).contains("robot_ranges: has no entry \"spin\"; entries are frame_inertia"));
    }
}
