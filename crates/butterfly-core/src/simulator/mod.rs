//! The simulator: state, the event-driven step, and the quantities users read off it.

use crate::contact::Kinematics;
use crate::dynamics::{self, Coords, FrameMotion};
use crate::error::Error;
use crate::flight;
use crate::geometry::{rotate, ClosestPoint, Plate};
use crate::hybrid::{
    first_event, ContactMode, Drive, Eval, EventKind, EventSlot, Events, FrameMode, Model, Modes, EVENT_KINDS,
    EVENT_SLOTS,
};
use crate::integrator::{dopri5, locate_event, END_ERROR_WEIGHT};
use crate::params::{FrameDrive, Params};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

mod event_search;
mod linearize;
mod transitions;
use event_search::{margin_limit, Bracket, Hidden};
pub use event_search::{FLIGHT_DEPTH, MIN_EVENT_STEP};
pub use linearize::{Linearization, StateVector};

/// `set_state` treats a gap within this [m] as contact (and projects it away).
pub const CONTACT_TOLERANCE: f64 = 1e-9;
/// `set_state` treats a normal speed within this [m/s] at contact as resting contact.
pub const CONTACT_SPEED_TOLERANCE: f64 = 1e-9;
/// Largest ball-centre distance from the axis `set_state` accepts [m].
pub const MAX_CENTRE_DISTANCE: f64 = 1e5;
/// Largest magnitude of an angle `set_state` accepts [rad].
pub const MAX_ANGLE: f64 = 1e6;
/// Largest magnitude of a rate `set_state` accepts [rad/s or m/s].
pub const MAX_RATE: f64 = 1e4;
/// Largest motor torque a command may ask for in torque drive [N m].
pub const MAX_TORQUE: f64 = 10.0;
/// Longest duration of one call to `step` [s].
pub const MAX_DURATION: f64 = 1e3;
/// Most events one call to `step` may contain before it is refused as non-terminating.
pub const MAX_EVENTS_PER_STEP: usize = 10_000;
/// Sub-steps one call to `step` may take beyond 100 per `time_step` of its duration before it
/// is refused (a step size collapsed by the error control or the friction-stiffness bound).
pub const EXTRA_SUBSTEPS_PER_STEP: u64 = 100_000;

/// Time [s] to which a spin reversal alone is located: misplaced by that, the rolling
/// resistance's couple acts the wrong way for at most that long.
pub const SPIN_EVENT_TOLERANCE: f64 = 1e-7;

/// An event located in time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Simulated time of the event [s].
    pub time: f64,
    /// What happened.
    pub kind: EventKind,
    /// Coordinates at the event (after any impulse).
    pub q: Coords,
    /// Rates at the event (after any impulse).
    pub qd: Coords,
}

/// A state at the end of an integrator step, with what was computed there.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct Point {
    q: Coords,
    qd: Coords,
    eval: Eval,
    frame_torque: f64,
    flight: Option<Kinematics>,
    events: Events,
    hint: f64,
}

/// What one attempt at a sub-step did (returned as it is, not in a `Result`, which would move
/// the bracket's points once more per sub-step).
#[allow(clippy::large_enum_variant)] // returned by value, once per sub-step: no allocation
enum SubStep {
    /// Nothing advanced: an event was handled at the start, or the length was refused.
    Retry,
    /// The sub-step of this length [s] was accepted.
    Advanced(f64),
    /// An event lies inside the sub-step from the current point, within the bracket.
    Event(Bracket),
    /// The simulation cannot go on.
    Failed(Error),
}

/// Event-driven simulator of the Butterfly robot's unconstrained polar model.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Simulator {
    model: Model,
    modes: Modes,
    time: f64,
    drive: Drive,
    point: Point,
    counts: [u64; EVENT_KINDS],
    events: Vec<Event>,
    /// Length of the next contact sub-step proposed by the error control [s].
    next_step: f64,
}

impl Simulator {
    /// A simulator with validated parameters and outline, the ball at rest in the waist
    /// (`varphi = 0`) and the frame at `theta = 0`.
    pub fn new(params: Params, outline: Plate) -> Result<Self, Error> {
        Self::with_outline(params, Arc::new(outline))
    }

    /// [`Simulator::new`] on an outline shared with other simulators.
    pub fn with_outline(params: Params, outline: Arc<Plate>) -> Result<Self, Error> {
        params.validate()?;
        let radius = params.effective_radius();
        outline.check_ball_fits(radius).map_err(|m| Error::parameter_msg("plate", &m))?;
        let groove = params.groove_factor();
        let model = Model {
            mu_static: params.friction_static * groove,
            mu_kinetic: params.friction_kinetic * groove,
            rolling_lever: params.rolling_resistance * groove,
            params,
            outline,
            radius,
        };
        let drive = Drive { torque: 0.0, alpha: 0.0 };
        let zero = Coords::zeros();
        let modes = Modes { contact: ContactMode::Flight, frame: FrameMode::Free(0.0), spin: 0.0 };
        let eval = model.evaluate(&zero, &zero, modes, &drive, 0.0);
        let point = Point {
            q: zero,
            qd: zero,
            eval,
            frame_torque: 0.0,
            flight: None,
            events: [f64::INFINITY; EVENT_SLOTS],
            hint: 0.0,
        };
        let next_step = model.params.time_step;
        let mut sim = Simulator {
            model,
            modes,
            time: 0.0,
            drive,
            point,
            counts: [0; EVENT_KINDS],
            events: Vec::new(),
            next_step,
        };
        let (q, qd) = sim.rest_state(0.0, 0.0);
        sim.set_state(q, qd)?;
        Ok(sim)
    }

    /// Checks a simulator restored from bytes: valid parameters, finite state, time and step.
    pub(crate) fn check_restored(&self) -> Result<(), Error> {
        self.model.params.validate()?;
        let (q, qd) = (&self.point.q, &self.point.qd);
        let finite = q.iter().chain(qd.iter()).chain([&self.time, &self.next_step]).all(|x| x.is_finite());
        if !finite || q[1] <= 0.0 || self.next_step <= 0.0 {
            return Err(Error::InvalidState(format!(
                "restored simulator has q = {:?}, qd = {:?}, time {}, step {}",
                q.as_slice(),
                qd.as_slice(),
                self.time,
                self.next_step
            )));
        }
        Ok(())
    }

    /// The model (parameters, outline, derived constants).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Ball at rest in contact with its centre at angle `varphi` [rad], frame at `theta` [rad]
    /// and at rest: `(q, q')`.
    pub fn rest_state(&self, varphi: f64, theta: f64) -> (Coords, Coords) {
        let m = &self.model;
        let phi = m.outline.contact_angle(varphi, m.radius);
        let (rc, _) = m.outline.center_of_ball(phi, m.radius);
        (Coords::new(theta, rc, varphi, 0.0), Coords::zeros())
    }

    /// Ball rolling in contact with its centre at `varphi` [rad] moving at `varphi_rate`
    /// [rad/s] relative to the plate, frame at `theta` [rad] turning at `theta_rate` [rad/s]:
    /// `(q, q')` with `R_c'` from the centre curve and `psi'` from the no-slip condition.
    pub fn rolling_state(&self, varphi: f64, theta: f64, varphi_rate: f64, theta_rate: f64) -> (Coords, Coords) {
        let m = &self.model;
        let (q, _) = self.rest_state(varphi, theta);
        let phi = m.outline.contact_angle(varphi, m.radius);
        let f = m.outline.frame(phi);
        // centre velocity is along tau at (1 + R kappa)|P'| phi_p'; its angular part fixes phi_p'
        let c = [f.point[0] + m.radius * f.normal[0], f.point[1] + m.radius * f.normal[1]];
        let scale = (1.0 + m.radius * f.curvature) * f.speed;
        let dc = [scale * f.tangent[0], scale * f.tangent[1]];
        let dvarphi_dphi = (c[1] * dc[0] - c[0] * dc[1]) / (q[1] * q[1]);
        let dphi = varphi_rate / dvarphi_dphi;
        let drc = (c[0] * dc[0] + c[1] * dc[1]) / q[1] * dphi;
        let dpsi = -scale * dphi / m.radius;
        (q, Coords::new(theta_rate, drc, varphi_rate, dpsi))
    }

    /// Sets the state `q = (theta, R_c, varphi, psi)`, `q'`, and works out the modes: a gap
    /// within 1e-9 m is contact (projected to zero), a closing normal speed there is an impact
    /// resolved at once; a slip speed within 1e-12 m/s is rolling.
    pub fn set_state(&mut self, q: Coords, qd: Coords) -> Result<(), Error> {
        if q.iter().chain(qd.iter()).any(|x| !x.is_finite()) {
            return Err(Error::InvalidState(format!(
                "q and qd must be finite, got q = {:?}, qd = {:?}",
                q.as_slice(),
                qd.as_slice()
            )));
        }
        if !(q[1] > 0.0 && q[1] <= MAX_CENTRE_DISTANCE) {
            return Err(Error::InvalidState(format!(
                "R_c = q[1] must be in (0, {MAX_CENTRE_DISTANCE}] m, got {}",
                q[1]
            )));
        }
        if [q[0], q[2], q[3]].iter().any(|a| a.abs() > MAX_ANGLE) || qd.iter().any(|r| r.abs() > MAX_RATE) {
            return Err(Error::InvalidState(format!(
                "angles must be within +-{MAX_ANGLE:.0e} rad and rates within +-{MAX_RATE:.0e} rad/s or m/s, got q = {:?}, qd = {:?}",
                q.as_slice(),
                qd.as_slice()
            )));
        }
        let m = &self.model;
        let k = Kinematics::new_global(&m.outline, m.radius, &q, &qd);
        if k.gap < -CONTACT_TOLERANCE {
            return Err(Error::InvalidState(format!(
                "the ball penetrates the plate: gap {:.3e} m < -{CONTACT_TOLERANCE:.0e} m at contact angle {:.4} rad",
                k.gap, k.closest.phi
            )));
        }
        let (mut q, mut qd) = (q, qd);
        let mut hint = k.closest.phi;
        self.drive = Drive { torque: 0.0, alpha: 0.0 };
        self.next_step = m.params.time_step;
        self.events.clear();
        let mut frame = match m.params.frame_drive {
            FrameDrive::Velocity => FrameMode::Driven,
            FrameDrive::Torque => FrameMode::Free(0.0),
        };
        let mut contact = ContactMode::Flight;
        if k.gap <= CONTACT_TOLERANCE {
            let k = m.project_position(&mut q, &qd, hint);
            hint = k.closest.phi;
            if k.gap_rate < -CONTACT_SPEED_TOLERANCE {
                self.modes = Modes { contact, frame, spin: 0.0 };
                self.point.q = q;
                self.point.qd = qd;
                self.point.hint = hint;
                self.impact();
                return Ok(());
            }
            if k.gap_rate <= CONTACT_SPEED_TOLERANCE {
                hint = m
                    .project(&mut q, &mut qd, Modes { contact: ContactMode::Slip(1.0), frame, spin: 0.0 }, hint)
                    .map_or(hint, |c| c.phi);
                contact = m.classify_contact(&q, &qd, frame, &self.drive, hint);
            }
        }
        frame = m.classify_frame(&q, &qd, contact, &self.drive, hint);
        let spin = m.classify_spin(&q, &qd, Modes { contact, frame, spin: 0.0 }, &self.drive, hint);
        self.modes = Modes { contact, frame, spin };
        let known = m.project(&mut q, &mut qd, self.modes, hint);
        self.point = self.point_at(q, qd, hint, known);
        Ok(())
    }

    /// The state `(q, q')`.
    pub fn state(&self) -> (Coords, Coords) {
        (self.point.q, self.point.qd)
    }

    /// Advances the simulation by `duration` [s] under `command`: motor torque [N m] in torque
    /// drive, frame angular velocity [rad/s] reached at the end of the step in velocity drive.
    pub fn step(&mut self, command: f64, duration: f64) -> Result<(), Error> {
        let velocity_drive = self.model.params.frame_drive == FrameDrive::Velocity;
        let (limit, unit) = if velocity_drive { (MAX_RATE, "rad/s") } else { (MAX_TORQUE, "N m") };
        if !command.is_finite() || command.abs() > limit {
            return Err(Error::parameter("command", command, &format!("finite and within +-{limit} {unit}")));
        }
        if !(duration > 0.0 && duration <= MAX_DURATION) {
            return Err(Error::parameter("duration", duration, &format!("> 0 s and <= {MAX_DURATION} s")));
        }
        self.set_drive(if velocity_drive {
            Drive { torque: 0.0, alpha: (command - self.point.qd[0]) / duration }
        } else {
            Drive { torque: command, alpha: 0.0 }
        });
        self.events.clear();
        let t0 = self.time;
        let h_max = self.model.params.time_step;
        let mut elapsed = 0.0;
        let max_substeps = EXTRA_SUBSTEPS_PER_STEP.saturating_add((100.0 * (duration / h_max).ceil()) as u64);
        let mut substeps = 0u64;
        while elapsed < duration {
            substeps += 1;
            if substeps > max_substeps {
                return Err(Error::Simulation(format!(
                    "more than {max_substeps} sub-steps in one step at t = {:.6} s (mode {:?}, sub-step {:.3e} s)",
                    self.time,
                    self.modes,
                    self.step_limit()
                )));
            }
            let remaining = duration - elapsed;
            match self.sub_step(remaining) {
                SubStep::Retry => continue,
                SubStep::Failed(error) => return Err(error),
                SubStep::Advanced(h) => {
                    elapsed = if h == remaining { duration } else { elapsed + h };
                    self.time = t0 + elapsed;
                }
                SubStep::Event(bracket) => {
                    let (tau, at, slot) = self.locate(&self.point, &bracket);
                    self.point = at;
                    elapsed += tau;
                    self.time = t0 + elapsed;
                    self.record_limit()?;
                    self.transition(slot);
                }
            }
        }
        self.time = t0 + duration;
        if velocity_drive {
            self.point.qd[0] = command;
            self.reevaluate();
        }
        Ok(())
    }

    /// One sub-step of at most `remaining` [s] in the current modes: an event already due at the
    /// start is handled at once; else the sub-step is tried, its length controlled, and its end
    /// accepted when no event lies inside it.
    fn sub_step(&mut self, remaining: f64) -> SubStep {
        // a new command can put the start itself past an event (a torque that breaks the
        // friction cone or pulls the ball off): the event happens at once
        let now = self.point.events;
        if let Some(slot) = first_event(&now, |s| now[s as usize] < 0.0) {
            if let Err(error) = self.record_limit() {
                return SubStep::Failed(error);
            }
            self.transition(slot);
            return SubStep::Retry;
        }
        let h_mode = self.step_limit();
        let h_max = self.model.params.time_step;
        let mut h = remaining.min(h_mode);
        if remaining - h < 0.01 * h_mode {
            h = remaining;
        }
        let (end, error, stages) = self.trial(&self.point, h);
        if end.q.iter().chain(end.qd.iter()).any(|x| !x.is_finite()) {
            return SubStep::Failed(Error::Simulation(format!(
                "the state became non-finite at t = {:.6} s in mode {:?}",
                self.time, self.modes
            )));
        }
        let bracket = if self.modes.contact == ContactMode::Flight {
            self.flight_event(&self.point, &end, h)
        } else {
            let mut next = h * step_factor(error);
            if error > 1.0 {
                self.next_step = next;
                return SubStep::Retry;
            }
            if h < h_mode {
                // shortened to land on the end of the call: keep the length it had
                next = next.max(h_mode);
            }
            self.next_step = next.min(h_max);
            match self.contact_event(&self.point, &end, &stages, h) {
                Hidden::Reject(limit) => {
                    self.next_step = limit;
                    return SubStep::Retry;
                }
                Hidden::At(bracket) => Some(bracket),
                Hidden::None => {
                    self.next_step = self.next_step.min(margin_limit(&self.point.events, &end.events, h));
                    None
                }
            }
        };
        match bracket {
            Some(b) => SubStep::Event(b),
            None => {
                self.point = end;
                SubStep::Advanced(h)
            }
        }
    }

    /// The event inside `b`, a bracket of a sub-step from `start`: its time into the sub-step
    /// (to `event_tolerance`, on the side where it has happened), the point there and the slot
    /// that fired.
    fn locate(&self, start: &Point, b: &Bracket) -> (f64, Point, EventSlot) {
        let passed = b.at_hi.events;
        let triggered = |p: &Point| {
            EventSlot::ALL
                .into_iter()
                .filter(|&s| passed[s as usize] < 0.0)
                .map(|s| p.events[s as usize])
                .fold(f64::INFINITY, f64::min)
        };
        // a spin reversal alone changes only the sign of a couple: located to SPIN_EVENT_TOLERANCE
        let spin_only = EventSlot::ALL.into_iter().all(|s| (passed[s as usize] < 0.0) == (s == EventSlot::Spin));
        let tolerance = if spin_only {
            self.model.params.event_tolerance.max(SPIN_EVENT_TOLERANCE)
        } else {
            self.model.params.event_tolerance
        };
        // the located end is the last trial point where the event had happened: kept, not solved again
        let mut last = None;
        let offset = locate_event(triggered(&b.at_lo), triggered(&b.at_hi), b.hi - b.lo, tolerance, |t| {
            let (p, _, _) = self.trial(start, b.lo + t);
            let value = triggered(&p);
            if value < 0.0 {
                last = Some((t, p));
            }
            value
        });
        let tau = b.lo + offset;
        let at = match last {
            Some((t, p)) if t == offset => p,
            _ => self.trial(start, tau).0,
        };
        let slot = first_event(&at.events, |s| passed[s as usize] < 0.0).unwrap_or(EventSlot::Normal);
        (tau, at, slot)
    }

    /// The point at `(q, qd)`, its closest outline point searched from `hint` unless `known`.
    #[inline(always)]
    fn point_at(&self, q: Coords, qd: Coords, hint: f64, known: Option<ClosestPoint>) -> Point {
        let m = &self.model;
        let eval = match known {
            Some(c) => m.evaluate_known(&q, &qd, self.modes, &self.drive, c),
            None => m.evaluate(&q, &qd, self.modes, &self.drive, hint),
        };
        let (flight, hint) = match eval.kin {
            Some(k) => (None, k.closest.phi),
            None => {
                let k = m.flight_kinematics(&q, &qd, hint);
                (Some(k), k.closest.phi)
            }
        };
        let frame_torque = m.frame_torque(&q, &qd, self.modes.frame, &self.drive, &eval.accel);
        let events = m.events(&qd, self.modes, &eval, frame_torque, flight.as_ref());
        Point { q, qd, eval, frame_torque, flight, events, hint }
    }

    /// Sets the drive of a call and evaluates the current point under it. A point in contact was
    /// evaluated under the last drive at its closest point, so under the same drive it is kept;
    /// a point in flight is evaluated again, its closest point searched from its own contact
    /// angle (which can move it by round-off).
    fn set_drive(&mut self, drive: Drive) {
        let same = drive.same_as(&self.drive) && self.point.eval.kin.is_some();
        self.drive = drive;
        if !same {
            self.reevaluate();
        }
    }

    /// Evaluates the current point again under the current drive (its closest point stays).
    fn reevaluate(&mut self) {
        let p = &self.point;
        self.point = self.point_at(p.q, p.qd, p.hint, p.eval.kin.map(|k| k.closest));
    }

    /// Longest next sub-step [s]: `time_step` in flight (solved exactly, whatever contact needed
    /// before); in contact also the error control's proposal, and while slipping the stability
    /// bound of kinetic friction, which feeds back on itself through the normal force at a rate
    /// of about `mu kappa |c'|` [1/s].
    fn step_limit(&self) -> f64 {
        let h_max = self.model.params.time_step;
        if self.modes.contact == ContactMode::Flight {
            return h_max;
        }
        let (q, qd) = (&self.point.q, &self.point.qd);
        let mut limit = h_max.min(self.next_step);
        if let ContactMode::Slip(_) = self.modes.contact {
            let m = &self.model;
            let (kmin, kmax) = m.outline.curvature_range();
            let kappa = kmax.max(-kmin).max(1.0 / (m.outline.radius_range().0 + m.radius));
            let speed = qd[1].hypot(q[1] * qd[2]) + m.radius * qd[3].abs() + 1e-3;
            limit = limit.min(0.25 / (m.mu_kinetic * kappa * speed));
        }
        limit
    }

    /// The state `h` [s] after `start` in the current modes, with its local error relative to
    /// the tolerance and the event functions at the method's stages at `STAGE_TIMES` h: in
    /// contact one Dormand-Prince step projected onto the constraint manifold, in flight the
    /// exact solution (error 0, no stages).
    fn trial(&self, start: &Point, h: f64) -> (Point, f64, [Events; 4]) {
        let mut stages = [[f64::INFINITY; EVENT_SLOTS]; 4];
        if h == 0.0 {
            return (*start, 0.0, stages);
        }
        let m = &self.model;
        let (modes, drive, hint) = (self.modes, &self.drive, start.hint);
        if modes.contact == ContactMode::Flight {
            let law = m.flight_law(modes.frame, drive);
            let (q, qd) = flight::propagate(&start.q, &start.qd, h, m.params.gravity, law);
            return (self.point_at(q, qd, hint, None), 0.0, stages);
        }
        // the contact angle, integrated along with the state, is each stage's contact point;
        // the end point's projection searches the closest point from it
        let rate = start.eval.kin.map_or(0.0, |k| k.contact_angle_rate);
        let (sh, ch) = start.eval.kin.map_or_else(
            || hint.sin_cos(),
            |k| {
                let p = k.closest.frame.point;
                let r = p[0].hypot(p[1]);
                (p[0] / r, p[1] / r)
            },
        );
        let mut stage = 0;
        let (step, phi) = dopri5(&start.q, &start.qd, &start.eval.accel, (hint, rate), h, |_, q, qd, phi| {
            let e = m.evaluate_along(q, qd, modes, drive, phi, rotate(sh, ch, phi - hint));
            if stage < stages.len() {
                let torque = m.frame_torque(q, qd, modes.frame, drive, &e.accel);
                stages[stage] = m.events(qd, modes, &e, torque, None);
            }
            stage += 1;
            (e.accel, e.kin.map_or(0.0, |k| k.contact_angle_rate))
        });
        let (mut q, mut qd) = (step.q, step.qd);
        let known = m.project(&mut q, &mut qd, modes, phi);
        let end = self.point_at(q, qd, hint, known);
        let error_q = step.error_q + end.qd * (h * END_ERROR_WEIGHT);
        let error_v = step.error_v + end.eval.accel * (h * END_ERROR_WEIGHT);
        let tolerance = m.params.tolerance;
        let error = (0..4)
            .map(|i| {
                let rate_scale = tolerance * (1.0 + start.qd[i].abs().max(end.qd[i].abs()));
                (error_q[i].abs() / tolerance).max(error_v[i].abs() / rate_scale)
            })
            .fold(0.0, f64::max);
        (end, error, stages)
    }

    /// Accelerations `q''` at the current state in the current modes, under the last command.
    pub fn accelerations(&self) -> Coords {
        self.point.eval.accel
    }

    /// Sets the simulated time back to 0 s (event counts are kept).
    pub fn reset_time(&mut self) {
        self.time = 0.0;
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Contact and frame modes.
    pub fn modes(&self) -> Modes {
        self.modes
    }

    fn kinematics(&self) -> Kinematics {
        self.point.eval.kin.or(self.point.flight).expect("a point has contact or flight kinematics")
    }

    /// Signed gap between ball and plate [m] (0 in contact, to round-off).
    pub fn gap(&self) -> f64 {
        self.kinematics().gap
    }

    /// Contact angle `phi_p` of the outline point closest to the ball centre [rad].
    pub fn contact_angle(&self) -> f64 {
        self.point.hint
    }

    /// In-plane normal force `lambda_n` on the ball [N] (0 in flight); the two plate edges
    /// together push with `lambda_n R_b / R`. Under the last command given.
    pub fn normal_force(&self) -> f64 {
        self.point.eval.forces.normal_force
    }

    /// Friction force `lambda_t` on the ball along the tangent `tau` [N] (0 in flight).
    pub fn friction_force(&self) -> f64 {
        self.point.eval.forces.friction_force
    }

    /// Slip velocity `v_t` [m/s] of the ball's material point at the closest outline point,
    /// relative to the plate, along `tau` (0 while rolling, to round-off).
    pub fn slip_velocity(&self) -> f64 {
        self.kinematics().slip_velocity
    }

    /// Stuck frame: bearing torque holding it; velocity drive: motor torque; free frame: bearing
    /// friction torque [N m].
    pub fn frame_torque(&self) -> f64 {
        self.point.frame_torque
    }

    /// Kinetic plus potential energy of ball and frame [J] (potential zero at axis height).
    pub fn energy(&self) -> f64 {
        let (p, q, qd) = (&self.model.params, &self.point.q, &self.point.qd);
        dynamics::kinetic_energy(p, q, qd) + dynamics::potential_energy(p, q)
    }

    /// Accelerations `q''` of the unconstrained model (no contact, free frame, no bearing
    /// friction) under motor torque `torque` [N m].
    pub fn free_accelerations(&self, q: &Coords, qd: &Coords, torque: f64) -> Coords {
        dynamics::free_accelerations(&self.model.params, q, qd, FrameMotion::Free, torque)
    }

    /// How many events of `kind` happened since construction.
    pub fn count(&self, kind: EventKind) -> u64 {
        self.counts[kind as usize]
    }

    /// The events of the last call to `step` (or of `set_state`, which clears them), in time order.
    pub fn events(&self) -> &[Event] {
        &self.events
    }
}

/// Factor on the step length after a step whose error relative to the tolerance was `error`:
/// the usual fifth-root rule with safety factor 0.9, kept within [0.2, 5].
fn step_factor(error: f64) -> f64 {
    if error == 0.0 {
        return 5.0;
    }
    (0.9 * error.powf(-0.2)).clamp(0.2, 5.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A call under the drive of the call before keeps the evaluation of a point in contact: the
    /// same step as one that evaluates the point again, bit for bit, along runs that roll, slip
    /// and fly, in both drives.
    #[test]
    fn a_repeated_drive_steps_as_a_new_one() {
        for drive in [FrameDrive::Torque, FrameDrive::Velocity] {
            let params =
                Params { frame_drive: drive, friction_static: 0.2, friction_kinetic: 0.15, ..Params::default() };
            let mut sim = Simulator::new(params, Plate::robot()).unwrap();
            let mut modes = Vec::new();
            for run in 0..6 {
                let (q, qd) = sim.rolling_state(0.4 * run as f64, 0.0, 3.0 + run as f64, 0.5);
                sim.set_state(q, qd).unwrap();
                let command = if drive == FrameDrive::Torque { 0.03 * run as f64 } else { 4.0 * run as f64 };
                for _ in 0..100 {
                    sim.step(command, 0.01).unwrap();
                    let mut fresh = sim.clone();
                    fresh.drive = Drive { torque: f64::NAN, alpha: f64::NAN };
                    sim.step(command, 0.01).unwrap();
                    fresh.step(command, 0.01).unwrap();
                    assert_eq!(sim.state(), fresh.state());
                    assert_eq!(sim.accelerations(), fresh.accelerations());
                    modes.push(sim.modes().contact);
                }
            }
            for mode in [ContactMode::Stick, ContactMode::Flight] {
                assert!(modes.contains(&mode), "{drive:?}: no {mode:?} in {modes:?}");
            }
            assert!(modes.iter().any(|m| matches!(m, ContactMode::Slip(_))), "{drive:?}: no slip");
        }
    }
}
