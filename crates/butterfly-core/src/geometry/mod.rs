//! Plate geometry: outlines, closest points, gaps and the contact-angle maps.

mod contact_map;
mod outline;

pub use contact_map::{rotate, wrap_angle, ClosestPoint};
pub use outline::{Frame, Plate, Radius, Shape, BUTTERFLY_A, BUTTERFLY_B, MEASURED_COS};
