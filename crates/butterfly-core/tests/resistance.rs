//! The model terms a real robot's logs call for (docs/physics.md section 6): the ball's rolling
//! resistance, viscous and Coulomb, and the frame's torque bias, each against its closed form.

mod common;
use butterfly_core::{FrameDrive, Params, Simulator};
use common::*;
use nalgebra::Vector4;
use std::f64::consts::PI;

/// Frame locked, ample friction: the ball rolls in the waist.
fn locked(params: Params) -> Simulator {
    sim(Params {
        friction_static: 1e6,
        friction_kinetic: 1e6,
        ..Params { frame_drive: FrameDrive::Velocity, ..params }
    })
}

/// The successive maxima of `varphi` [rad] of a ball released at rest at `varphi0`, with their
/// times [s], sampled every `dt` [s] (a parabola through the three samples around each).
fn peaks(sim: &mut Simulator, varphi0: f64, count: usize, dt: f64) -> Vec<(f64, f64)> {
    let (q, qd) = sim.rest_state(varphi0, 0.0);
    sim.set_state(q, qd).unwrap();
    let mut window = [(0.0, f64::NAN); 3];
    let mut out = Vec::new();
    while out.len() < count {
        sim.step(0.0, dt).unwrap();
        window = [window[1], window[2], (sim.time(), sim.state().0[2])];
        let [(_, a), (t, b), (_, c)] = window;
        if b > a && b >= c {
            let curvature = a - 2.0 * b + c;
            let shift = 0.5 * (a - c) / curvature;
            out.push((t + shift * dt, b - 0.25 * (a - c) * shift));
        }
    }
    out
}

#[test]
fn viscous_rolling_resistance_decays_the_waist_oscillation_at_its_analytic_rate() {
    let damping = 2e-8;
    let mut s = locked(Params { rolling_damping: damping, frame_coulomb: 0.0, ..Params::default() });
    let p = s.model().params.clone();
    let r = p.effective_radius();
    // the centre's arc length s_c turns the ball by s_c / R: m (1 + k) s'' + (c / R^2) s' + K s = 0
    let gamma = damping / (2.0 * p.ball_mass * (1.0 + p.inertia_ratio()) * r * r);
    let found = peaks(&mut s, 2e-4, 6, 1e-4);
    let (first, last) = (found[1], found[5]);
    let measured = (first.1 / last.1).ln() / (last.0 - first.0);
    eprintln!("decay rate {measured:.6e} 1/s, analytic {gamma:.6e} 1/s");
    assert!((measured / gamma - 1.0).abs() < 2e-3, "decay rate {measured} 1/s, analytic {gamma} 1/s");
}

#[test]
fn coulomb_rolling_resistance_takes_a_constant_amplitude_per_half_cycle() {
    let lever = 2e-5;
    // Coulomb's law exactly: the spin's reversals are events, its creep band never entered
    let p = Params { rolling_resistance: lever, frame_coulomb: 0.0, ..Params::default() };
    let mut s = locked(p);
    let p = s.model().params.clone();
    let r = p.effective_radius();
    let centre_path = waist_curvature_radius() - r;
    let rc0 = s.rest_state(0.0, 0.0).0[1];
    // a force d G lambda_n / R along the centre's path of radius r - R, lambda_n = m g at the
    // bottom: the amplitude of s_c drops by 2 d G (r - R) / R per half cycle, of varphi by that
    // over R_c(0)
    let drop = 2.0 * 2.0 * lever * p.groove_factor() * centre_path / r / rc0;
    let found = peaks(&mut s, 0.03, 4, 1e-4);
    for pair in found.windows(2) {
        let measured = pair[0].1 - pair[1].1;
        eprintln!("amplitude drop per cycle {measured:.6e} rad, analytic {drop:.6e} rad");
        assert!((measured / drop - 1.0).abs() < 0.02, "drop {measured} rad per cycle, analytic {drop} rad");
    }
    let period = found[3].0 - found[2].0;
    let analytic = 2.0 * PI * ((1.0 + p.inertia_ratio()) * centre_path / p.gravity).sqrt();
    assert!((period / analytic - 1.0).abs() < 2e-3, "period {period} s, analytic {analytic} s");
}

#[test]
fn coulomb_rolling_resistance_holds_a_ball_inside_its_dead_band() {
    let (lever, band) = (2e-5, 1e-3);
    let p =
        Params { rolling_resistance: lever, rolling_resistance_rate: band, frame_coulomb: 0.0, ..Params::default() };
    let mut s = locked(p);
    let p = s.model().params.clone();
    let r = p.effective_radius();
    let rc0 = s.rest_state(0.0, 0.0).0[1];
    // held where the pull along the path, m g s_c / (r - R), is below d G lambda_n / R
    let dead_band = lever * p.groove_factor() * (waist_curvature_radius() - r) / r / rc0;
    for (factor, held) in [(0.5, true), (1.5, false)] {
        let varphi0 = factor * dead_band;
        let (q, qd) = s.rest_state(varphi0, 0.0);
        s.set_state(q, qd).unwrap();
        let mut fastest: f64 = 0.0;
        for _ in 0..200 {
            s.step(0.0, 0.01).unwrap();
            fastest = fastest.max(s.state().1[3].abs());
        }
        let moved = (s.state().0[2] - varphi0).abs();
        if held {
            // creeping, at a relative spin below the band: the centre moves at most band R a second
            assert_eq!(s.modes().spin, 0.0);
            assert!(fastest <= band, "relative spin {fastest} rad/s above the band {band}");
            assert!(moved <= band * r * 2.0 / rc0, "moved {moved} rad in 2 s");
        } else {
            // out of the dead band it rolls across, to 2 dead bands short of the start
            assert!(fastest > 10.0 * band, "relative spin {fastest} rad/s");
            assert!(moved > dead_band, "moved {moved} rad");
        }
    }
}

/// A frame whose ball flies far from the plate without gravity: the frame alone.
fn frame_alone(params: Params, rate: f64) -> Simulator {
    let mut s = sim(Params { gravity: 0.0, ..params });
    s.set_state(Vector4::new(0.0, 1.0, 0.0, 0.0), Vector4::new(rate, 0.0, rate, -rate)).unwrap();
    s
}

#[test]
fn torque_bias_makes_the_bearing_friction_direction_dependent() {
    let (c, b, j) = (2.5e-3, 0.7e-3, 8.8e-4);
    let p = Params { frame_coulomb: c, frame_torque_bias: b, frame_inertia: j, ..Params::default() };
    // turning forward the motor needs c - b to hold the speed, backward c + b
    for (rate, hold) in [(1.0, c - b), (-1.0, -(c + b))] {
        let mut s = frame_alone(p.clone(), rate);
        s.step(hold, 0.5).unwrap();
        assert!((s.state().1[0] - rate).abs() < 1e-12, "rate {} rad/s under {hold} N m", s.state().1[0]);
        // and 0.01 N m more along its turning accelerates it at 0.01 / J
        let mut s = frame_alone(p.clone(), rate);
        s.step(hold + 0.01 * rate, 0.5).unwrap();
        let expected = rate + 0.01 * rate / j * 0.5;
        assert!((s.state().1[0] - expected).abs() < 1e-9, "rate {} rad/s, expected {expected}", s.state().1[0]);
    }
    // at rest, stiction holds within c of the bias; a bias beyond c turns the frame by itself
    let mut s = frame_alone(p.clone(), 0.0);
    s.step(-b + 0.99 * c, 0.5).unwrap();
    assert_eq!(s.state().1[0], 0.0);
    let mut s = frame_alone(Params { frame_torque_bias: 1.2 * c, ..p }, 0.0);
    s.step(0.0, 0.5).unwrap();
    let expected = 0.2 * c / j * 0.5;
    assert!((s.state().1[0] - expected).abs() < 1e-9, "rate {} rad/s, expected {expected}", s.state().1[0]);
}
