//! ArduPilot DataFlash logs (the `.bin` files MAVExplorer, UAV Log Viewer, pymavlink's DFReader
//! and `mavlogdump.py` read) of the simulated vehicle: `encoder` (the self-describing binary
//! format: FMT, UNIT, MULT, FMTU, records), `catalogue` (every message, ArduCopter's names,
//! fields, units and multipliers; LNCH and ROCK of our own), `records` (each periodic message's
//! fields from the vehicle), `events` (what changed since the last look) and `logger` (rates,
//! LOG_BITMASK, LOG_DISARMED). Sans-IO: bytes go to whatever `Write` the caller gives; files,
//! their names and LASTLOG.TXT belong to the edge.

pub mod catalogue;
pub mod encoder;
pub mod events;
mod logger;
mod records;

pub use encoder::{EncodeError, Field, encode};
pub use logger::{DataflashLogger, LogOptions, bit};
