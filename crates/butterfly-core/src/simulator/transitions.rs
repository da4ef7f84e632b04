//! The mode state machine: what happens at each event (an impact, a lift-off, a slip's start,
//! stop or reversal, the frame's stop or release, the spin's reversal under rolling resistance,
//! an inconsistent slipping contact), the new modes and the event records. The event functions
//! that fire it and the classification of a state's modes are the model's ([`crate::hybrid`]);
//! the step that locates the events is in the parent module.

use super::{Event, Simulator, MAX_EVENTS_PER_STEP};
use crate::contact;
use crate::dynamics::{self, Coords, FrameMotion};
use crate::error::Error;
use crate::hybrid::{ContactMode, EventKind, EventSlot, FrameMode, Modes};

impl Simulator {
    /// Refuses a step whose events reach `MAX_EVENTS_PER_STEP` (a Zeno run).
    pub(super) fn record_limit(&self) -> Result<(), Error> {
        if self.events.len() >= MAX_EVENTS_PER_STEP {
            return Err(Error::Simulation(format!(
                "more than {MAX_EVENTS_PER_STEP} events within one step at t = {:.6} s (mode {:?})",
                self.time, self.modes
            )));
        }
        Ok(())
    }

    pub(super) fn record(&mut self, kind: EventKind, q: Coords, qd: Coords) {
        self.counts[kind as usize] += 1;
        self.events.push(Event { time: self.time, kind, q, qd });
    }

    /// Handles the event of `slot` at the current point.
    pub(super) fn transition(&mut self, slot: EventSlot) {
        let (mut q, mut qd, hint) = (self.point.q, self.point.qd, self.point.hint);
        let m = &self.model;
        match (slot, self.modes.contact) {
            (EventSlot::Normal, ContactMode::Flight) => return self.impact(),
            (EventSlot::Normal, ContactMode::Slip(_)) if !self.point.eval.forces.consistent => {
                let k = m.project_position(&mut q, &qd, hint);
                let mob = dynamics::Mobility::new(&m.params, &q, FrameMotion::Free);
                qd += contact::impact(&k, &mob, 0.0, f64::INFINITY, m.mu_kinetic).dv;
                self.modes.contact = m.classify_contact(&q, &qd, self.modes.frame, &self.drive, hint);
                self.modes.spin = m.classify_spin(&q, &qd, self.modes, &self.drive, hint);
                self.record(EventKind::Inconsistent, q, qd);
            }
            (EventSlot::Normal, _) => {
                self.modes.contact = ContactMode::Flight;
                self.record(EventKind::LiftOff, q, qd);
            }
            (EventSlot::Friction, ContactMode::Stick) => {
                self.modes.contact = ContactMode::Slip(-self.point.eval.forces.friction_force.signum());
                self.record(EventKind::SlipStart, q, qd);
            }
            (EventSlot::Friction, ContactMode::Slip(dir)) => {
                let stick = Modes { contact: ContactMode::Stick, ..self.modes };
                let hint = m.project(&mut q, &mut qd, stick, hint).map_or(hint, |c| c.phi);
                let next = m.classify_contact(&q, &qd, self.modes.frame, &self.drive, hint);
                self.modes.contact = next;
                match next {
                    ContactMode::Stick => self.record(EventKind::StickStart, q, qd),
                    ContactMode::Slip(d) if d != dir => self.record(EventKind::SlipReversal, q, qd),
                    ContactMode::Flight => self.record(EventKind::LiftOff, q, qd),
                    ContactMode::Slip(_) => {}
                }
            }
            (EventSlot::Spin, _) => {
                self.modes.spin = if self.modes.spin == 0.0 {
                    qd[3].signum()
                } else {
                    let turned = Modes { spin: -self.modes.spin, ..self.modes };
                    if m.starts_spinning(&q, &qd, turned, &self.drive, hint) {
                        turned.spin
                    } else {
                        0.0
                    }
                };
            }
            // (the friction slot is +inf in flight: it never fires there)
            (EventSlot::Frame, _) | (EventSlot::Friction, ContactMode::Flight) => {
                let was_stuck = self.modes.frame == FrameMode::Stuck;
                if let FrameMode::Free(_) = self.modes.frame {
                    qd[0] = 0.0;
                }
                self.modes.frame = if was_stuck {
                    FrameMode::Free(-self.point.frame_torque.signum())
                } else {
                    m.classify_frame(&q, &qd, self.modes.contact, &self.drive, hint)
                };
                match (was_stuck, self.modes.frame) {
                    (true, _) => self.record(EventKind::FrameRelease, q, qd),
                    (false, FrameMode::Stuck) => self.record(EventKind::FrameStick, q, qd),
                    _ => {}
                }
            }
        }
        let known = self.model.project(&mut q, &mut qd, self.modes, hint);
        self.point = self.point_at(q, qd, hint, known);
    }

    /// Impact at the current point: restitution or capture, then the modes after it.
    pub(super) fn impact(&mut self) {
        let (mut q, mut qd, hint) = (self.point.q, self.point.qd, self.point.hint);
        let m = &self.model;
        let hint = m.project_position(&mut q, &qd, hint).closest.phi;
        let (captured, frictionless) = m.impact(&q, &mut qd, self.modes.frame, hint);
        let mut contact = ContactMode::Flight;
        if captured {
            if self.modes.frame != FrameMode::Driven && m.stops_at_once(qd[0]) {
                qd[0] = 0.0;
            }
            let normal = Modes { contact: ContactMode::Slip(1.0), ..self.modes };
            let hint = m.project(&mut q, &mut qd, normal, hint).map_or(hint, |c| c.phi);
            contact = m.classify_contact(&q, &qd, self.modes.frame, &self.drive, hint);
        }
        let frame = if self.modes.frame == FrameMode::Driven {
            FrameMode::Driven
        } else {
            m.classify_frame(&q, &qd, contact, &self.drive, hint)
        };
        let spin = m.classify_spin(&q, &qd, Modes { contact, frame, spin: 0.0 }, &self.drive, hint);
        self.modes = Modes { contact, frame, spin };
        self.record(EventKind::Impact, q, qd);
        if frictionless {
            self.record(EventKind::FrictionlessImpact, q, qd);
        }
        let known = self.model.project(&mut q, &mut qd, self.modes, hint);
        self.point = self.point_at(q, qd, hint, known);
    }
}
