//! The framing: a tlog is records of an 8-byte big-endian timestamp (µs since the Unix epoch)
//! and one raw MAVLink 1 or 2 frame. What does not parse is skipped and counted.

use crate::mavlink::codec::{Frame, decode_at};

/// Length of a record's timestamp.
pub(super) const STAMP_LEN: usize = 8;
/// Shortest frame (MAVLink 1, empty payload).
pub(super) const MIN_FRAME: usize = 8;
/// 2100-01-01 in Unix µs: a later timestamp is corrupt. It is also the bar a timestamp must
/// pass to resynchronise after garbage (with a CRC-valid frame behind it).
pub(super) const MAX_PLAUSIBLE_US: u64 = 4_102_444_800_000_000;

/// The records of a tlog, in order, skipping what does not parse.
pub(super) struct Records<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// Whether `pos` follows a good record (or is the start): then any timestamp is taken (the
    /// clock judges it); after garbage a record must also have a plausible one.
    in_sync: bool,
    pub(super) skipped: u64,
}

impl<'a> Records<'a> {
    pub(super) fn new(bytes: &'a [u8]) -> Self {
        Records {
            bytes,
            pos: 0,
            in_sync: true,
            skipped: 0,
        }
    }
}

impl Iterator for Records<'_> {
    /// The raw timestamp (µs since the epoch, as written) and the frame.
    type Item = (u64, Frame);

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let rest = self.bytes.get(self.pos..).unwrap_or_default();
            if rest.len() < STAMP_LEN + MIN_FRAME {
                self.skipped += rest.len() as u64;
                self.pos = self.bytes.len();
                return None;
            }
            if let Some((raw_us, frame, len)) = record_at(rest, !self.in_sync) {
                self.pos += len;
                self.in_sync = true;
                return Some((raw_us, frame));
            }
            // Resynchronise: the next start marker at least one byte on, behind a timestamp.
            self.in_sync = false;
            let step = rest[STAMP_LEN + 1..]
                .iter()
                .position(|&b| b == 0xFE || b == 0xFD)
                .map_or(rest.len(), |i| i + 1);
            self.skipped += step as u64;
            self.pos += step;
        }
    }
}

/// The record at the start of `rest`: timestamp, frame and the record's length.
fn record_at(rest: &[u8], need_plausible: bool) -> Option<(u64, Frame, usize)> {
    let raw_us = u64::from_be_bytes(rest.get(..STAMP_LEN)?.try_into().ok()?);
    if need_plausible && raw_us > MAX_PLAUSIBLE_US {
        return None;
    }
    let (frame, len) = decode_at(&rest[STAMP_LEN..])?;
    Some((raw_us, frame, STAMP_LEN + len))
}
