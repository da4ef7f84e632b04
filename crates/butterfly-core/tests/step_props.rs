//! Property tests of the step over random parameters, plates, states and commands: no panic,
//! finite states (or a clean error), no penetration beyond round-off, rolling without slip, and
//! energy never above the start's plus the work the motor did.

use butterfly_core::{ContactMode, FrameDrive, Outline, Params, Simulator};
use nalgebra::Vector4;
use proptest::prelude::*;

/// Contact gap [m] and slip speed [m/s] allowed in contact: round-off of the projection.
const ROUND_OFF: f64 = 1e-10;

fn plate(which: usize) -> Outline {
    match which {
        0 => Outline::butterfly(0.1095, 0.0405),
        1 => Outline::circle(0.1),
        2 => Outline::ellipse(0.13, 0.09),
        _ => Outline::fourier(vec![0.1148, 0.0, -0.04023, 0.0, -0.001535, 0.0, 0.001152, 0.0, 0.0008215], vec![]),
    }
    .unwrap()
}

prop_compose! {
    fn params()(
        ball_mass in 1e-3f64..1e-2,
        frame_inertia in 5e-4f64..5e-3,
        friction_static in 0.0f64..2.0,
        kinetic_share in 0.0f64..1.0,
        restitution in prop_oneof![Just(1.0), 0.0f64..1.0],
        frame_viscous in prop_oneof![Just(0.0), 0.0f64..1e-2],
        frame_coulomb in prop_oneof![Just(0.0), 0.0f64..1e-2],
        velocity in any::<bool>(),
    ) -> Params {
        Params {
            ball_mass,
            ball_inertia: 2.0 / 3.0 * ball_mass * 16.55e-3f64.powi(2),
            frame_inertia,
            friction_static,
            friction_kinetic: kinetic_share * friction_static,
            restitution,
            frame_viscous,
            frame_coulomb,
            frame_drive: if velocity { FrameDrive::Velocity } else { FrameDrive::Torque },
            ..Params::default()
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn steps_stay_finite_outside_the_plate_and_within_the_motor_work(
        p in params(),
        which in 0usize..4,
        varphi in prop_oneof![3 => -1.3f64..1.3, 1 => -3.2f64..3.2],
        rolling in any::<bool>(),
        lift in prop_oneof![Just(0.0), 0.0f64..0.03],
        rates in prop::array::uniform4(-3.0f64..3.0),
        commands in prop::collection::vec(-1.0f64..1.0, 1..60),
    ) {
        let torque_drive = p.frame_drive == FrameDrive::Torque;
        let mut sim = Simulator::new(p, plate(which)).unwrap();
        // rolling at random rates, or anywhere on or above the plate moving at random
        let (q, v) = if rolling {
            sim.rolling_state(varphi, 0.0, rates[2], rates[0])
        } else {
            let (mut q, _) = sim.rest_state(varphi, 0.0);
            q[1] += lift;
            (q, Vector4::new(rates[0], 0.2 * rates[1], rates[2], rates[3]))
        };
        sim.set_state(q, v).unwrap();
        for &c in &commands {
            // torques up to 0.1 N m (the env's limit), frame speeds up to 10 rad/s
            let command = if torque_drive { 0.1 * c } else { 10.0 * c };
            let (energy, theta) = (sim.energy(), sim.state().0[0]);
            if let Err(err) = sim.step(command, 0.01) {
                prop_assert!(err.to_string().contains("simulation failed"), "{err}");
                break;
            }
            let (q, v) = sim.state();
            prop_assert!(q.iter().chain(v.iter()).all(|x| x.is_finite()), "{q:?} {v:?}");
            prop_assert!(sim.gap() > -ROUND_OFF, "penetration {} m in {:?}", sim.gap(), sim.modes());
            match sim.modes().contact {
                // dropped: the rest of the run is a parabola
                ContactMode::Flight if sim.gap() > 0.1 => break,
                ContactMode::Flight => {}
                ContactMode::Stick => {
                    prop_assert!(sim.gap().abs() < ROUND_OFF && sim.slip_velocity().abs() < ROUND_OFF,
                        "gap {} m, slip {} m/s while rolling", sim.gap(), sim.slip_velocity());
                }
                ContactMode::Slip(_) => prop_assert!(sim.gap().abs() < ROUND_OFF, "gap {} m slipping", sim.gap()),
            }
            if torque_drive {
                let work = command * (q[0] - theta);
                let excess = sim.energy() - energy - work;
                prop_assert!(excess < 1e-9 + 1e-6 * (energy.abs() + work.abs()),
                    "energy rose {excess:.3e} J above the motor work {work:.3e} J in {:?}", sim.modes());
            }
        }
    }
}
