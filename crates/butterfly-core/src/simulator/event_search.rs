//! Events that begin and end inside one sub-step: the bounded-minimum search of the gap along
//! the exact flight, and the checks of a contact sub-step's event functions beyond its end
//! point (margin over rate, the method's stages).

use super::{Point, Simulator};
use crate::contact::Kinematics;
use crate::flight;
use crate::hybrid::{EventSlot, Events};

/// Deepest touch of the plate [m] the flight search may leave unseen: between the points it
/// accepts, the gap provably stays above `-FLIGHT_DEPTH`.
pub const FLIGHT_DEPTH: f64 = 1e-12;
/// Shortest sub-step [s] the margin-over-rate bound of the contact event functions imposes.
pub const MIN_EVENT_STEP: f64 = 1e-6;

impl Simulator {
    /// The first event of a flight sub-step of length `h` from `start` to `end`: the first touch
    /// of the plate (searched by [`Simulator::first_touch`]) or the frame's stop, whose rate is
    /// monotone in flight so that the end tells.
    pub(super) fn flight_event(&self, start: &Point, end: &Point, h: f64) -> Option<Bracket> {
        let frame_passed = |p: &Point| p.events[EventSlot::Frame as usize] < 0.0;
        match self.first_touch(start, end, h) {
            Some(b) if frame_passed(&b.at_lo) => Some(Bracket { lo: 0.0, at_lo: *start, hi: b.lo, at_hi: b.at_lo }),
            Some(b) => Some(b),
            None if frame_passed(end) => Some(Bracket { lo: 0.0, at_lo: *start, hi: h, at_hi: *end }),
            None => None,
        }
    }

    /// The first touch of the plate within a flight sub-step of length `h`, by a bounded-minimum
    /// search on the exact flight solution: an interval between two solved points is certified
    /// when a lower bound of the gap over it (from the gap and its rate at both ends and
    /// [`GapBounds`]) stays above `-FLIGHT_DEPTH`, else it is halved. `None` when the whole
    /// sub-step is certified; else the first interval whose end has touched, with everything
    /// before it certified and the gap decreasing along it (so one root lies inside).
    fn first_touch(&self, start: &Point, end: &Point, h: f64) -> Option<Bracket> {
        let m = &self.model;
        let law = m.flight_law(self.modes.frame, &self.drive);
        let (speed, accel) = flight::relative_bounds(&start.q, &start.v, h, m.params.gravity, law);
        let (band, mut concave) = m.flight_band();
        // the closest points over the step lie within rho + 2 speed h of the start's centre (the
        // centre moves at most speed h, its distance to the outline with it): with no concave
        // part of the outline there, the gap's curvature term is never negative
        let (s, c) = start.q[2].sin_cos();
        let rho = start.flight.map_or(f64::INFINITY, |k| k.gap + m.radius);
        if concave > 0.0 && !m.outline.concave_within(start.q[1] * s, start.q[1] * c, rho + 2.0 * speed * h) {
            concave = 0.0;
        }
        let (_, kmax) = m.outline.curvature_range();
        let bounds = GapBounds {
            speed,
            band,
            curvature_below: accel + speed * speed * concave,
            curvature_above: accel + speed * speed * kmax.max(0.0).min(1.0 / m.radius),
        };
        self.touch_between(start, (0.0, start), (h, end), &bounds, 0)
    }

    fn touch_between(
        &self,
        start: &Point,
        (ta, a): (f64, &Point),
        (tb, b): (f64, &Point),
        bounds: &GapBounds,
        depth: u32,
    ) -> Option<Bracket> {
        const MAX_DEPTH: u32 = 64;
        let (ka, kb) = (a.flight.as_ref()?, b.flight.as_ref()?);
        let touched = b.events[EventSlot::Normal as usize] < 0.0;
        if !touched && bounds.certify(tb - ta, ka, kb) {
            return None;
        }
        let narrow = tb - ta <= self.model.params.event_tolerance || depth >= MAX_DEPTH;
        if touched && (narrow || bounds.decreasing(tb - ta, ka, kb)) {
            return Some(Bracket { lo: ta, at_lo: *a, hi: tb, at_hi: *b });
        }
        if narrow {
            return None;
        }
        let tm = 0.5 * (ta + tb);
        let (mid, _, _) = self.trial(start, tm);
        self.touch_between(start, (ta, a), (tm, &mid), bounds, depth + 1)
            .or_else(|| self.touch_between(start, (tm, &mid), (tb, b), bounds, depth + 1))
    }

    /// Events of an accepted contact sub-step whose end shows none: a sub-step too long for the
    /// margin of an event function over its rate at the start is rejected (a function that
    /// dips below zero and comes back inside one sub-step must first fall by its margin, which
    /// at the start rate takes at least `margin / |rate|`); an event function negative at one of
    /// the method's stages is checked on the solution at that time.
    pub(super) fn contact_event(&self, start: &Point, end: &Point, stages: &[Events; 4], h: f64) -> Hidden {
        if end.events.iter().any(|&e| e < 0.0) {
            return Hidden::At(Bracket { lo: 0.0, at_lo: *start, hi: h, at_hi: *end });
        }
        // the rate at the start from the start and the stages at 0.2 h and 0.3 h (exact for quadratics)
        let rates = std::array::from_fn(|i| {
            (-25.0 / 3.0 * start.events[i] + 15.0 * stages[0][i] - 20.0 / 3.0 * stages[1][i]) / h
        });
        let limit = rate_limit(&start.events, &rates);
        if h > 1.2 * limit {
            return Hidden::Reject(limit);
        }
        let Some(stage) = stages.iter().position(|e| e.iter().any(|&x| x < 0.0)) else {
            return Hidden::None;
        };
        let t = STAGE_TIMES[stage] * h;
        let (at, _, _) = self.trial(start, t);
        if at.events.iter().any(|&e| e < 0.0) {
            Hidden::At(Bracket { lo: 0.0, at_lo: *start, hi: t, at_hi: at })
        } else {
            Hidden::None
        }
    }
}

/// Where an event lies inside a sub-step: at `lo` [s] into it its event function is not yet
/// negative, at `hi` [s] it is; `at_lo`, `at_hi` are the solved points there.
pub(super) struct Bracket {
    pub(super) lo: f64,
    pub(super) at_lo: Point,
    pub(super) hi: f64,
    pub(super) at_hi: Point,
}

/// What the checks of a contact sub-step found beyond its end point.
#[allow(clippy::large_enum_variant)] // returned by value, once per sub-step: no allocation
pub(super) enum Hidden {
    /// Nothing: accept the sub-step.
    None,
    /// An event inside it.
    At(Bracket),
    /// Too long for an event function's margin over its rate: retry with this length [s].
    Reject(f64),
}

/// Bounds of the gap's motion over one flight sub-step.
struct GapBounds {
    /// Largest speed of the ball centre relative to the plate [m/s]; the gap changes no faster.
    speed: f64,
    /// Gap [m] below which the gap is smooth and its curvature bounds below hold.
    band: f64,
    /// `g'' >= -curvature_below` in the band [m/s^2].
    curvature_below: f64,
    /// `g'' <= curvature_above` in the band [m/s^2].
    curvature_above: f64,
}

impl GapBounds {
    /// Whether the gap provably stays above `-FLIGHT_DEPTH` over an interval of `w` [s] with the
    /// kinematics `a` and `b` at its ends. Everywhere the gap is 1-Lipschitz in the centre, so
    /// `g >= g_a - speed t` and `g >= g_b - speed (w - t)`; inside the band the parabolas
    /// `g_a + g_a' t - G t^2 / 2` and `g_b - g_b' (w - t) - G (w - t)^2 / 2` are lower bounds
    /// too, and the lowest point of the larger of two such parabolas is at an end or where they
    /// cross (their difference is linear in t).
    fn certify(&self, w: f64, a: &Kinematics, b: &Kinematics) -> bool {
        let (ga, ra, gb, rb) = (a.gap, a.gap_rate, b.gap, b.gap_rate);
        let mut lower = 0.5 * (ga + gb - self.speed * w);
        if 0.5 * (ga + gb + self.speed * w) <= self.band {
            let g = self.curvature_below;
            let slope = rb - ra + g * w;
            if slope > 0.0 {
                let cross = (ga - gb + rb * w + 0.5 * g * w * w) / slope;
                let at_cross = if cross > 0.0 && cross < w { ga + ra * cross - 0.5 * g * cross * cross } else { ga };
                lower = lower.max(ga.min(gb).min(at_cross));
            }
        }
        lower > -FLIGHT_DEPTH
    }

    /// Whether the gap provably decreases over an interval of `w` [s] starting at `a`.
    fn decreasing(&self, w: f64, a: &Kinematics, b: &Kinematics) -> bool {
        0.5 * (a.gap + b.gap + self.speed * w) <= self.band && a.gap_rate + self.curvature_above * w < 0.0
    }
}

/// Times of the Dormand-Prince stages whose event functions [`Simulator::trial`] returns, as
/// fractions of the sub-step.
const STAGE_TIMES: [f64; 4] = [0.2, 0.3, 0.8, 8.0 / 9.0];

/// Longest sub-step [s] in which no event function of `events` falling at `rates` [per s] can
/// dip below zero and come back: 1.5 times its margin over its rate (a function that turns back
/// up falls more slowly than its start rate, and a quadratic dip lasts beyond twice that),
/// at least `MIN_EVENT_STEP`.
fn rate_limit(events: &Events, rates: &Events) -> f64 {
    let limit = (0..3)
        .filter(|&i| events[i].is_finite() && events[i] > 0.0 && rates[i] < 0.0)
        .map(|i| -1.5 * events[i] / rates[i])
        .fold(f64::INFINITY, f64::min);
    limit.max(MIN_EVENT_STEP)
}

/// [`rate_limit`] for the next sub-step after one of `h` [s] from `start` to `end`, the rates
/// from their secants (for a function turning back up, at least its rate at the end).
pub(super) fn margin_limit(start: &Events, end: &Events, h: f64) -> f64 {
    let rates = std::array::from_fn(|i| (end[i] - start[i]) / h);
    rate_limit(end, &rates)
}
