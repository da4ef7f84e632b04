//! Fuzz target of the step: any parameters, plate, state and commands the fuzzer makes up.
//! Construction and `set_state` may refuse them with an error; once accepted, every step must
//! return Ok or a simulation error (never panic), keep the state finite and out of the plate
//! (at the step's end and, through a copy stepped in four parts, inside it),
//! and (in torque drive, with the state and command within 1e3 in SI units, where a step's
//! turn of the frame is resolved in floating point) never gain more energy than the motor's work.
//! Commands outside the simulator's range are refused with an error naming `command`.
#![no_main]

use arbitrary::Arbitrary;
use butterfly_core::{ContactMode, FrameDrive, Plate, Params, Simulator};
use libfuzzer_sys::fuzz_target;
use nalgebra::Vector4;

#[derive(Arbitrary, Debug)]
struct Input {
    ball_mass: f64,
    frame_inertia: f64,
    friction_static: f64,
    friction_kinetic: f64,
    restitution: f64,
    frame_viscous: f64,
    frame_coulomb: f64,
    velocity_drive: bool,
    plate: (u8, f64, f64),
    q: [f64; 4],
    qd: [f64; 4],
    commands: Vec<(f64, u8)>,
}

fuzz_target!(|input: Input| {
    let params = Params {
        ball_mass: input.ball_mass,
        ball_inertia: 2.0 / 3.0 * input.ball_mass * 16.55e-3f64.powi(2),
        frame_inertia: input.frame_inertia,
        friction_static: input.friction_static,
        friction_kinetic: input.friction_kinetic,
        restitution: input.restitution,
        frame_viscous: input.frame_viscous,
        frame_coulomb: input.frame_coulomb,
        frame_drive: if input.velocity_drive { FrameDrive::Velocity } else { FrameDrive::Torque },
        ..Params::default()
    };
    let (kind, a, b) = input.plate;
    let plate = match kind % 3 {
        0 => Plate::butterfly(a, b),
        1 => Plate::circle(a),
        _ => Plate::ellipse(a, b),
    };
    let Ok(plate) = plate else { return };
    let Ok(mut sim) = Simulator::new(params, plate) else { return };
    if sim.set_state(Vector4::from(input.q), Vector4::from(input.qd)).is_err() {
        return;
    }
    let mut dense = Some(sim.clone());
    for (command, length) in input.commands.into_iter().take(50) {
        let duration = 1e-3 * (1 + length % 50) as f64;
        let (energy, theta) = (sim.energy(), sim.state().0[0]);
        if let Some(d) = dense.as_mut() {
            let speed = d.state().1[0];
            for k in 1..=4 {
                // velocity drive: the same ramp to the command, in four parts
                let part = if input.velocity_drive { speed + (command - speed) * k as f64 / 4.0 } else { command };
                if d.step(part, 0.25 * duration).is_err() || d.state().0[0].abs() > 1e6 {
                    dense = None;
                    break;
                }
                assert!(d.gap() > -1e-9, "penetration {} m inside a step in {:?}", d.gap(), d.modes());
            }
        }
        match sim.step(command, duration) {
            Ok(()) => {}
            Err(e) if e.to_string().starts_with("simulation failed") || e.to_string().starts_with("command") => return,
            Err(e) => panic!("unexpected error {e}"),
        }
        let (q, qd) = sim.state();
        assert!(q.iter().chain(qd.iter()).all(|x| x.is_finite()), "non-finite state {q:?} {qd:?}");
        if q[0].abs() > 1e6 {
            // the frame turned more than 1e6 rad: angles keep only 1e-10 rad of resolution
            return;
        }
        assert!(sim.gap() > -1e-9, "penetration {} m in {:?}", sim.gap(), sim.modes());
        if sim.modes().contact != ContactMode::Flight {
            assert!(sim.gap().abs() < 1e-9, "gap {} m in contact", sim.gap());
        }
        let physical = q.iter().chain(qd.iter()).chain([&command]).all(|x| x.abs() < 1e3);
        if !input.velocity_drive && physical {
            let work = command * (q[0] - theta);
            let scale = energy.abs() + work.abs() + sim.energy().abs();
            assert!(sim.energy() - energy - work <= 1e-9 + 1e-6 * scale, "energy above the motor work");
        }
    }
});
