//! Byte snapshots of simulators and batches (postcard encoding of every field), for pickling:
//! a restored copy continues bit for bit as the original would. A format version leads the
//! bytes; loading checks it, the parameters, the outline and that the states are finite.

use crate::batch::Batch;
use crate::error::Error;
use crate::simulator::Simulator;
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Version of the snapshot format; bytes of another version are refused.
pub const FORMAT: u32 = 1;

fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    postcard::to_stdvec(&(FORMAT, value)).expect("in-memory encoding of plain data cannot fail")
}

fn decode<T: DeserializeOwned>(what: &str, bytes: &[u8]) -> Result<T, Error> {
    let invalid = |e: &dyn std::fmt::Display| Error::InvalidState(format!("not a {what} snapshot: {e}"));
    let (format, value): (u32, T) = postcard::from_bytes(bytes).map_err(|e| invalid(&e))?;
    if format != FORMAT {
        return Err(invalid(&format!("format {format}, this version reads {FORMAT}")));
    }
    Ok(value)
}

impl Simulator {
    /// The whole simulator as bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        encode(self)
    }

    /// A simulator from [`Simulator::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let sim: Simulator = decode("simulator", bytes)?;
        sim.check_restored()?;
        Ok(sim)
    }
}

impl Batch {
    /// The whole batch as bytes (its worker threads are not part of it).
    pub fn to_bytes(&self) -> Vec<u8> {
        encode(&self.parts())
    }

    /// A batch from [`Batch::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        Batch::from_parts(decode("batch", bytes)?)
    }
}
