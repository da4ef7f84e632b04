//! Plate outlines in polar form `delta(phi_p)` and their differential geometry.
//!
//! Angles are measured in the plate frame from the plate's y axis towards its x axis, so the
//! outline point is `P(phi_p) = delta(phi_p) (sin phi_p, cos phi_p)` and increasing `phi_p`
//! traverses the outline clockwise. The outward normal is `n = k x tau`.

use crate::error::Error;
use std::f64::consts::PI;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

/// Smallest polar radius an outline may have anywhere [m].
pub const MIN_RADIUS: f64 = 1e-3;
/// Largest polar radius an outline may have anywhere [m].
pub const MAX_RADIUS: f64 = 1e4;

/// Factor on the sampled bound of the curvature's rate ([`Plate::curvature_rate`]).
pub const CURVATURE_RATE_MARGIN: f64 = 1.25;

/// Number of outline samples used to validate an outline and to seed global searches.
pub(crate) const SAMPLES: usize = 1024;
/// Number of those samples (every fourth) whose normal rays give the sampled outer reach.
const REACH_SAMPLES: usize = 256;
/// Neighbouring samples of the reach searched as one block.
const REACH_BLOCK: usize = 16;
/// Neighbouring samples of the global closest-point search passed over as one block.
pub(crate) const SAMPLE_BLOCK: usize = 16;

/// A closed plate outline given by its polar radius `delta(phi_p)` [m].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// `delta = sum_k cos[k] cos(k phi_p) + sin[k] sin(k phi_p)` [m]; `sin[0]` is ignored.
    Fourier {
        /// Cosine coefficients [m], index = harmonic number.
        cos: Vec<f64>,
        /// Sine coefficients [m], index = harmonic number.
        sin: Vec<f64>,
    },
    /// Centred ellipse with semi-axis `semi_x` along the plate's x axis, `semi_y` along y [m].
    Ellipse {
        /// Semi-axis along the plate x axis [m].
        semi_x: f64,
        /// Semi-axis along the plate y axis [m].
        semi_y: f64,
    },
}

/// Radius and its first two derivatives with respect to `phi_p` at one angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radius {
    /// `delta` [m].
    pub r: f64,
    /// `d delta / d phi_p` [m/rad].
    pub dr: f64,
    /// `d^2 delta / d phi_p^2` [m/rad^2].
    pub ddr: f64,
}

impl Radius {
    /// Signed curvature of the polar curve here [1/m].
    #[inline]
    pub fn curvature(&self) -> f64 {
        self.curvature_with(1.0 / (self.r * self.r + self.dr * self.dr).sqrt())
    }

    /// The outline's frame at the angle whose `(sin phi_p, cos phi_p)` are `(s, c)` and whose
    /// radius this is.
    #[inline(always)]
    pub(crate) fn frame(self, s: f64, c: f64) -> Frame {
        let Radius { r, dr, ddr } = self;
        let point = [r * s, r * c];
        let dpoint = [dr * s + r * c, dr * c - r * s];
        let ddpoint = [(ddr - r) * s + 2.0 * dr * c, (ddr - r) * c - 2.0 * dr * s];
        let speed = (r * r + dr * dr).sqrt();
        let inv = 1.0 / speed;
        let tangent = [dpoint[0] * inv, dpoint[1] * inv];
        let normal = [-tangent[1], tangent[0]];
        let curvature = self.curvature_with(inv);
        Frame { point, dpoint, ddpoint, tangent, normal, curvature, speed }
    }

    /// [`Radius::curvature`] given `1 / |P'|`.
    #[inline]
    fn curvature_with(&self, inv_speed: f64) -> f64 {
        let Radius { r, dr, ddr } = *self;
        (r * r + 2.0 * dr * dr - r * ddr) * (inv_speed * inv_speed * inv_speed)
    }
}

/// Plate point, tangent and normal at one contact angle, in the plate frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Plate point `P(phi_p)` [m].
    pub point: [f64; 2],
    /// `dP/dphi_p` [m/rad].
    pub dpoint: [f64; 2],
    /// `d^2P/dphi_p^2` [m/rad^2].
    pub ddpoint: [f64; 2],
    /// Unit tangent `tau`, pointing the way `phi_p` increases (clockwise).
    pub tangent: [f64; 2],
    /// Outward unit normal `n = k x tau`.
    pub normal: [f64; 2],
    /// Signed curvature [1/m], positive where the outline is convex seen from outside.
    pub curvature: f64,
    /// Speed of the outline parametrisation `|dP/dphi_p|` [m/rad].
    pub speed: f64,
}

/// A validated plate outline: its shape and samples of it used by global searches. Serialized
/// as its shape, rebuilt and checked again when deserialized.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "Shape", into = "Shape")]
pub struct Plate {
    shape: Shape,
    /// `(phi_p, x, y)` at `SAMPLES` equally spaced angles on `[0, 2 pi)`.
    samples: Vec<[f64; 3]>,
    /// Bounding box `[x_min, x_max, y_min, y_max]` [m] of each `SAMPLE_BLOCK` neighbouring samples.
    sample_boxes: Vec<[f64; 4]>,
    min_radius: f64,
    max_radius: f64,
    min_curvature: f64,
    max_curvature: f64,
    /// Bound of the curvature's rate along the outline `|d kappa / d s_p|` [1/m^2].
    curvature_rate: f64,
    /// Computed at its first use (only flight near the plate needs it).
    outer_reach: OnceLock<f64>,
    /// `(x, y)` [m] of the samples where the curvature is negative, and of their neighbours.
    concave_samples: Vec<[f64; 2]>,
    /// Half the longest chord between neighbouring samples [m]: every outline point lies within
    /// it of a sample.
    sample_spacing: f64,
    /// The first ball radius [m] that `check_ball_fits` accepted: a drawn plate is checked
    /// once where it is drawn and again by the simulator that takes it.
    #[serde(skip)]
    pub(crate) fitting_radius: OnceLock<f64>,
}

/// The robot's plate, `delta = a - b cos(2 phi_p)`: its `a` [m] (docs/physics.md section 1).
pub const BUTTERFLY_A: f64 = 0.1095;
/// The robot's plate: its `b` [m].
pub const BUTTERFLY_B: f64 = 0.0405;
/// Cosine coefficients [m] of the outline measured on a real robot:
/// 0.1148 - 0.04023 cos 2p - 0.001535 cos 4p + 0.001152 cos 6p + 0.0008215 cos 8p.
pub const MEASURED_COS: [f64; 9] = [0.1148, 0.0, -0.04023, 0.0, -0.001535, 0.0, 0.001152, 0.0, 0.0008215];

impl Plate {
    /// The robot's own plate: [`Plate::butterfly`] with [`BUTTERFLY_A`] and [`BUTTERFLY_B`].
    pub fn robot() -> Self {
        Self::butterfly(BUTTERFLY_A, BUTTERFLY_B).expect("the robot's plate is a valid outline")
    }

    /// The outline measured on a real robot ([`MEASURED_COS`]).
    pub fn measured() -> Self {
        Self::fourier(MEASURED_COS.to_vec(), vec![]).expect("the measured plate is a valid outline")
    }

    /// A butterfly outline `delta = a - b cos(2 phi_p)` [m] (the robot's: [`Plate::robot`]).
    pub fn butterfly(a: f64, b: f64) -> Result<Self, Error> {
        check_finite("a", a)?;
        check_finite("b", b)?;
        Self::new(Shape::Fourier { cos: vec![a, 0.0, -b], sin: vec![0.0; 3] })
    }

    /// A circle of radius `radius` [m] centred on the axis.
    pub fn circle(radius: f64) -> Result<Self, Error> {
        check_finite("radius", radius)?;
        Self::new(Shape::Fourier { cos: vec![radius], sin: vec![0.0] })
    }

    /// A centred ellipse with semi-axes `semi_x` (plate x) and `semi_y` (plate y) [m].
    pub fn ellipse(semi_x: f64, semi_y: f64) -> Result<Self, Error> {
        for (name, v) in [("semi_x", semi_x), ("semi_y", semi_y)] {
            check_finite(name, v)?;
            if v <= 0.0 {
                return Err(Error::parameter(name, v, "> 0 m"));
            }
        }
        Self::new(Shape::Ellipse { semi_x, semi_y })
    }

    /// A Fourier-series outline `delta = sum_k cos[k] cos(k phi) + sin[k] sin(k phi)` [m].
    pub fn fourier(cos: Vec<f64>, sin: Vec<f64>) -> Result<Self, Error> {
        Self::new(Self::fourier_shape(cos, sin)?)
    }

    /// [`Plate::fourier`] for a ball of effective radius `radius` [m]: `None` unless the
    /// outline is valid and the ball fits it ([`Plate::check_ball_fits`]). The fit and the
    /// outer reach, which a drawn plate always needs, are worked out from the radii the samples
    /// were made of: one evaluation of the series per sample instead of two, and a quarter.
    pub(crate) fn fourier_for_ball(cos: Vec<f64>, sin: Vec<f64>, radius: f64) -> Option<Self> {
        let (outline, radii) = Self::sampled(Self::fourier_shape(cos, sin).ok()?).ok()?;
        let angles = sample_angles();
        let frame = |i: usize| radii[i].frame(angles[i][1], angles[i][2]);
        outline.check_fit(radius, (0..SAMPLES).map(|i| (angles[i][0], frame(i)))).ok()?;
        let reach = outline.reach_of((0..SAMPLES).step_by(SAMPLES / REACH_SAMPLES).map(frame));
        let _ = outline.outer_reach.set(reach);
        Some(outline)
    }

    /// The validated shape of [`Plate::fourier`].
    fn fourier_shape(cos: Vec<f64>, sin: Vec<f64>) -> Result<Shape, Error> {
        if cos.is_empty() {
            return Err(Error::parameter_msg("cos", "needs at least the constant term cos[0]"));
        }
        if cos.len() > 64 || sin.len() > 64 {
            return Err(Error::parameter_msg("cos/sin", "at most 64 harmonics are supported"));
        }
        for (k, &v) in cos.iter().chain(sin.iter()).enumerate() {
            if !v.is_finite() {
                return Err(Error::parameter_msg("cos/sin", &format!("coefficient {k} is {v}, must be finite")));
            }
        }
        let n = cos.len().max(sin.len());
        let mut cos = cos;
        let mut sin = sin;
        cos.resize(n, 0.0);
        sin.resize(n, 0.0);
        sin[0] = 0.0;
        Ok(Shape::Fourier { cos, sin })
    }

    fn new(shape: Shape) -> Result<Self, Error> {
        Self::sampled(shape).map(|(outline, _)| outline)
    }

    /// The outline of `shape` and its radius at each sample angle.
    fn sampled(shape: Shape) -> Result<(Self, Vec<Radius>), Error> {
        let mut outline = Plate {
            shape,
            samples: Vec::with_capacity(SAMPLES),
            sample_boxes: Vec::with_capacity(SAMPLES / SAMPLE_BLOCK),
            min_radius: f64::INFINITY,
            max_radius: f64::NEG_INFINITY,
            min_curvature: f64::INFINITY,
            max_curvature: f64::NEG_INFINITY,
            curvature_rate: 0.0,
            outer_reach: OnceLock::new(),
            concave_samples: Vec::new(),
            sample_spacing: 0.0,
            fitting_radius: OnceLock::new(),
        };
        // one evaluation per sample serves the samples, the radius range and the curvature's
        let mut kappa = Vec::with_capacity(SAMPLES);
        let radii = outline.sample_radii();
        for (&[phi, sin, cos], &rad) in sample_angles().iter().zip(&radii) {
            if rad.r.is_nan() || rad.r <= 0.0 {
                return Err(Error::parameter_msg(
                    "plate",
                    &format!("outline radius must be > 0 m everywhere, is {:.6e} m at phi_p = {phi:.4} rad", rad.r),
                ));
            }
            outline.min_radius = outline.min_radius.min(rad.r);
            outline.max_radius = outline.max_radius.max(rad.r);
            outline.samples.push([phi, rad.r * sin, rad.r * cos]);
            kappa.push(rad.curvature());
        }
        if outline.min_radius < MIN_RADIUS || outline.max_radius > MAX_RADIUS {
            return Err(Error::parameter_msg(
                "plate",
                &format!(
                    "outline radius must stay within [{MIN_RADIUS}, {MAX_RADIUS}] m, spans [{:.6e}, {:.6e}] m",
                    outline.min_radius, outline.max_radius
                ),
            ));
        }
        let (lo, hi) = outline.curvature_extrema(&kappa);
        outline.min_curvature = lo;
        outline.max_curvature = hi;
        let samples = &outline.samples;
        let mut rate = 0.0f64;
        for i in 0..SAMPLES {
            let (before, next) = ((i + SAMPLES - 1) % SAMPLES, (i + 1) % SAMPLES);
            if kappa[before].min(kappa[i]).min(kappa[next]) < 0.0 {
                outline.concave_samples.push([samples[i][1], samples[i][2]]);
            }
            let chord = (samples[next][1] - samples[i][1]).hypot(samples[next][2] - samples[i][2]);
            outline.sample_spacing = outline.sample_spacing.max(0.5 * chord);
            rate = rate.max((kappa[next] - kappa[i]).abs() / chord);
        }
        outline.curvature_rate = CURVATURE_RATE_MARGIN * rate;
        outline.sample_boxes = outline
            .samples
            .chunks(SAMPLE_BLOCK)
            .map(|block| bounding_box(block.iter().map(|s| (s[1], s[2]))))
            .collect();
        Ok((outline, radii))
    }

    /// The outline's shape description.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// Smallest and largest polar radius over the outline [m] (sampled at 1024 angles).
    pub fn radius_range(&self) -> (f64, f64) {
        (self.min_radius, self.max_radius)
    }

    /// Most negative (most concave) and largest curvature over the outline [1/m].
    pub fn curvature_range(&self) -> (f64, f64) {
        (self.min_curvature, self.max_curvature)
    }

    /// Bound of `|d kappa / d s_p|` [1/m^2], the curvature's rate along the outline's arc length:
    /// the largest difference quotient between neighbouring samples (each the rate somewhere
    /// between them, the chord being shorter than the arc) with a margin of
    /// [`CURVATURE_RATE_MARGIN`] for the peaks between samples (the 1024 samples resolve
    /// outlines of tens of harmonics, as for [`Plate::curvature_range`]).
    pub fn curvature_rate(&self) -> f64 {
        self.curvature_rate
    }

    /// Outer reach [m]: within this distance outside the outline every point has one closest
    /// outline point, so the distance to the outline is smooth there. The smaller of the
    /// tightest concave radius of curvature and the reach of 256 outline samples (each
    /// sample's outward normal ray up to where another sample becomes as close).
    pub fn outer_reach(&self) -> f64 {
        *self.outer_reach.get_or_init(|| {
            let frames = sample_angles().iter().step_by(SAMPLES / REACH_SAMPLES);
            self.reach_of(frames.map(|&[_, s, c]| self.frame_sin_cos(s, c)))
        })
    }

    /// [`Plate::outer_reach`] from the frames at the reach's samples.
    fn reach_of(&self, frames: impl Iterator<Item = Frame>) -> f64 {
        let kmin = self.min_curvature;
        sampled_reach(frames, if kmin < 0.0 { -1.0 / kmin } else { f64::INFINITY })
    }

    /// Whether a concave part of the outline may lie within `distance` [m] of the point
    /// `(x, y)` in the plate frame: a sample where the curvature is negative, or next to one,
    /// lies within `distance` plus the sample spacing (the curvature is trusted between
    /// samples, as for [`Plate::curvature_range`]).
    pub fn concave_within(&self, x: f64, y: f64, distance: f64) -> bool {
        let reach = distance + self.sample_spacing;
        let reach2 = reach * reach;
        self.concave_samples.iter().any(|p| (p[0] - x).powi(2) + (p[1] - y).powi(2) <= reach2)
    }

    pub(crate) fn samples(&self) -> &[[f64; 3]] {
        &self.samples
    }

    /// The bounding boxes of the samples in blocks of `SAMPLE_BLOCK`, in their order.
    pub(crate) fn sample_boxes(&self) -> &[[f64; 4]] {
        &self.sample_boxes
    }

    /// The radius at each sample angle: [`Plate::radius`] there, bit for bit. A Fourier
    /// series is summed harmonic by harmonic over all samples at once (the same operations
    /// per sample, in the same order, but in loops the compiler vectorizes).
    fn sample_radii(&self) -> Vec<Radius> {
        let angles = sample_angles();
        let Shape::Fourier { cos, sin } = &self.shape else {
            return angles.iter().map(|&[_, s, c]| self.radius_sin_cos(s, c)).collect();
        };
        let (mut ck, mut sk) = ([1.0; SAMPLES], [0.0; SAMPLES]);
        let (mut r, mut dr, mut ddr) = ([0.0; SAMPLES], [0.0; SAMPLES], [0.0; SAMPLES]);
        for (k, (&a, &b)) in cos.iter().zip(sin.iter()).enumerate() {
            let kf = k as f64;
            for i in 0..SAMPLES {
                let [_, s1, c1] = angles[i];
                r[i] += a * ck[i] + b * sk[i];
                dr[i] += kf * (b * ck[i] - a * sk[i]);
                ddr[i] -= kf * kf * (a * ck[i] + b * sk[i]);
                let next_c = ck[i] * c1 - sk[i] * s1;
                sk[i] = sk[i] * c1 + ck[i] * s1;
                ck[i] = next_c;
            }
        }
        (0..SAMPLES).map(|i| Radius { r: r[i], dr: dr[i], ddr: ddr[i] }).collect()
    }

    /// `delta(phi_p)` and its first two derivatives.
    #[inline]
    pub fn radius(&self, phi: f64) -> Radius {
        let (s, c) = phi.sin_cos();
        self.radius_sin_cos(s, c)
    }

    #[inline(always)]
    fn radius_sin_cos(&self, s: f64, c: f64) -> Radius {
        match &self.shape {
            Shape::Fourier { cos, sin } => fourier_radius(cos, sin, s, c),
            Shape::Ellipse { semi_x, semi_y } => ellipse_radius(*semi_x, *semi_y, s, c),
        }
    }

    /// Point, tangent, normal and curvature at contact angle `phi_p` [rad].
    #[inline]
    pub fn frame(&self, phi: f64) -> Frame {
        let (s, c) = phi.sin_cos();
        self.frame_sin_cos(s, c)
    }

    /// [`Plate::frame`] given `(sin phi_p, cos phi_p)`.
    #[inline(always)]
    pub(crate) fn frame_sin_cos(&self, s: f64, c: f64) -> Frame {
        self.radius_sin_cos(s, c).frame(s, c)
    }

    /// Signed curvature at `phi_p` [1/m], positive where convex seen from outside.
    pub fn curvature(&self, phi: f64) -> f64 {
        self.frame(phi).curvature
    }

    /// Extrema of the curvature from its values `kappa` at the samples, refined by
    /// golden-section search.
    fn curvature_extrema(&self, kappa: &[f64]) -> (f64, f64) {
        const N: usize = SAMPLES;
        let h = 2.0 * PI / N as f64;
        let argmin = (0..N).min_by(|&a, &b| kappa[a].total_cmp(&kappa[b])).unwrap_or(0);
        let argmax = (0..N).max_by(|&a, &b| kappa[a].total_cmp(&kappa[b])).unwrap_or(0);
        let lo = golden_min(|x| self.curvature(x), argmin as f64 * h, h);
        let hi = -golden_min(|x| -self.curvature(x), argmax as f64 * h, h);
        (lo.min(kappa[argmin]), hi.max(kappa[argmax]))
    }
}

/// `[phi_p, sin phi_p, cos phi_p]` at the `SAMPLES` equally spaced sample angles, computed once
/// for every outline.
pub(crate) fn sample_angles() -> &'static [[f64; 3]] {
    static ANGLES: OnceLock<Vec<[f64; 3]>> = OnceLock::new();
    ANGLES.get_or_init(|| {
        (0..SAMPLES)
            .map(|i| {
                let phi = 2.0 * PI * i as f64 / SAMPLES as f64;
                let (sin, cos) = phi.sin_cos();
                [phi, sin, cos]
            })
            .collect()
    })
}

/// Outlines are equal when their shapes are (the rest is computed from the shape).
impl PartialEq for Plate {
    fn eq(&self, other: &Self) -> bool {
        self.shape == other.shape
    }
}

impl TryFrom<Shape> for Plate {
    type Error = Error;
    fn try_from(shape: Shape) -> Result<Self, Error> {
        match shape {
            Shape::Fourier { cos, sin } => Plate::fourier(cos, sin),
            Shape::Ellipse { semi_x, semi_y } => Plate::ellipse(semi_x, semi_y),
        }
    }
}

impl From<Plate> for Shape {
    fn from(outline: Plate) -> Shape {
        outline.shape
    }
}

fn check_finite(name: &'static str, v: f64) -> Result<(), Error> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::parameter(name, v, "a finite number"))
    }
}

/// Bounding box `[x_min, x_max, y_min, y_max]` [m] of the points `(x, y)`.
pub(crate) fn bounding_box(points: impl Iterator<Item = (f64, f64)>) -> [f64; 4] {
    points.fold([f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY], |[x0, x1, y0, y1], (x, y)| {
        [x0.min(x), x1.max(x), y0.min(y), y1.max(y)]
    })
}

/// Squared distance [m^2] from `(x, y)` to the box `[x_min, x_max, y_min, y_max]`, rounded so
/// that it is never above `(x - px)^2 + (y - py)^2` for a point `(px, py)` inside the box
/// (rounding is monotone).
#[inline(always)]
pub(crate) fn box_distance2(&[x0, x1, y0, y1]: &[f64; 4], x: f64, y: f64) -> f64 {
    let (dx, dy) = ((x0 - x).max(x - x1).max(0.0), (y0 - y).max(y - y1).max(0.0));
    dx * dx + dy * dy
}

/// The smaller of `bound` [m] and the reach of the samples whose frames these are: the least
/// `|d|^2 / (2 d . n_a)` over the pairs `a`, `b` with `d = P_b - P_a` and `d . n_a > 0`, the
/// distance along `a`'s outward normal at which `b` becomes as close as `a`. A pair can lower
/// the reach only where `|d|^2 < 2 reach (d . n_a)` (never with itself, where both are 0), so
/// only where `|d| < 2 reach`: the samples come in blocks of `REACH_BLOCK` neighbours, a block
/// whose bounding box lies that far from `a` is passed over, the test runs over the pairs of
/// the others branch-free, and only a block that passes it has its quotients taken. The
/// margins of 1e-12 and 1e-6 cover the round-off of the test and of the box's distance, so
/// the result is the least quotient itself.
fn sampled_reach(frames: impl Iterator<Item = Frame>, bound: f64) -> f64 {
    let mut columns = [[0.0; REACH_SAMPLES]; 4];
    for (i, f) in frames.take(REACH_SAMPLES).enumerate() {
        [columns[0][i], columns[1][i], columns[2][i], columns[3][i]] =
            [f.point[0], f.point[1], f.normal[0], f.normal[1]];
    }
    let [x, y, nx, ny] = &columns;
    let boxes: [[f64; 4]; REACH_SAMPLES / REACH_BLOCK] =
        std::array::from_fn(|k| bounding_box((k * REACH_BLOCK..(k + 1) * REACH_BLOCK).map(|b| (x[b], y[b]))));
    let mut reach = bound;
    for a in 0..REACH_SAMPLES {
        let towards = |b: usize| {
            let d = [x[b] - x[a], y[b] - y[a]];
            (d[0] * nx[a] + d[1] * ny[a], d[0] * d[0] + d[1] * d[1])
        };
        for (k, bounds) in boxes.iter().enumerate() {
            let limit = 2.0 * reach * (1.0 + 1e-12);
            if box_distance2(bounds, x[a], y[a]) >= limit * limit * (1.0 + 1e-6) {
                continue;
            }
            let block = k * REACH_BLOCK..(k + 1) * REACH_BLOCK;
            let lowers = block.clone().fold(false, |any, b| {
                let (t, dd) = towards(b);
                any | (dd < limit * t)
            });
            if lowers {
                for b in block {
                    let (t, dd) = towards(b);
                    if t > 0.0 {
                        reach = reach.min(dd / (2.0 * t));
                    }
                }
            }
        }
    }
    reach
}

/// Minimum of `f` on `[x - h, x + h]` by golden-section search (60 iterations, to round-off).
fn golden_min(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (x - h, x + h);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..60 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    fc.min(fd)
}

/// Fourier radius by the Chebyshev recurrence for `cos(k phi)`, `sin(k phi)`: one `sin_cos`
/// whatever the number of harmonics.
#[inline(always)]
fn fourier_radius(cos: &[f64], sin: &[f64], s1: f64, c1: f64) -> Radius {
    let (mut ck, mut sk) = (1.0, 0.0);
    let (mut r, mut dr, mut ddr) = (0.0, 0.0, 0.0);
    for (k, (&a, &b)) in cos.iter().zip(sin.iter()).enumerate() {
        let kf = k as f64;
        r += a * ck + b * sk;
        dr += kf * (b * ck - a * sk);
        ddr -= kf * kf * (a * ck + b * sk);
        let next_c = ck * c1 - sk * s1;
        sk = sk * c1 + ck * s1;
        ck = next_c;
    }
    Radius { r, dr, ddr }
}

/// Ellipse `x^2/a^2 + y^2/b^2 = 1` in polar form `r = (sin^2/a^2 + cos^2/b^2)^(-1/2)`.
#[inline]
fn ellipse_radius(a: f64, b: f64, s: f64, c: f64) -> Radius {
    let (ia, ib) = (1.0 / (a * a), 1.0 / (b * b));
    let w = s * s * ia + c * c * ib;
    let dw = 2.0 * s * c * (ia - ib);
    let ddw = 2.0 * (c * c - s * s) * (ia - ib);
    let r = w.powf(-0.5);
    let dr = -0.5 * w.powf(-1.5) * dw;
    let ddr = 0.75 * w.powf(-2.5) * dw * dw - 0.5 * w.powf(-1.5) * ddw;
    Radius { r, dr, ddr }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn butterfly_facts_of_physics_md() {
        let o = Plate::robot();
        let (rmin, rmax) = o.radius_range();
        assert_relative_eq!(rmin, 0.069, epsilon = 1e-12);
        assert_relative_eq!(rmax, 0.150, epsilon = 1e-12);
        let (kmin, kmax) = o.curvature_range();
        // smallest concave radius 51.19 mm at the waist, convex 72.1 mm at the lobes
        assert!((-1.0 / kmin - 51.19e-3).abs() < 0.005e-3, "concave radius {}", -1.0 / kmin);
        assert!((1.0 / kmax - 72.1e-3).abs() < 0.05e-3, "convex radius {}", 1.0 / kmax);
        // the waist curvature in closed form: r'' = 4b, r' = 0 at phi = 0
        let (r, ddr) = (BUTTERFLY_A - BUTTERFLY_B, 4.0 * BUTTERFLY_B);
        assert_relative_eq!(o.curvature(0.0), (r * r - r * ddr) / (r * r * r), max_relative = 1e-13);
        // nothing beyond the waist's circle of curvature limits the reach outside
        assert_relative_eq!(o.outer_reach(), -1.0 / kmin, max_relative = 1e-12);
    }

    #[test]
    fn concave_parts_of_the_butterfly_are_near_its_waist_only() {
        // delta = a - b cos 2 phi is concave around its waist (phi = 0, pi) and convex at its lobe
        // tips (phi = +-pi/2, x = +-(a + b))
        let o = Plate::robot();
        let (a, b) = (BUTTERFLY_A, BUTTERFLY_B);
        assert!(o.concave_within(0.0, a - b + 0.02, 0.0205), "the waist at 0.02 m from the centre");
        assert!(!o.concave_within(a + b + 0.02, 0.0, 0.05), "a lobe tip's neighbourhood is convex");
        // the nearest concave point to a tip decides, to within the sample spacing
        let tip = [a + b, 0.0];
        let nearest = (0..SAMPLES)
            .map(|i| 2.0 * PI * i as f64 / SAMPLES as f64)
            .filter(|&phi| o.curvature(phi) < 0.0)
            .map(|phi| {
                let p = o.frame(phi).point;
                (p[0] - tip[0]).hypot(p[1] - tip[1])
            })
            .fold(f64::INFINITY, f64::min);
        assert!(o.concave_within(tip[0], tip[1], nearest) && !o.concave_within(tip[0], tip[1], nearest - 0.01));
        assert!(!Plate::circle(0.1).unwrap().concave_within(0.0, 0.0, 1.0), "a circle has no concave part");
    }

    /// Coefficients of a random outline: mean radius 0.05 to 0.15 m and harmonics 1-6 of up to
    /// 0.4 / k of it, convex or pinched, not always valid.
    pub(crate) fn random_fourier(rng: &mut rand_chacha::ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        use rand::RngExt;
        let a = rng.random_range(0.05..0.15);
        let cos = (0..7).map(|k| if k == 0 { a } else { rng.random_range(-0.4..0.4) * a / k as f64 }).collect();
        let sin = (0..7).map(|k| if k == 0 { 0.0 } else { rng.random_range(-0.4..0.4) * a / k as f64 }).collect();
        (cos, sin)
    }

    /// The frames at the outer reach's samples.
    fn reach_frames(o: &Plate) -> Vec<Frame> {
        sample_angles().iter().step_by(SAMPLES / REACH_SAMPLES).map(|&[_, s, c]| o.frame_sin_cos(s, c)).collect()
    }

    /// The samples' reach by its definition: every pair's quotient.
    fn reach_of_every_pair(frames: &[Frame]) -> f64 {
        let mut reach = f64::INFINITY;
        for (i, a) in frames.iter().enumerate() {
            for (j, b) in frames.iter().enumerate() {
                let d = [b.point[0] - a.point[0], b.point[1] - a.point[1]];
                let towards = d[0] * a.normal[0] + d[1] * a.normal[1];
                if i != j && towards > 0.0 {
                    reach = reach.min((d[0] * d[0] + d[1] * d[1]) / (2.0 * towards));
                }
            }
        }
        reach
    }

    #[test]
    fn outer_reach_of_convex_and_pinched_outlines() {
        assert_eq!(Plate::circle(0.1).unwrap().outer_reach(), f64::INFINITY);
        assert_eq!(Plate::ellipse(0.13, 0.09).unwrap().outer_reach(), f64::INFINITY);
        // the samples alone find the waist's circle of curvature, to their spacing
        let o = Plate::robot();
        let waist = -1.0 / o.curvature_range().0;
        let sampled = sampled_reach(reach_frames(&o).into_iter(), f64::INFINITY);
        assert!((sampled / waist - 1.0).abs() < 0.01, "{sampled} vs {waist}");
    }

    /// Random Fourier outlines, convex and pinched: the pruned search gives the least quotient
    /// over every pair or the bound, whichever is smaller, bit for bit, with bounds on either
    /// side of it; and a plate made for a ball gives what the plate, its fit check and its reach
    /// give.
    #[test]
    fn outer_reach_is_the_least_quotient_over_every_pair() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut concave, mut fitted) = (0, 0);
        for _ in 0..300 {
            let (cos, sin) = random_fourier(&mut rng);
            let Ok(o) = Plate::fourier(cos.clone(), sin.clone()) else { continue };
            let frames = reach_frames(&o);
            let every = reach_of_every_pair(&frames);
            for bound in [f64::INFINITY, 2.0 * every, 1.001 * every, every, 0.999 * every, 0.5 * every] {
                let pruned = sampled_reach(frames.iter().copied(), bound);
                assert_eq!(pruned.to_bits(), every.min(bound).to_bits(), "bound {bound}: {cos:?} {sin:?}");
            }
            let kmin = o.curvature_range().0;
            let bound = if kmin < 0.0 { -1.0 / kmin } else { f64::INFINITY };
            assert_eq!(o.outer_reach().to_bits(), every.min(bound).to_bits(), "{cos:?} {sin:?}");
            concave += every.is_finite() as usize;
            let radius = rng.random_range(0.002..0.03);
            let made = Plate::fourier_for_ball(cos.clone(), sin.clone(), radius);
            assert_eq!(made.is_some(), o.check_ball_fits(radius).is_ok());
            for (&[phi, _, _], rad) in sample_angles().iter().zip(o.sample_radii()) {
                let bits = |r: Radius| [r.r, r.dr, r.ddr].map(f64::to_bits);
                assert_eq!(bits(rad), bits(o.radius(phi)), "the samples' radii at {phi}");
            }
            if let Some(m) = made {
                let fresh = Plate::fourier(cos, sin).unwrap();
                assert_eq!(m.outer_reach().to_bits(), fresh.outer_reach().to_bits());
                assert_eq!(m.samples(), fresh.samples());
                assert_eq!(m.fitting_radius.get(), Some(&radius));
                fitted += 1;
            }
        }
        assert!(concave > 20 && fitted > 20, "{concave} outlines with a finite sampled reach, {fitted} fitting balls");
    }

    #[test]
    fn curvature_rate_bounds_the_rate_along_the_outline_closely() {
        let shapes = [
            Plate::robot(),
            Plate::ellipse(0.12, 0.07).unwrap(),
            Plate::fourier(vec![0.1, 0.004, 0.012, -0.003, 0.002], vec![0.0, 0.003, -0.006, 0.001, 0.0015]).unwrap(),
            Plate::circle(0.1).unwrap(),
        ];
        for o in shapes {
            // kappa' along the arc by central differences on a grid 64 times finer than the samples
            let n = 64 * SAMPLES;
            let h = 2.0 * PI / n as f64;
            let rate = (0..n)
                .map(|i| {
                    let phi = i as f64 * h;
                    (o.curvature(phi + h) - o.curvature(phi - h)) / (2.0 * h * o.frame(phi).speed)
                })
                .fold(0.0f64, |m, r| m.max(r.abs()));
            let bound = o.curvature_rate();
            assert!(
                rate <= bound && bound <= CURVATURE_RATE_MARGIN * rate + 1e-9,
                "{:?}: {rate} vs {bound}",
                o.shape()
            );
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let shapes = [
            Plate::robot(),
            Plate::ellipse(0.12, 0.08).unwrap(),
            Plate::fourier(MEASURED_COS.to_vec(), vec![0.0, 0.003]).unwrap(),
        ];
        let h = 1e-5;
        for o in &shapes {
            for i in 0..50 {
                let phi = -3.0 + 0.13 * i as f64;
                let (m, c, p) = (o.radius(phi - h), o.radius(phi), o.radius(phi + h));
                assert_relative_eq!(c.dr, (p.r - m.r) / (2.0 * h), epsilon = 1e-9);
                assert_relative_eq!(c.ddr, (p.dr - m.dr) / (2.0 * h), epsilon = 1e-8);
            }
        }
    }

    #[test]
    fn circle_curvature_is_inverse_radius_and_normal_is_radial() {
        let o = Plate::circle(0.1).unwrap();
        for i in 0..20 {
            let phi = 0.4 * i as f64;
            let f = o.frame(phi);
            assert_relative_eq!(f.curvature, 10.0, max_relative = 1e-14);
            assert_relative_eq!(f.normal[0], phi.sin(), epsilon = 1e-15);
            assert_relative_eq!(f.normal[1], phi.cos(), epsilon = 1e-15);
        }
    }

    #[test]
    fn rejects_outlines_through_the_axis() {
        let err = Plate::butterfly(0.04, 0.05).unwrap_err();
        assert!(err.to_string().contains("radius must be > 0"), "{err}");
        assert!(Plate::circle(-1.0).is_err());
        assert!(Plate::ellipse(0.0, 1.0).is_err());
        assert!(Plate::fourier(vec![], vec![]).is_err());
        assert!(Plate::circle(f64::NAN).is_err());
    }
}
