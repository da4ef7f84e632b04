//! Event-driven physics of the Butterfly robot, a classic non-prehensile manipulation
//! testbed: a motor turns two parallel figure-eight plates and a ball rolls along their edge.
//!
//! The model is the report's unconstrained polar model `q = (theta, R_c, varphi, psi)` with the
//! ball-plate contact as a hybrid system: flight, rolling (stick) and slipping, with impacts;
//! every mode change is located in time inside the step, and in contact the state is kept on
//! the constraint manifold to round-off. See `docs/physics.md` for the model and its checks.
#![warn(missing_docs)]

pub mod args;
pub mod batch;
pub mod command;
pub mod contact;
pub mod dynamics;
pub mod error;
pub mod flight;
pub mod geometry;
pub mod hybrid;
pub mod integrator;
pub mod params;
pub mod randomization;
pub mod sensors;
pub mod simulator;
pub mod snapshot;
pub mod task;
pub mod workload;

pub use error::Error;
pub use geometry::Plate;
pub use hybrid::{ContactMode, EventKind, FrameMode, Modes, EVENT_KINDS};
pub use params::{FrameDrive, Params};
pub use simulator::{Event, Simulator};
