//! Extreme regimes: bouncing to rest, a frame spun fast enough to fling the ball off, slip under
//! a large torque.

mod common;
use butterfly_core::{ContactMode, EventKind, FrameDrive, Params, Plate, Simulator};
use common::*;
use nalgebra::Vector4;

#[test]
fn bouncing_on_the_apex_follows_the_geometric_series_and_ends_captured() {
    // dropped onto the top of a circle the ball bounces straight up and down: impact n comes at
    // t_1 + sum_{j<n} 2 e^j v0 / g, and the first rebound slower than capture_speed is plastic
    let p = Params { restitution: 0.6, capture_speed: 1e-2, ..frictionless_frame(FrameDrive::Velocity) };
    let (e, g, r, h) = (p.restitution, p.gravity, p.effective_radius(), 0.02);
    let v0 = (2.0 * g * h).sqrt();
    let capture_speed = p.capture_speed;
    let mut sim = Simulator::new(p, Plate::circle(0.1).unwrap()).unwrap();
    sim.set_state(Vector4::new(0.0, 0.1 + r + h, 0.0, 0.0), Vector4::zeros()).unwrap();
    let mut impacts = Vec::new();
    while sim.time() < 2.0 {
        sim.step(0.0, 0.01).unwrap();
        impacts.extend(sim.events().iter().filter(|ev| ev.kind == EventKind::Impact).map(|ev| ev.time));
    }
    let mut expected = vec![v0 / g];
    while e.powi(expected.len() as i32) * v0 >= capture_speed {
        let n = expected.len() as i32;
        expected.push(expected[expected.len() - 1] + 2.0 * e.powi(n) * v0 / g);
    }
    assert_eq!(impacts.len(), expected.len(), "impacts at {impacts:?}");
    let worst = impacts.iter().zip(&expected).map(|(t, want)| (t - want).abs()).fold(0.0, f64::max);
    eprintln!("bouncing on the apex: {} impacts, worst time error {worst:.1e} s", impacts.len());
    assert!(worst < 1e-9, "impacts at {impacts:?}, analytic {expected:?}");
    assert_eq!(sim.modes().contact, ContactMode::Stick, "captured into rolling (at rest)");
    assert!(sim.state().1.norm() < 1e-12, "at rest: {:?}", sim.state().1);
}

#[test]
fn a_frame_spun_fast_flings_the_ball_off_and_the_run_goes_on() {
    // velocity drive: the frame reaches 60 rad/s within 0.3 s with the ball in the waist
    let mut sim = sim(Params { frame_drive: FrameDrive::Velocity, ..Params::default() });
    let (q, qd) = sim.rest_state(0.0, 0.0);
    sim.set_state(q, qd).unwrap();
    let mut events = 0;
    for i in 0..200 {
        let speed = (200.0 * 0.01 * (i + 1) as f64).min(60.0);
        sim.step(speed, 0.01).unwrap();
        events += sim.events().len();
        let (q, qd) = sim.state();
        assert!(q.iter().chain(qd.iter()).all(|x| x.is_finite()));
        assert!(sim.gap() > -1e-12);
    }
    assert!(sim.count(EventKind::LiftOff) >= 1, "the ball leaves the plate");
    assert!(events < 200, "{events} events");
    assert_eq!(sim.modes().contact, ContactMode::Flight);
    assert!(sim.gap() > 0.1, "flung away: gap {} m", sim.gap());
}

#[test]
fn slip_under_a_large_torque_obeys_coulomb_and_the_work_bound() {
    // 1 N m, ten times the env's limit, on a frame with the ball rolling in the waist. Coulomb's
    // law is checked on forces recovered from the motion by Newton-Euler on the ball: the
    // friction from its spin, J_b (theta'' + psi'') = R lambda_t, and again from its centre's
    // inertial acceleration along the tangent, the normal force from the centre's acceleration
    // along the normal; neither uses the contact solve's multipliers
    let p = Params { frame_coulomb: 0.0, ..Params::default() };
    let (mu, m, g, r, jb) =
        (p.friction_kinetic * p.groove_factor(), p.ball_mass, p.gravity, p.effective_radius(), p.ball_inertia);
    let mut sim = sim(p);
    let (q, qd) = sim.rolling_state(0.0, 0.0, 0.5, 0.0);
    sim.set_state(q, qd).unwrap();
    let (mut slipping, mut worst_coulomb, mut worst_agreement) = (0, 0.0f64, 0.0f64);
    for _ in 0..30 {
        let (energy, theta) = (sim.energy(), sim.state().0[0]);
        sim.step(1.0, 0.01).unwrap();
        let work = 1.0 * (sim.state().0[0] - theta);
        assert!(sim.energy() - energy <= work + 1e-9, "energy above the motor work");
        if let ContactMode::Slip(dir) = sim.modes().contact {
            slipping += 1;
            let ((q, qd), a) = (sim.state(), sim.accelerations());
            let (beta, dbeta, ddbeta) = (q[2] - q[0], qd[2] - qd[0], a[2] - a[0]);
            let (e_r, e_beta) = ([beta.sin(), beta.cos()], [beta.cos(), -beta.sin()]);
            let (radial, along) = (a[1] - q[1] * dbeta * dbeta, q[1] * ddbeta + 2.0 * qd[1] * dbeta);
            let accel = [radial * e_r[0] + along * e_beta[0], radial * e_r[1] + along * e_beta[1]];
            // the contact frame, rotated from the plate into the inertial frame by theta
            let f = sim.model().outline.frame(sim.contact_angle());
            let (c, s) = (q[0].cos(), q[0].sin());
            let inertial = |u: [f64; 2]| [u[0] * c - u[1] * s, u[0] * s + u[1] * c];
            let (n, tau) = (inertial(f.normal), inertial(f.tangent));
            let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
            let normal = m * dot(accel, n) + m * g * n[1];
            let friction_centre = m * dot(accel, tau) + m * g * tau[1];
            let friction_spin = jb * (a[0] + a[3]) / r;
            worst_coulomb = worst_coulomb.max((friction_spin + dir * mu * normal).abs() / normal.abs());
            worst_agreement = worst_agreement.max((friction_spin - friction_centre).abs() / normal.abs());
            assert!(sim.slip_velocity() * dir > 0.0, "friction opposes the slip");
        }
        if sim.modes().contact == ContactMode::Flight {
            break;
        }
    }
    assert!(sim.count(EventKind::SlipStart) >= 1 && slipping >= 1, "the torque makes the ball slip");
    eprintln!(
        "slip under 1 N m: {slipping} slipping steps, |lambda_t + mu_k (R_b/R) lambda_n sign v_t| <= {worst_coulomb:.1e} \
         lambda_n, spin and centre friction agree to {worst_agreement:.1e} lambda_n"
    );
    assert!(worst_coulomb < 1e-12 && worst_agreement < 1e-12, "{worst_coulomb:e}, {worst_agreement:e}");
}
