//! Reading a telemetry log (tlog) into a session's journal and samples.
//!
//! A tlog (MAVProxy's format, and what a recorded session writes) is a sequence of records: an
//! 8-byte big-endian timestamp, µs since the Unix epoch, then one raw MAVLink 1 or 2 frame, in
//! both directions. This is the translation layer from that to the debrief's plain types: the
//! vehicle's HEARTBEATs, STATUSTEXTs, positions and launcher status become timeline entries,
//! events, shots and samples, and the operator's SIM_* PARAM_SETs and injected failures become
//! the instructor's live events. A log from elsewhere gives what it can.
//!
//! Robust by construction: any input is read without panicking, in one bounded pass per
//! question (which system is the vehicle; what it did), and every byte that is not part of a
//! CRC-valid record is counted as skipped.
//!
//! The rooms: `records.rs` (the framing: timestamped records, resynchronising after garbage),
//! `vehicle.rs` (which system is the vehicle, and what it is), `clock.rs` (repairing the
//! timestamps), `text.rs` (what the vehicle's texts and fields say), `reader/` (the pass that
//! turns frames into journal lines and samples: the vehicle's frames, its texts, its shots, the
//! operator's frames). The shot sentences are the vocabulary's (`crate::vocab::ShotText`), the
//! same type the simulated vehicle says them with.

use crate::debrief::{JournalLine, Sample};
use reader::Reader;
use records::Records;
use vehicle::identify_vehicle;

mod clock;
mod reader;
mod records;
#[cfg(test)]
mod tests;
mod text;
mod vehicle;

/// What a tlog says, as the debrief's types.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TlogRecord {
    /// Journal lines derived from the log: a Start (vehicle from its first vehicle HEARTBEAT:
    /// sysid, autopilot name; start = first timestamp, RFC 3339 UTC), Timeline, Event, Shot
    /// lines, in time order. Empty when no record was read.
    pub lines: Vec<JournalLine>,
    pub samples: Vec<Sample>,
    /// Records read (CRC-valid frames with their timestamps), in both directions.
    pub frames: u64,
    /// Bytes that were not part of a record: garbage, a corrupted record, a truncated tail.
    pub skipped_bytes: u64,
    /// Last − first timestamp, s.
    pub duration_s: f64,
}

/// Reads a whole tlog. Never panics; memory is bounded by a constant times the input's size.
pub fn read(bytes: &[u8]) -> TlogRecord {
    let vehicle = identify_vehicle(bytes);
    let mut reader = Reader::new(vehicle);
    let mut records = Records::new(bytes);
    for (raw_us, frame) in &mut records {
        reader.record(raw_us, &frame);
    }
    reader.finish(records.skipped)
}
