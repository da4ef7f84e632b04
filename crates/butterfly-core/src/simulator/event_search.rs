//! Events that begin and end inside one sub-step: the bounded-minimum search of the gap along
//! the exact flight, and the checks of a contact sub-step's event functions beyond its end
//! point (margin over rate, the method's stages).

use super::{Point, Simulator};
use crate::contact::Kinematics;
use crate::dynamics::Coords;
use crate::flight::{self, FrameLaw, RelativeBounds};
use crate::hybrid::{touch_event, EventSlot, Events};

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
    /// when a lower bound of the gap over it (from the gap and its first two derivatives at both
    /// ends and [`GapBounds`]) stays above `-FLIGHT_DEPTH`, else it is halved. `None` when the
    /// whole sub-step is certified; else the first interval whose end has touched, with
    /// everything before it certified and the gap decreasing along it (so one root lies inside).
    fn first_touch(&self, start: &Point, end: &Point, h: f64) -> Option<Bracket> {
        let law = self.model.flight_law(self.modes.frame, &self.drive);
        let bounds = self.gap_bounds(start, h, law);
        // the search solves the flight and its gap only (the closest point searched from the
        // start's contact angle, as for a sub-step's end); the points of the bracket it returns
        // are solved whole, as the sub-step's ends are
        let gap_at = |t: f64| self.flight_gap(start, law, t);
        let ends = [start, end].map(|p| p.flight.map(|k| FlightGap::new(k, &p.eval.accel)));
        let (lo, hi) = self.touch_between(&gap_at, (0.0, ends[0]?), (h, ends[1]?), &bounds, 0)?;
        let at = |t: f64| if t == h { *end } else { self.trial(start, t).0 };
        Some(Bracket { lo, at_lo: if lo == 0.0 { *start } else { at(lo) }, hi, at_hi: at(hi) })
    }

    /// The gap `t` [s] into a flight from `start` under `law`, its closest point searched from
    /// the start's contact angle.
    fn flight_gap(&self, start: &Point, law: FrameLaw, t: f64) -> FlightGap {
        let m = &self.model;
        let (q, qd) = flight::propagate(&start.q, &start.qd, t, m.params.gravity, law);
        let accel = m.evaluate(&q, &qd, self.modes, &self.drive, start.hint).accel;
        FlightGap::new(m.flight_kinematics(&q, &qd, start.hint), &accel)
    }

    /// Bounds of the gap's motion over a flight sub-step of `h` [s] from `start` under `law`.
    fn gap_bounds(&self, start: &Point, h: f64, law: FrameLaw) -> GapBounds {
        let m = &self.model;
        let RelativeBounds { speed, accel, jerk } =
            flight::relative_bounds(&start.q, &start.qd, h, m.params.gravity, law);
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
        let convex = kmax.max(0.0).min(1.0 / m.radius);
        // in the band the level sets of the distance have curvature kappa / (1 + rho kappa), at
        // most `level` in magnitude, changing along them at kappa_s / (1 + rho kappa)^3, where
        // 1 / (1 + rho kappa) <= 1 + (band + R) concave on concave parts and 1 on convex ones
        let level = convex.max(concave);
        let level_rate = m.outline.curvature_rate() * (1.0 + (band + m.radius) * concave).powi(3);
        GapBounds {
            speed,
            band,
            curvature_below: accel + speed * speed * concave,
            curvature_above: accel + speed * speed * convex,
            jerk: jerk + 3.0 * level * speed * accel + (3.0 * level * level + level_rate) * speed.powi(3),
        }
    }

    /// [`Simulator::first_touch`] between times `ta` and `tb` [s] into the sub-step with the
    /// gaps `a`, `b` there: the first bracket `(lo, hi)` [s] of a touch.
    fn touch_between(
        &self,
        gap_at: &impl Fn(f64) -> FlightGap,
        (ta, a): (f64, FlightGap),
        (tb, b): (f64, FlightGap),
        bounds: &GapBounds,
        depth: u32,
    ) -> Option<(f64, f64)> {
        const MAX_DEPTH: u32 = 64;
        let touched = touch_event(&b.kin) < 0.0;
        if !touched && bounds.certify(tb - ta, &a, &b) {
            return None;
        }
        let narrow = tb - ta <= self.model.params.event_tolerance || depth >= MAX_DEPTH;
        if touched && (narrow || bounds.decreasing(tb - ta, &a.kin, &b.kin)) {
            return Some((ta, tb));
        }
        if narrow {
            return None;
        }
        let tm = 0.5 * (ta + tb);
        let mid = gap_at(tm);
        self.touch_between(gap_at, (ta, a), (tm, mid), bounds, depth + 1)
            .or_else(|| self.touch_between(gap_at, (tm, mid), (tb, b), bounds, depth + 1))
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

/// A solved point of a flight: its contact kinematics and the gap's acceleration.
#[derive(Clone, Copy)]
struct FlightGap {
    kin: Kinematics,
    /// `g''` [m/s^2].
    accel: f64,
}

impl FlightGap {
    /// The gap at kinematics `kin` of a ball with accelerations `accel`.
    fn new(kin: Kinematics, accel: &Coords) -> Self {
        FlightGap { kin, accel: kin.w_n.dot(accel) + kin.bias_n }
    }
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
    /// `|g'''| <= jerk` in the band [m/s^3]: with `u`, `a`, `j` the centre's relative speed,
    /// acceleration and jerk, `g''' = n.j + 3 k (t.u)(t.a) - 3 k^2 (t.u)^2 (n.u) + k_s (t.u)^3`
    /// for level-set curvature `k` and its rate `k_s` along the level set.
    jerk: f64,
}

impl GapBounds {
    /// Whether the gap provably stays above `-FLIGHT_DEPTH` over an interval of `w` [s] between
    /// the points `a` and `b`. Everywhere the gap is 1-Lipschitz in the centre, so
    /// `g >= g_a - speed t` and `g >= g_b - speed (w - t)`. Inside the band the parabolas
    /// `g_a + g_a' t - G t^2 / 2` and `g_b - g_b' (w - t) - G (w - t)^2 / 2` are lower bounds
    /// too, and the lowest point of the larger of two such parabolas is at an end or where they
    /// cross (their difference is linear in t). So are the cubics from the ends' Taylor terms
    /// to second order less `jerk |t|^3 / 6`, which certify the early part of a flight that
    /// lifted off with `g = g' = g'' = 0`, where the parabolas would need intervals of
    /// microseconds; they certify only where they keep the gap above `+FLIGHT_DEPTH`, where no
    /// solved point inside could show a touch, so that the search returns the bracket it would
    /// return without them (the same trajectories bit for bit).
    fn certify(&self, w: f64, a: &FlightGap, b: &FlightGap) -> bool {
        let (ga, ra, gb, rb) = (a.kin.gap, a.kin.gap_rate, b.kin.gap, b.kin.gap_rate);
        let lower = 0.5 * (ga + gb - self.speed * w);
        if lower > -FLIGHT_DEPTH {
            return true;
        }
        if 0.5 * (ga + gb + self.speed * w) > self.band {
            return false;
        }
        let g = self.curvature_below;
        let slope = rb - ra + g * w;
        if slope > 0.0 {
            let cross = (ga - gb + rb * w + 0.5 * g * w * w) / slope;
            let at_cross = if cross > 0.0 && cross < w { ga + ra * cross - 0.5 * g * cross * cross } else { ga };
            if ga.min(gb).min(at_cross) > -FLIGHT_DEPTH {
                return true;
            }
        }
        let cubic = |g0: f64, r0: f64, a0: f64| cubic_min(g0, r0, 0.5 * a0, self.jerk / 6.0, w);
        cubic(ga, ra, a.accel).max(cubic(gb, -rb, b.accel)) > FLIGHT_DEPTH
    }

    /// Whether the gap provably decreases over an interval of `w` [s] starting at `a`.
    fn decreasing(&self, w: f64, a: &Kinematics, b: &Kinematics) -> bool {
        0.5 * (a.gap + b.gap + self.speed * w) <= self.band && a.gap_rate + self.curvature_above * w < 0.0
    }
}

/// Smallest value of `c0 + c1 t + c2 t^2 - c3 t^3` (`c3 > 0`) on `[0, w]`: at an end or at the
/// local minimum, the smaller root of the derivative.
fn cubic_min(c0: f64, c1: f64, c2: f64, c3: f64, w: f64) -> f64 {
    let p = |t: f64| c0 + t * (c1 + t * (c2 - t * c3));
    let mut lowest = p(0.0).min(p(w));
    let disc = c2 * c2 + 3.0 * c3 * c1;
    if disc >= 0.0 {
        let t = (c2 - disc.sqrt()) / (3.0 * c3);
        if t > 0.0 && t < w {
            lowest = lowest.min(p(t));
        }
    }
    lowest
}

/// Times of the Dormand-Prince stages whose event functions [`Simulator::trial`] returns, as
/// fractions of the sub-step.
const STAGE_TIMES: [f64; 4] = [0.2, 0.3, 0.8, 8.0 / 9.0];

/// Longest sub-step [s] in which no event function of `events` falling at `rates` [per s] can
/// dip below zero and come back: 1.5 times its margin over its rate (a function that turns back
/// up falls more slowly than its start rate, and a quadratic dip lasts beyond twice that),
/// at least `MIN_EVENT_STEP`.
fn rate_limit(events: &Events, rates: &Events) -> f64 {
    let limit = (0..events.len())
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::{ContactMode, Drive};
    use crate::params::{FrameDrive, Params};
    use crate::Plate;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn cubic_min_is_the_smallest_value_on_the_interval() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..2000 {
            let c: [f64; 4] =
                std::array::from_fn(
                    |i| if i == 3 { rng.random_range(0.01..10.0) } else { rng.random_range(-5.0..5.0) },
                );
            let w = rng.random_range(0.01..3.0);
            let p = |t: f64| c[0] + c[1] * t + c[2] * t * t - c[3] * t * t * t;
            let sampled = (0..=20_000).map(|i| p(w * i as f64 / 20_000.0)).fold(f64::INFINITY, f64::min);
            let lowest = cubic_min(c[0], c[1], c[2], c[3], w);
            assert!(lowest <= sampled + 1e-12 && lowest > sampled - 1e-6, "{c:?} on [0, {w}]: {lowest} vs {sampled}");
        }
    }

    /// Throws skimming the robot's plate (lobes and waist, frame still and turning under a
    /// torque): along the exact flight the gap's acceleration is the one the search uses, and
    /// the gap's second and third derivatives (central differences) stay within the bounds.
    #[test]
    fn gap_derivatives_stay_within_the_search_bounds_along_skimming_flights() {
        let params = Params { frame_drive: FrameDrive::Torque, ..Params::default() };
        let mut sim = Simulator::new(params, Plate::robot()).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut checked = 0;
        for _ in 0..40 {
            let (mut q, _) = sim.rest_state(rng.random_range(-3.2..3.2), rng.random_range(-1.0..1.0));
            q[1] += rng.random_range(1e-5..2e-3);
            let qd = Coords::new(
                rng.random_range(-8.0..8.0),
                rng.random_range(-0.5..0.5),
                rng.random_range(-10.0..10.0),
                0.0,
            );
            sim.set_state(q, qd).unwrap();
            if sim.modes.contact != ContactMode::Flight {
                continue;
            }
            sim.drive = Drive { torque: rng.random_range(-0.1..0.1), alpha: 0.0 };
            sim.reevaluate();
            let h = 0.01;
            let law = sim.model.flight_law(sim.modes.frame, &sim.drive);
            let start = sim.point;
            let bounds = sim.gap_bounds(&start, h, law);
            let gap = |t: f64| sim.flight_gap(&start, law, t);
            let dt = 2e-5;
            for i in 2..498 {
                let t = h * i as f64 / 500.0;
                let g: Vec<f64> = (-2..=2).map(|k| gap(t + k as f64 * dt).kin.gap).collect();
                if g.iter().any(|&x| !(0.0..=bounds.band).contains(&x)) {
                    continue;
                }
                let accel = (g[3] - 2.0 * g[2] + g[1]) / (dt * dt);
                let jerk = (g[4] - 2.0 * g[3] + 2.0 * g[1] - g[0]) / (2.0 * dt * dt * dt);
                let exact = gap(t).accel;
                assert!(
                    (accel - exact).abs() < 1e-4 * (1.0 + exact.abs()),
                    "g'' {exact} vs differences {accel} at {t}"
                );
                assert!(
                    -bounds.curvature_below <= exact && exact <= bounds.curvature_above,
                    "g'' {exact} out of bounds"
                );
                assert!(jerk.abs() <= bounds.jerk, "third derivative {jerk} above its bound {}", bounds.jerk);
                checked += 1;
            }
        }
        assert!(checked > 5000, "only {checked} points near the plate");
    }
}
