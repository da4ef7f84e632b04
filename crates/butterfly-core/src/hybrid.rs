//! The hybrid system's model: contact modes (flight, stick, slip) and frame modes (free, stuck,
//! driven), their accelerations, the event functions and their slots, the classification of a
//! state's modes, projection onto the constraint manifold and the impact law's application
//! (docs/physics.md section 7). What happens at each event is `simulator::transitions`.

use crate::contact::{self, ContactSolution, Kinematics};
use crate::dynamics::{self, Coords, FrameMotion, Mobility};
use crate::flight::FrameLaw;
use crate::geometry::{wrap_angle, ClosestPoint, Plate};
use crate::params::{FrameDrive, Params};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Slip speed [m/s] below which a slipping ball counts as having stopped slipping, and the
/// hysteresis of the slip-end event.
pub(crate) const SLIP_HYSTERESIS: f64 = 1e-12;
/// Frame speed hysteresis of the frame-stops event [rad/s].
const FRAME_HYSTERESIS: f64 = 1e-12;
/// A free frame that its Coulomb friction alone would stop within this time [s] of a plastic
/// impact (turning less than `c t^2 / 2 J`, about 1e-12 rad) is stopped at the impact: else a
/// ball captured on a frame that is just stopping lifts off, lands again once it has stopped and
/// sets it turning again, without end.
const FRAME_STOP_TIME: f64 = 1e-6;
/// Relative spin hysteresis of the spin-reversal event [rad/s].
const SPIN_HYSTERESIS: f64 = 1e-12;
/// A ball this deep [m] in the plate while separating is not an impact (round-off of lift-off).
const LIFT_OFF_DEPTH: f64 = 1e-12;
/// A ball closing on the plate slower than this [m/s] is separating (round-off of a plastic
/// impact or a lift-off, whose normal speed is zero).
const LIFT_OFF_SPEED: f64 = 1e-12;

/// Contact state of the ball.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ContactMode {
    /// No contact.
    Flight,
    /// Rolling without slip.
    Stick,
    /// Slipping; the value is the sign of the slip velocity (+1 or -1).
    Slip(f64),
}

impl ContactMode {
    /// Names of the contact modes, indexed by [`ContactMode::code`].
    pub const NAMES: [&'static str; 3] = ["flight", "stick", "slip"];

    /// The mode's index in [`ContactMode::NAMES`] (the `mode` info column).
    pub fn code(self) -> usize {
        match self {
            ContactMode::Flight => 0,
            ContactMode::Stick => 1,
            ContactMode::Slip(_) => 2,
        }
    }
}

/// State of the frame bearing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum FrameMode {
    /// Turning freely; the value is the sign Coulomb friction opposes (0 without Coulomb friction).
    Free(f64),
    /// Held at rest by bearing stiction.
    Stuck,
    /// Speed prescribed by the velocity drive.
    Driven,
}

/// The modes of contact, bearing and spin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Modes {
    /// Ball-plate contact.
    pub contact: ContactMode,
    /// Frame bearing.
    pub frame: FrameMode,
    /// The sign of the ball's spin relative to the plate (`psi'`) that Coulomb rolling
    /// resistance opposes (+1 or -1); 0 while the resistance holds the ball, which then creeps
    /// (the sign regularized linearly below `rolling_resistance_rate`), in flight and without
    /// Coulomb rolling resistance.
    #[serde(default)]
    pub spin: f64,
}

/// What drives the frame during one call to `step`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Drive {
    /// Motor torque [N m] (torque drive).
    pub torque: f64,
    /// Frame angular acceleration [rad/s^2] (velocity drive).
    pub alpha: f64,
}

impl Drive {
    /// Whether `other` is this drive bit for bit.
    pub fn same_as(&self, other: &Drive) -> bool {
        self.torque.to_bits() == other.torque.to_bits() && self.alpha.to_bits() == other.alpha.to_bits()
    }
}

/// Accelerations and forces at one state in given modes.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Eval {
    /// `q''`.
    pub accel: Coords,
    /// Contact forces (zero in flight).
    pub forces: ContactSolution,
    /// Contact kinematics (present in contact modes).
    pub kin: Option<Kinematics>,
}

/// Kinds of event, as recorded and counted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum EventKind {
    /// The ball hit the plate (bouncing off or captured into contact).
    Impact,
    /// The ball left the plate (normal force reached zero).
    LiftOff,
    /// Rolling turned into slipping (friction reached its bound).
    SlipStart,
    /// Slipping turned into rolling.
    StickStart,
    /// Slipping reversed direction.
    SlipReversal,
    /// The frame stopped and is held by bearing stiction.
    FrameStick,
    /// The frame broke free of stiction.
    FrameRelease,
    /// A slipping contact had no consistent force solution and was resolved by sticking.
    Inconsistent,
    /// An impact's frictional impulse would have added energy (or never ended the compression)
    /// and was replaced by the frictionless one (recorded with the impact).
    FrictionlessImpact,
}

/// Number of [`EventKind`]s (the last one's index plus one).
pub const EVENT_KINDS: usize = EventKind::FrictionlessImpact as usize + 1;

/// The mode change an event function watches: event functions come as [`Events`], one per
/// slot, and an event happens where one goes from `>= 0` to `< 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventSlot {
    /// In flight the gap (impact); in contact the normal force (lift-off), negative at once
    /// when a slipping contact's solve is inconsistent.
    Normal = 0,
    /// Rolling: the friction margin to the static cone (slip start); slipping: the slip
    /// velocity along the sliding direction (stick, or reversal).
    Friction = 1,
    /// The frame turning: its speed along its direction (stop); held by stiction: the margin
    /// of the torque to the bearing's Coulomb friction (release).
    Frame = 2,
    /// In contact with Coulomb rolling resistance, the ball spinning: its relative spin along
    /// its direction (reversal); held: the margin of the spin to the creep band (release).
    Spin = 3,
}

impl EventSlot {
    /// Every slot, in the order of [`Events`].
    pub const ALL: [EventSlot; EVENT_SLOTS] =
        [EventSlot::Normal, EventSlot::Friction, EventSlot::Frame, EventSlot::Spin];
}

/// Number of [`EventSlot`]s.
pub const EVENT_SLOTS: usize = 4;

/// Event functions, indexed by [`EventSlot`]; unused slots are `+inf`.
pub type Events = [f64; EVENT_SLOTS];

/// Of the slots `among` (those that passed zero), the one whose function at `events` is the
/// most negative: the event to handle first.
pub fn first_event(events: &Events, among: impl Fn(EventSlot) -> bool) -> Option<EventSlot> {
    EventSlot::ALL.into_iter().filter(|&s| among(s)).min_by(|&a, &b| events[a as usize].total_cmp(&events[b as usize]))
}

/// The flight event function at the contact kinematics `k`: the gap [m], negative once the
/// ball touches the plate while closing on it (a separating ball's round-off depth is no touch).
#[inline(always)]
pub fn touch_event(k: &Kinematics) -> f64 {
    let separating = k.gap_rate >= -LIFT_OFF_SPEED && k.gap >= -LIFT_OFF_DEPTH;
    if separating {
        k.gap.abs()
    } else {
        k.gap
    }
}

/// The robot: parameters, outline and derived constants.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Model {
    /// Parameters.
    pub params: Params,
    /// The plate outline (shared between simulators of one batch).
    pub outline: Arc<Plate>,
    /// Effective rolling radius [m].
    pub radius: f64,
    /// Static friction coefficient times the groove factor [-].
    pub mu_static: f64,
    /// Kinetic friction coefficient times the groove factor [-].
    pub mu_kinetic: f64,
    /// Rolling resistance's lever arm times the groove factor [m].
    pub rolling_lever: f64,
}

impl Model {
    /// Frame motion and the torque on a free frame (motor and bearing friction) [N m].
    #[inline]
    fn frame_motion(&self, frame: FrameMode, drive: &Drive, qd: &Coords) -> (FrameMotion, f64) {
        match frame {
            FrameMode::Free(dir) => {
                let p = &self.params;
                (FrameMotion::Free, self.frame_load(drive) - p.frame_viscous * qd[0] - p.frame_coulomb * dir)
            }
            FrameMode::Stuck => (FrameMotion::Prescribed(0.0), 0.0),
            FrameMode::Driven => (FrameMotion::Prescribed(drive.alpha), 0.0),
        }
    }

    /// The torque on the frame other than bearing friction [N m]: the motor's and the bias (added
    /// only when set: `-0.0 + 0.0` is `+0.0`, and the sign of a zero reaches `signum`).
    #[inline(always)]
    fn frame_load(&self, drive: &Drive) -> f64 {
        let bias = self.params.frame_torque_bias;
        if bias == 0.0 {
            drive.torque
        } else {
            drive.torque + bias
        }
    }

    /// Rolling resistance at rates `qd` in spin mode `spin` (docs/physics.md section 6): the
    /// couple on the ball per newton of normal force [m], and the generalized force of the
    /// viscous part, a couple on `psi` [N m] (both 0 without rolling resistance).
    #[inline(always)]
    fn rolling_resistance(&self, qd: &Coords, spin: f64) -> (f64, f64) {
        let lever = if self.rolling_lever == 0.0 {
            0.0
        } else if spin != 0.0 {
            -self.rolling_lever * spin
        } else {
            -self.rolling_lever * (qd[3] / self.params.rolling_resistance_rate).clamp(-1.0, 1.0)
        };
        (lever, -self.params.rolling_damping * qd[3])
    }

    /// How the frame moves while the ball flies, for exact flight propagation.
    pub fn flight_law(&self, frame: FrameMode, drive: &Drive) -> FrameLaw {
        let p = &self.params;
        match frame {
            FrameMode::Free(dir) => FrameLaw::Free {
                torque: self.frame_load(drive) - p.frame_coulomb * dir,
                viscous: p.frame_viscous,
                inertia: p.frame_inertia,
            },
            FrameMode::Stuck => FrameLaw::Accel(0.0),
            FrameMode::Driven => FrameLaw::Accel(drive.alpha),
        }
    }

    /// Mobility of the frame motion of `frame` at `q` (for projections and impulses).
    fn mobility(&self, q: &Coords, frame: FrameMode) -> Mobility {
        let motion = if frame == FrameMode::Driven || frame == FrameMode::Stuck {
            FrameMotion::Prescribed(0.0)
        } else {
            FrameMotion::Free
        };
        Mobility::new(&self.params, q, motion)
    }

    /// Accelerations and contact forces at `(q, qd)`.
    #[inline]
    pub fn evaluate(&self, q: &Coords, qd: &Coords, modes: Modes, drive: &Drive, hint: f64) -> Eval {
        self.evaluate_with(q, qd, modes, drive, || Kinematics::new(&self.outline, self.radius, q, qd, hint))
    }

    /// [`Model::evaluate`] with the outline point at contact angle `phi` [rad] (given its
    /// `(sin, cos)`) as the contact point ([`Kinematics::along`]): no search.
    #[inline(always)]
    pub fn evaluate_along(
        &self,
        q: &Coords,
        qd: &Coords,
        modes: Modes,
        drive: &Drive,
        phi: f64,
        sc: (f64, f64),
    ) -> Eval {
        self.evaluate_with(q, qd, modes, drive, || Kinematics::along(&self.outline, self.radius, q, qd, phi, sc))
    }

    /// [`Model::evaluate`] where the closest outline point is known (after a projection).
    #[inline]
    pub fn evaluate_known(&self, q: &Coords, qd: &Coords, modes: Modes, drive: &Drive, closest: ClosestPoint) -> Eval {
        self.evaluate_with(q, qd, modes, drive, || Kinematics::with_closest(closest, self.radius, q, qd))
    }

    #[inline(always)]
    fn evaluate_with(
        &self,
        q: &Coords,
        qd: &Coords,
        modes: Modes,
        drive: &Drive,
        kinematics: impl FnOnce() -> Kinematics,
    ) -> Eval {
        let p = &self.params;
        let (motion, torque) = self.frame_motion(modes.frame, drive, qd);
        let free = dynamics::free_accelerations(p, q, qd, motion, torque);
        let mob = Mobility::new(p, q, motion);
        if modes.contact == ContactMode::Flight {
            let forces = ContactSolution { accel: free, normal_force: 0.0, friction_force: 0.0, consistent: true };
            return Eval { accel: free, forces, kin: None };
        }
        // one call of `kinematics`, which the compiler then inlines
        let k = kinematics();
        let (couple, damping) = self.rolling_resistance(qd, modes.spin);
        let free = if damping == 0.0 { free } else { free + mob.apply(&Coords::new(0.0, 0.0, 0.0, damping)) };
        let forces = match modes.contact {
            ContactMode::Slip(dir) => contact::solve_slip(&k, &mob, &free, self.mu_kinetic, dir, couple),
            _ => contact::solve_stick(&k, &mob, &free, couple),
        };
        Eval { accel: forces.accel, forces, kin: Some(k) }
    }

    /// Stuck: the bearing torque that holds the frame; driven: the motor torque; free: the
    /// bearing friction torque [N m]; at `(q, qd)` with accelerations `accel`.
    #[inline(always)]
    pub fn frame_torque(&self, q: &Coords, qd: &Coords, frame: FrameMode, drive: &Drive, accel: &Coords) -> f64 {
        let p = &self.params;
        match frame {
            FrameMode::Free(_) => self.frame_motion(frame, drive, qd).1 - self.frame_load(drive),
            FrameMode::Stuck => dynamics::frame_torque(p, q, qd, accel) - self.frame_load(drive),
            FrameMode::Driven => {
                dynamics::frame_torque(p, q, qd, accel) + p.frame_viscous * qd[0] + p.frame_coulomb * qd[0].signum()
                    - p.frame_torque_bias
            }
        }
    }

    /// Contact kinematics of a ball in flight (global search once it is farther from the hint's
    /// point than the ball's radius or than the smooth band of [`Model::flight_band`]).
    #[inline(always)]
    pub fn flight_kinematics(&self, q: &Coords, qd: &Coords, hint: f64) -> Kinematics {
        let k = Kinematics::new(&self.outline, self.radius, q, qd, hint);
        if k.gap > self.radius.min(self.flight_band().0) {
            Kinematics::new_global(&self.outline, self.radius, q, qd)
        } else {
            k
        }
    }

    /// The band of gaps [m] next to the plate where the gap is a smooth function of the ball
    /// centre, and the factor `K` [1/m] that bounds its curvature there: the centre stays within
    /// half way from the ball's radius to the outline's outer reach, so on the closest point the
    /// curvature term of `g'' = n . c'' + (tau . c')^2 kappa / (1 + rho kappa)` is at least
    /// `-K |c'|^2` (0 on convex outlines, whose band is unbounded).
    pub fn flight_band(&self) -> (f64, f64) {
        let reach = self.outline.outer_reach();
        if !reach.is_finite() {
            return (f64::INFINITY, 0.0);
        }
        let distance = 0.5 * (reach + self.radius);
        let concave = (-self.outline.curvature_range().0).max(0.0);
        (distance - self.radius, concave / (1.0 - distance * concave))
    }

    /// Event functions at a state ([`EventSlot`] says what each watches).
    #[inline(always)]
    pub fn events(
        &self,
        qd: &Coords,
        modes: Modes,
        eval: &Eval,
        frame_torque: f64,
        flight: Option<&Kinematics>,
    ) -> Events {
        use EventSlot::{Frame, Friction, Normal, Spin};
        let mut e = [f64::INFINITY; EVENT_SLOTS];
        let f = &eval.forces;
        match modes.contact {
            ContactMode::Flight => {
                if let Some(k) = flight {
                    e[Normal as usize] = touch_event(k);
                }
            }
            ContactMode::Stick => {
                e[Normal as usize] = f.normal_force;
                e[Friction as usize] = self.mu_static * f.normal_force - f.friction_force.abs();
            }
            ContactMode::Slip(dir) => {
                e[Normal as usize] = if f.consistent { f.normal_force } else { -1.0 };
                let vt = eval.kin.map_or(0.0, |k| k.slip_velocity);
                e[Friction as usize] = dir * vt + SLIP_HYSTERESIS;
            }
        }
        let tau_c = self.params.frame_coulomb;
        match modes.frame {
            FrameMode::Free(dir) if dir != 0.0 => e[Frame as usize] = dir * qd[0] + FRAME_HYSTERESIS,
            FrameMode::Stuck => e[Frame as usize] = tau_c - frame_torque.abs(),
            _ => {}
        }
        if self.rolling_lever != 0.0 && modes.contact != ContactMode::Flight {
            e[Spin as usize] = if modes.spin != 0.0 {
                modes.spin * qd[3] + SPIN_HYSTERESIS
            } else {
                self.params.rolling_resistance_rate - qd[3].abs()
            };
        }
        e
    }

    /// Moves the ball centre along the normal onto the offset curve (zero gap); returns the
    /// contact kinematics there.
    #[inline(always)]
    pub fn project_position(&self, q: &mut Coords, qd: &Coords, hint: f64) -> Kinematics {
        let (s, c) = q[2].sin_cos();
        let (x, y) = (q[1] * s, q[1] * c);
        let closest = self.outline.closest_point_near(x, y, hint);
        let (gap, n) = (closest.distance - self.radius, closest.frame.normal);
        let centre = [x - gap * n[0], y - gap * n[1]];
        q[1] = centre[0].hypot(centre[1]);
        q[2] += wrap_angle(centre[0].atan2(centre[1]) - q[2]);
        // moved along the normal, the centre keeps its closest outline point
        Kinematics::with_closest(ClosestPoint { distance: self.radius, ..closest }, self.radius, q, qd)
    }

    /// Puts a contact state back on the constraint manifold: the centre onto the offset curve,
    /// then the constrained velocity components (normal; and slip, when rolling) removed in
    /// the metric of the mass matrix. Returns the closest outline point (`None` in flight).
    #[inline(always)]
    pub fn project(&self, q: &mut Coords, qd: &mut Coords, modes: Modes, hint: f64) -> Option<ClosestPoint> {
        if modes.contact == ContactMode::Flight {
            return None;
        }
        let k = self.project_position(q, qd, hint);
        let mob = self.mobility(q, modes.frame);
        let mn = mob.apply(&k.w_n);
        if modes.contact == ContactMode::Stick {
            let mt = mob.apply(&k.w_t);
            let (a, b, d) = (k.w_n.dot(&mn), k.w_n.dot(&mt), k.w_t.dot(&mt));
            let det = a * d - b * b;
            let ln = (d * k.gap_rate - b * k.slip_velocity) / det;
            let lt = (a * k.slip_velocity - b * k.gap_rate) / det;
            *qd -= mn * ln + mt * lt;
        } else {
            *qd -= mn * (k.gap_rate / k.w_n.dot(&mn));
        }
        Some(k.closest)
    }

    /// Contact mode of a ball touching the plate with zero normal velocity: `slip_velocity`
    /// [m/s] decides between rolling and slipping; rolling must fit the friction cone and both
    /// need a pushing normal force, else the ball flies.
    pub fn classify_contact(&self, q: &Coords, qd: &Coords, frame: FrameMode, drive: &Drive, hint: f64) -> ContactMode {
        let k = Kinematics::new(&self.outline, self.radius, q, qd, hint);
        let slip = |dir: f64| {
            let modes = Modes { contact: ContactMode::Slip(dir), frame, spin: self.spin_sign(qd) };
            let e = self.evaluate(q, qd, modes, drive, hint);
            if e.forces.consistent && e.forces.normal_force < 0.0 {
                ContactMode::Flight
            } else {
                ContactMode::Slip(dir)
            }
        };
        if k.slip_velocity.abs() > SLIP_HYSTERESIS {
            return slip(k.slip_velocity.signum());
        }
        let e =
            self.evaluate(q, qd, Modes { contact: ContactMode::Stick, frame, spin: self.spin_sign(qd) }, drive, hint);
        let f = e.forces;
        if f.normal_force < 0.0 {
            ContactMode::Flight
        } else if f.friction_force.abs() <= self.mu_static * f.normal_force {
            ContactMode::Stick
        } else {
            slip(-f.friction_force.signum())
        }
    }

    /// Bearing mode of a frame in torque drive: moving, or at rest and held if the torque
    /// needed to hold it fits the stiction limit.
    pub fn classify_frame(&self, q: &Coords, qd: &Coords, contact: ContactMode, drive: &Drive, hint: f64) -> FrameMode {
        let p = &self.params;
        if p.frame_drive == FrameDrive::Velocity {
            return FrameMode::Driven;
        }
        if p.frame_coulomb == 0.0 {
            return FrameMode::Free(0.0);
        }
        if qd[0] != 0.0 {
            return FrameMode::Free(qd[0].signum());
        }
        let e = self.evaluate(q, qd, Modes { contact, frame: FrameMode::Stuck, spin: self.spin_sign(qd) }, drive, hint);
        let holding = self.frame_torque(q, qd, FrameMode::Stuck, drive, &e.accel);
        if holding.abs() <= p.frame_coulomb {
            FrameMode::Stuck
        } else {
            FrameMode::Free(-holding.signum())
        }
    }

    /// The spin mode of a spinning ball: the sign of its relative spin (0 at rest or without
    /// Coulomb rolling resistance).
    #[inline(always)]
    fn spin_sign(&self, qd: &Coords) -> f64 {
        if self.rolling_lever == 0.0 || qd[3] == 0.0 {
            0.0
        } else {
            qd[3].signum()
        }
    }

    /// Spin mode of a ball in modes `modes` (their spin ignored) at `(q, qd)`: the sign of its
    /// relative spin; where that is zero, the direction in which it starts to spin against the
    /// resistance, or 0 when the resistance holds it. 0 in flight.
    pub fn classify_spin(&self, q: &Coords, qd: &Coords, modes: Modes, drive: &Drive, hint: f64) -> f64 {
        if modes.contact == ContactMode::Flight {
            return 0.0;
        }
        let sign = self.spin_sign(qd);
        if sign != 0.0 || self.rolling_lever == 0.0 {
            return sign;
        }
        [1.0, -1.0]
            .into_iter()
            .find(|&dir| self.starts_spinning(q, qd, Modes { spin: dir, ..modes }, drive, hint))
            .unwrap_or(0.0)
    }

    /// Whether a ball at `(q, qd)` in `modes` spins up in the direction of `modes.spin` against
    /// the resistance that opposes it.
    pub fn starts_spinning(&self, q: &Coords, qd: &Coords, modes: Modes, drive: &Drive, hint: f64) -> bool {
        modes.spin * self.evaluate(q, qd, modes, drive, hint).accel[3] > 0.0
    }

    /// Whether a free frame turning at `rate` [rad/s] stops within [`FRAME_STOP_TIME`] under its
    /// Coulomb friction alone.
    pub fn stops_at_once(&self, rate: f64) -> bool {
        let p = &self.params;
        p.frame_coulomb > 0.0 && rate.abs() * p.frame_inertia <= p.frame_coulomb * FRAME_STOP_TIME
    }

    /// Resolves an impact at a state with zero gap and closing normal velocity: applies the
    /// impulse to `qd` and returns whether the ball was captured (plastic impact, stays in
    /// contact) rather than bouncing off, and whether the impulse fell back to the frictionless
    /// one.
    pub fn impact(&self, q: &Coords, qd: &mut Coords, frame: FrameMode, hint: f64) -> (bool, bool) {
        let p = &self.params;
        let k = Kinematics::new(&self.outline, self.radius, q, qd, hint);
        let mob = self.mobility(q, if frame == FrameMode::Driven { frame } else { FrameMode::Free(0.0) });
        let rebound = -p.restitution * k.gap_rate;
        let e = if rebound >= p.capture_speed { p.restitution } else { 0.0 };
        let imp = contact::impact(&k, &mob, e, self.mu_static, self.mu_kinetic);
        *qd += imp.dv;
        (e == 0.0, imp.frictionless_fallback)
    }
}
