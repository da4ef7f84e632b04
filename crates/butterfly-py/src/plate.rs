//! `Plate`: a validated plate outline and its geometry queries.

use crate::convert::{finite, to_py};
use butterfly_core::geometry::{Shape, BUTTERFLY_A, BUTTERFLY_B};
use butterfly_core::Plate;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// A plate outline `delta(phi_p)` [m] in the plate frame, `phi_p` measured from the plate's y
/// axis towards its x axis. Build with `butterfly_gym.plates`.
#[pyclass(name = "Plate", module = "butterfly_gym._native", frozen)]
#[derive(Clone)]
pub struct PyPlate {
    pub inner: Plate,
    /// Constructor name and arguments, for `repr` and pickling.
    kind: &'static str,
    args: Vec<Vec<f64>>,
}

fn scalar(args: &[Vec<f64>], i: usize) -> f64 {
    args.get(i).and_then(|a| a.first()).copied().unwrap_or(f64::NAN)
}

impl PyPlate {
    /// The default butterfly plate.
    pub fn default_butterfly() -> PyResult<Self> {
        Self::butterfly(BUTTERFLY_A, BUTTERFLY_B)
    }

    /// The plate of an outline (a randomized episode's, say), as a Fourier or ellipse plate.
    pub fn from_outline(outline: &Plate) -> Self {
        let (kind, args) = match outline.shape() {
            Shape::Fourier { cos, sin } => ("fourier", vec![cos.clone(), sin.clone()]),
            Shape::Ellipse { semi_x, semi_y } => ("ellipse", vec![vec![*semi_x], vec![*semi_y]]),
        };
        PyPlate { inner: outline.clone(), kind, args }
    }

    fn build(kind: &'static str, args: Vec<Vec<f64>>) -> PyResult<Self> {
        let inner = match kind {
            "butterfly" => Plate::butterfly(scalar(&args, 0), scalar(&args, 1)),
            "circle" => Plate::circle(scalar(&args, 0)),
            "ellipse" => Plate::ellipse(scalar(&args, 0), scalar(&args, 1)),
            _ => Plate::fourier(args[0].clone(), args.get(1).cloned().unwrap_or_default()),
        }
        .map_err(to_py)?;
        Ok(PyPlate { inner, kind, args })
    }
}

#[pymethods]
impl PyPlate {
    /// `delta = a - b cos(2 phi_p)` [m]; defaults a = 0.1095 m, b = 0.0405 m, the robot's plate.
    #[staticmethod]
    #[pyo3(signature = (a = BUTTERFLY_A, b = BUTTERFLY_B))]
    fn butterfly(a: f64, b: f64) -> PyResult<Self> {
        Self::build("butterfly", vec![vec![a], vec![b]])
    }

    /// A circle of radius `radius` [m] centred on the axis.
    #[staticmethod]
    fn circle(radius: f64) -> PyResult<Self> {
        Self::build("circle", vec![vec![radius]])
    }

    /// A centred ellipse with semi-axes `a` along the plate x axis and `b` along y [m].
    #[staticmethod]
    fn ellipse(a: f64, b: f64) -> PyResult<Self> {
        Self::build("ellipse", vec![vec![a], vec![b]])
    }

    /// `delta = sum_k cos[k] cos(k phi_p) + sin[k] sin(k phi_p)` [m] (`sin[0]` is ignored).
    #[staticmethod]
    #[pyo3(signature = (cos, sin = Vec::new()))]
    fn fourier(cos: Vec<f64>, sin: Vec<f64>) -> PyResult<Self> {
        Self::build("fourier", vec![cos, sin])
    }

    /// Plate radius `delta(phi_p)` [m].
    fn radius(&self, phi_p: f64) -> PyResult<f64> {
        Ok(self.inner.radius(finite("phi_p", phi_p)?).r)
    }

    /// `(delta, d delta/d phi_p, d^2 delta/d phi_p^2)` [m, m/rad, m/rad^2].
    fn radius_derivatives(&self, phi_p: f64) -> PyResult<(f64, f64, f64)> {
        let r = self.inner.radius(finite("phi_p", phi_p)?);
        Ok((r.r, r.dr, r.ddr))
    }

    /// Plate point `(x, y)` [m] in the plate frame.
    fn point(&self, phi_p: f64) -> PyResult<(f64, f64)> {
        let f = self.inner.frame(finite("phi_p", phi_p)?);
        Ok((f.point[0], f.point[1]))
    }

    /// Outward unit normal `(n_x, n_y)`.
    fn normal(&self, phi_p: f64) -> PyResult<(f64, f64)> {
        let f = self.inner.frame(finite("phi_p", phi_p)?);
        Ok((f.normal[0], f.normal[1]))
    }

    /// Signed curvature [1/m], positive where convex seen from outside.
    fn curvature(&self, phi_p: f64) -> PyResult<f64> {
        Ok(self.inner.curvature(finite("phi_p", phi_p)?))
    }

    /// Closest outline point to `(x, y)` [m] (plate frame): `(phi_p [rad] in [-pi, pi),
    /// signed distance [m])`, distance negative inside the outline.
    fn closest_point(&self, x: f64, y: f64) -> PyResult<(f64, f64)> {
        let cp = self.inner.closest_point_global(finite("x", x)?, finite("y", y)?);
        Ok((butterfly_core::geometry::wrap_angle(cp.phi), cp.distance))
    }

    /// Ball-centre position `(R_c [m], varphi [rad])` of a ball of effective radius `R` [m]
    /// touching the outline at contact angle `phi_p` [rad].
    #[allow(non_snake_case)]
    fn center_of_ball(&self, phi_p: f64, R: f64) -> PyResult<(f64, f64)> {
        self.check_radius(R)?;
        Ok(self.inner.center_of_ball(finite("phi_p", phi_p)?, R))
    }

    /// Contact angle `phi_p` [rad] at which a ball of effective radius `R` [m] has its centre
    /// at angle `varphi` [rad] (the report's inverse problem, solved to round-off).
    #[allow(non_snake_case)]
    fn contact_angle(&self, varphi: f64, R: f64) -> PyResult<f64> {
        self.check_radius(R)?;
        Ok(self.inner.contact_angle(finite("varphi", varphi)?, R))
    }

    /// `(smallest, largest)` outline radius [m].
    #[getter]
    fn radius_range(&self) -> (f64, f64) {
        self.inner.radius_range()
    }

    /// `(most concave, most convex)` curvature [1/m].
    #[getter]
    fn curvature_range(&self) -> (f64, f64) {
        self.inner.curvature_range()
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let ctor = py.get_type::<PyPlate>().getattr(self.kind)?;
        let args = match self.kind {
            "fourier" => PyTuple::new(py, self.args.iter().cloned())?,
            _ => PyTuple::new(py, self.args.iter().map(|a| a[0]))?,
        };
        Ok((ctor, args))
    }

    pub fn __repr__(&self) -> String {
        match &self.inner.shape() {
            Shape::Ellipse { semi_x, semi_y } => format!("Ellipse(a={semi_x:?}, b={semi_y:?})"),
            Shape::Fourier { cos, sin } => match self.kind {
                "butterfly" => format!("Butterfly(a={:?}, b={:?})", self.args[0][0], self.args[1][0]),
                "circle" => format!("Circle(radius={:?})", cos[0]),
                _ => format!("Fourier(cos={cos:?}, sin={sin:?})"),
            },
        }
    }
}

impl PyPlate {
    #[allow(non_snake_case)]
    fn check_radius(&self, R: f64) -> PyResult<()> {
        if !(R.is_finite() && R >= 0.0) {
            return Err(PyValueError::new_err(format!("R must be a finite number >= 0 m, got {R}")));
        }
        self.inner.check_ball_fits(R).map_err(PyValueError::new_err)
    }
}
