//! Shared helpers of the integration tests, and of the benches and examples that replay the
//! recorded policy runs (they include this file by path).

use butterfly_core::workload::Recorded;
use butterfly_core::{FrameDrive, Params, Plate, Simulator};
use nalgebra::Vector4;

/// The default butterfly plate.
#[allow(dead_code)] // each test crate uses a different subset
pub fn butterfly() -> Plate {
    Plate::robot()
}

/// A simulator with `params` on the default plate.
#[allow(dead_code)] // each test crate uses a different subset
pub fn sim(params: Params) -> Simulator {
    Simulator::new(params, butterfly()).unwrap()
}

/// Radius of curvature of the butterfly's waist [m], `-1/kappa(0)` from the outline's closed form.
#[allow(dead_code)] // each test crate uses a different subset
pub fn waist_curvature_radius() -> f64 {
    let (d0, dd0) = (
        butterfly_core::geometry::BUTTERFLY_A - butterfly_core::geometry::BUTTERFLY_B,
        4.0 * butterfly_core::geometry::BUTTERFLY_B,
    );
    -(d0 * d0 * d0) / (d0 * d0 - d0 * dd0)
}

/// Parameters with no bearing friction, in the given drive.
#[allow(dead_code)] // each test crate uses a different subset
pub fn frictionless_frame(drive: FrameDrive) -> Params {
    Params { frame_coulomb: 0.0, frame_viscous: 0.0, frame_drive: drive, ..Params::default() }
}

/// Rows `(t, q, qd)` of a reference CSV in `tests/data`.
#[allow(dead_code)] // each test crate uses a different subset
pub fn reference(name: &str) -> Vec<(f64, Vector4<f64>, Vector4<f64>)> {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            let x: Vec<f64> = l.split(',').map(|qd| qd.parse().unwrap()).collect();
            (x[0], Vector4::new(x[1], x[2], x[3], x[4]), Vector4::new(x[5], x[6], x[7], x[8]))
        })
        .collect()
}

/// The recorded runs of a trained policy in `tests/data` (start state, then one torque a row).
#[allow(dead_code)] // each test crate uses a different subset
pub const POLICY_RUNS: [&str; 3] = ["policy_seed9.csv", "policy_seed3.csv", "policy_seed17.csv"];

/// The start state and motor torques [N m] of the recorded policy run `name`.
#[allow(dead_code)] // each test crate uses a different subset
pub fn recorded(name: &str) -> Recorded {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut rows = text.lines().filter(|l| !l.starts_with('#'));
    let start: Vec<f64> = rows.next().unwrap().split(',').map(|qd| qd.parse().unwrap()).collect();
    let torques = rows.map(|l| l.parse().unwrap()).collect();
    Recorded {
        q: Vector4::new(start[0], start[1], start[2], start[3]),
        qd: Vector4::new(start[4], start[5], start[6], start[7]),
        torques,
    }
}
