//! Shared helpers of the integration tests.

use butterfly_core::{FrameDrive, Outline, Params, Simulator};
use nalgebra::Vector4;

/// The default butterfly plate.
#[allow(dead_code)] // each test crate uses a different subset
pub fn butterfly() -> Outline {
    Outline::robot()
}

/// A simulator with `params` on the default plate.
#[allow(dead_code)] // each test crate uses a different subset
pub fn sim(params: Params) -> Simulator {
    Simulator::new(params, butterfly()).unwrap()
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
            let x: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            (x[0], Vector4::new(x[1], x[2], x[3], x[4]), Vector4::new(x[5], x[6], x[7], x[8]))
        })
        .collect()
}
