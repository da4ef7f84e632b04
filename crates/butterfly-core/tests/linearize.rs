//! `Simulator::linearize`: the waist's small oscillation in its eigenvalues, the tangent basis
//! on the manifold, and agreement with independent differences of the step.

mod common;

use butterfly_core::geometry::{BUTTERFLY_A, BUTTERFLY_B};
use butterfly_core::{ContactMode, FrameDrive, Params, Simulator};
use common::*;
use nalgebra::{DMatrix, Vector4};
use std::f64::consts::PI;

/// The period of the small rolling oscillation in the waist, frame held (docs/physics.md
/// section 8), from the outline's closed-form curvature.
fn waist_period(p: &Params) -> f64 {
    let (d0, dd0) = (BUTTERFLY_A - BUTTERFLY_B, 4.0 * BUTTERFLY_B);
    let kappa = (d0 * d0 - d0 * dd0) / (d0 * d0 * d0);
    2.0 * PI * ((1.0 + p.inertia_ratio()) * (-1.0 / kappa - p.effective_radius()) / p.gravity).sqrt()
}

#[test]
fn waist_of_a_locked_frame_oscillates_with_the_rolling_period() {
    let p = Params { friction_static: 1e6, friction_kinetic: 1e6, ..frictionless_frame(FrameDrive::Velocity) };
    let period = waist_period(&p);
    assert!((period - 0.643715).abs() < 1e-6, "period {period}");
    let s = sim(p);
    let dt = 0.01;
    let lin = s.linearize(0.0, dt).unwrap();
    assert_eq!(s.modes().contact, ContactMode::Stick);
    assert_eq!(lin.tangent.ncols(), 5);
    assert!(!lin.mode_change);
    let eigenvalues = lin.reduced().complex_eigenvalues();
    let w = 2.0 * PI / period;
    let expected = nalgebra::Complex::new((w * dt).cos(), (w * dt).sin());
    let closest = eigenvalues.iter().map(|z| (z - expected).norm()).fold(f64::INFINITY, f64::min);
    eprintln!("eigenvalues {eigenvalues:?}; distance to exp(i w dt): {closest:.1e}");
    assert!(closest < 1e-6, "no eigenvalue within 1e-6 of exp(i w dt) = {expected}: {eigenvalues:?}");
}

/// Central differences of the step at a coarser step (1e-4) and its Richardson extrapolation
/// with 2e-4, independent of the method's own step, along the basis vectors.
fn reference_derivatives(s: &Simulator, t: &DMatrix<f64>, command: f64, dt: f64) -> DMatrix<f64> {
    let (q, qd) = s.state();
    let mut p = s.model().params.clone();
    p.tolerance = 1e-13;
    let outline = s.model().outline.clone();
    let (modes, hint) = (s.modes(), s.contact_angle());
    let end = |dq: Vector4<f64>, dv: Vector4<f64>| {
        let mut sim = Simulator::with_outline(p.clone(), outline.clone()).unwrap();
        let (mut q, mut qd) = (q + dq, qd + dv);
        s.model().project(&mut q, &mut qd, modes, hint);
        sim.set_state(q, qd).unwrap();
        sim.step(command, dt).unwrap();
        let (q1, v1) = sim.state();
        DMatrix::from_iterator(8, 1, q1.iter().chain(v1.iter()).copied())
    };
    let diff = |e: &nalgebra::DVector<f64>, h: f64| {
        let dq = Vector4::new(e[0], e[1], e[2], e[3]) * h;
        let dv = Vector4::new(e[4], e[5], e[6], e[7]) * h;
        (end(dq, dv) - end(-dq, -dv)) / (2.0 * h)
    };
    let mut out = DMatrix::zeros(8, t.ncols());
    for j in 0..t.ncols() {
        let e = t.column(j).into_owned();
        let (fine, coarse) = (diff(&e, 1e-4), diff(&e, 2e-4));
        out.set_column(j, &((fine * 4.0 - coarse) / 3.0).column(0));
    }
    out
}

#[test]
fn agrees_with_independent_differences_rolling_slipping_and_in_flight() {
    let params = Params::default();
    let cases = [
        ("rolling", params.clone(), 0.3, 0.5, 0.02),
        ("slipping", params.clone(), 0.4, 3.0, 0.05),
        ("flight", params.clone(), 0.0, 0.0, 0.0),
    ];
    for (label, p, varphi, rate, command) in cases {
        let mut s = sim(p);
        let (q, qd) = if label == "flight" {
            (Vector4::new(0.1, 0.13, 0.2, 0.0), Vector4::new(0.5, 0.1, -1.0, 3.0))
        } else {
            s.rolling_state(varphi, 0.0, rate, 1.0)
        };
        // a slipping start: the ball spinning 20 rad/s faster than rolling
        let spin = if label == "slipping" { Vector4::new(0.0, 0.0, 0.0, 20.0) } else { Vector4::zeros() };
        s.set_state(q, qd + spin).unwrap();
        let mode = s.modes().contact;
        let dims = match mode {
            ContactMode::Flight => 8,
            ContactMode::Slip(_) => 6,
            ContactMode::Stick => 5,
        };
        assert_eq!(mode == ContactMode::Flight, label == "flight", "{label}: {mode:?}");
        assert_eq!(matches!(mode, ContactMode::Slip(_)), label == "slipping", "{label}: {mode:?}");
        let before = s.state();
        let lin = s.linearize(command, 0.005).unwrap();
        assert_eq!(s.state(), before, "linearize left the state alone");
        assert_eq!(lin.tangent.ncols(), dims, "{label}");
        assert!(!lin.mode_change, "{label}: a mode change inside the step");
        let t = &lin.tangent;
        let ortho = t.transpose() * t - DMatrix::identity(dims, dims);
        assert!(ortho.amax() < 1e-12, "{label}: basis not orthonormal ({:.1e})", ortho.amax());
        let ours = DMatrix::from_iterator(8, 8, lin.state_jacobian.iter().copied()) * t;
        let reference = reference_derivatives(&s, t, command, 0.005);
        let error = (&ours - &reference).amax() / reference.amax();
        eprintln!("{label}: relative difference {error:.1e}");
        assert!(error < 1e-6, "{label}: {error:.1e}\nours {ours}\nreference {reference}");
        let command_end = |u: f64| {
            let mut sim = s.clone();
            sim.step(u, 0.005).unwrap();
            let (q1, v1) = sim.state();
            nalgebra::DVector::from_iterator(8, q1.iter().chain(v1.iter()).copied())
        };
        let diff = |h: f64| (command_end(command + h) - command_end(command - h)) / (2.0 * h);
        let b_reference = (diff(1e-3) * 4.0 - diff(2e-3)) / 3.0;
        let b = nalgebra::DVector::from_iterator(8, lin.command_jacobian.iter().copied());
        let b_error = (&b - &b_reference).amax() / b_reference.amax();
        eprintln!("{label}: command Jacobian relative difference {b_error:.1e}");
        assert!(b_error < 1e-6, "{label}: {b_error:.1e}\nours {b}\nreference {b_reference}");
    }
}

#[test]
fn an_impact_inside_the_step_is_reported() {
    let mut s = sim(Params::default());
    let (q, _) = s.rest_state(0.0, 0.0);
    // 1 mm above the waist, falling at 0.3 m/s: it lands within the 10 ms step
    s.set_state(Vector4::new(q[0], q[1] + 1e-3, q[2], q[3]), Vector4::new(0.0, -0.3, 0.0, 0.0)).unwrap();
    assert_eq!(s.modes().contact, ContactMode::Flight);
    let lin = s.linearize(0.0, 0.01).unwrap();
    assert!(lin.mode_change);
    // in flight, but the frame at rest is held by the bearing's stiction: theta' = 0 stays
    assert_eq!(s.modes().frame, butterfly_core::FrameMode::Stuck);
    assert_eq!(lin.tangent.ncols(), 7);
}
