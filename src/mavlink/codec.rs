//! Framing: split a byte stream or datagram into MAVLink frames, check them with the mavlink
//! crate, and encode outgoing messages as MAVLink 2. Bounded: a stream buffer never holds more
//! than `MAX_BUFFER` bytes, whatever arrives.

use crate::mavlink::dialect::MavMessage;
use mavlink::{MAVLinkV2MessageRaw, MavHeader, MavlinkVersion, Message};

/// Longest MAVLink frame (v2 with signature).
pub const MAX_FRAME: usize = 280;
/// A stream buffer larger than this is garbage and is dropped.
const MAX_BUFFER: usize = 8 * MAX_FRAME;

/// A frame that passed its CRC.
#[derive(Clone, Debug)]
pub struct Frame {
    pub system_id: u8,
    pub component_id: u8,
    pub version: MavlinkVersion,
    pub message_id: u32,
    /// Payload, zero-filled to the length the message id defines where MAVLink 2 trimmed it.
    pub payload: Vec<u8>,
    /// The decoded message, or None when this dialect cannot decode it (e.g. a command id it
    /// does not define).
    pub message: Option<MavMessage>,
    /// A MAVLink 2 signature, with the bytes it signs (checked by `super::signing`).
    pub signature: Option<SignatureBlock>,
    /// The frame as it arrived, start marker to the end (what a tlog records).
    pub raw: Vec<u8>,
}

/// The 13 bytes a signed MAVLink 2 frame ends with, and what they sign.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SignatureBlock {
    pub link_id: u8,
    /// 10 µs units since 2015-01-01 00:00 UTC.
    pub timestamp: u64,
    /// The first 48 bits of SHA-256(key ‖ signed ‖ link id ‖ timestamp).
    pub signature: [u8; 6],
    /// The frame from its start marker through its CRC.
    pub signed: Vec<u8>,
}

/// MAVLink 2's incompatibility flag for a signed frame.
pub const IFLAG_SIGNED: u8 = 0x01;
/// Length of the signature block.
pub const SIGNATURE_LEN: usize = 13;

/// Accumulates stream bytes and yields complete frames.
#[derive(Default, Debug)]
pub struct FrameSplitter {
    buf: Vec<u8>,
}

impl FrameSplitter {
    /// Adds `data` and returns every complete, CRC-valid frame in it; garbage is skipped.
    pub fn push(&mut self, data: &[u8]) -> Vec<Frame> {
        self.buf.extend_from_slice(data);
        let mut out = Vec::new();
        let mut start = 0;
        while start < self.buf.len() {
            let b = &self.buf[start..];
            let Some(len) = frame_length(b) else {
                start += 1;
                continue;
            };
            if b.len() < len {
                break; // wait for the rest
            }
            match decode(&b[..len]) {
                Some(frame) => {
                    out.push(frame);
                    start += len;
                }
                None => start += 1, // bad CRC or unknown id: resynchronise
            }
        }
        self.buf.drain(..start);
        if self.buf.len() > MAX_BUFFER {
            self.buf.clear();
        }
        out
    }
}

/// The frame at the start of `bytes`, if one starts there and passes its CRC, and its length
/// on the wire (for readers of framed files such as tlogs).
pub fn decode_at(bytes: &[u8]) -> Option<(Frame, usize)> {
    let len = frame_length(bytes)?;
    let b = bytes.get(..len)?;
    let frame = decode(b)?;
    // The reader resynchronises on a bad frame: the one it found must be the one at b[0].
    let (sysid, compid, msgid) = if b[0] == 0xFE {
        (*b.get(3)?, *b.get(4)?, u32::from(*b.get(5)?))
    } else {
        (
            *b.get(5)?,
            *b.get(6)?,
            u32::from_le_bytes([*b.get(7)?, *b.get(8)?, *b.get(9)?, 0]),
        )
    };
    (frame.system_id == sysid && frame.component_id == compid && frame.message_id == msgid)
        .then_some((frame, len))
}

/// All frames in one datagram (a datagram holds whole frames; a partial one is dropped).
pub fn split_datagram(data: &[u8]) -> Vec<Frame> {
    FrameSplitter::default().push(data)
}

/// Total length of the frame starting at `b[0]`, or None if `b[0]` is not a start marker.
fn frame_length(b: &[u8]) -> Option<usize> {
    match b.first()? {
        0xFE => Some(b.get(1).map_or(MAX_FRAME, |&n| 8 + n as usize)),
        0xFD => {
            let n = *b.get(1).unwrap_or(&255) as usize;
            let signed = b.get(2).is_some_and(|f| f & 1 != 0);
            Some(12 + n + if signed { 13 } else { 0 })
        }
        _ => None,
    }
}

fn decode(bytes: &[u8]) -> Option<Frame> {
    let mut reader = mavlink::MavlinkReader::new(bytes);
    let raw = reader.read_any_raw_message::<MavMessage>().ok()?;
    let version = raw.version();
    let message_id = raw.message_id();
    let mut payload = raw.payload().to_vec();
    if let Some(encoded) = encoded_len(message_id)
        && payload.len() < encoded
    {
        payload.resize(encoded, 0);
    }
    let message = MavMessage::parse(version, message_id, &payload).ok();
    let signature = signature_block(bytes);
    Some(Frame {
        system_id: raw.system_id() as u8,
        component_id: raw.component_id(),
        version,
        message_id,
        payload,
        message,
        signature,
        raw: bytes.to_vec(),
    })
}

/// The signature of a whole signed MAVLink 2 frame (None for MAVLink 1 or unsigned frames).
fn signature_block(bytes: &[u8]) -> Option<SignatureBlock> {
    if bytes.first() != Some(&0xFD) || bytes.get(2)? & IFLAG_SIGNED == 0 {
        return None;
    }
    let end = 12 + *bytes.get(1)? as usize;
    let block = bytes.get(end..end + SIGNATURE_LEN)?;
    let mut ts = [0u8; 8];
    ts[..6].copy_from_slice(&block[1..7]);
    Some(SignatureBlock {
        link_id: block[0],
        timestamp: u64::from_le_bytes(ts),
        signature: block[7..13].try_into().ok()?,
        signed: bytes[..end].to_vec(),
    })
}

/// Encoded (untrimmed) payload length of a message id this dialect knows.
fn encoded_len(message_id: u32) -> Option<usize> {
    use crate::mavlink::dialect::*;
    use mavlink::MessageData;
    Some(match message_id {
        COMMAND_LONG_DATA::ID => COMMAND_LONG_DATA::ENCODED_LEN,
        COMMAND_INT_DATA::ID => COMMAND_INT_DATA::ENCODED_LEN,
        _ => return None,
    })
}

/// Encodes `message` as a MAVLink 2 frame from `system_id`/`component_id` with `sequence`.
pub fn encode(system_id: u8, component_id: u8, sequence: u8, message: &MavMessage) -> Vec<u8> {
    let mut raw = MAVLinkV2MessageRaw::new();
    raw.serialize_message(
        MavHeader {
            system_id: system_id as u32,
            component_id,
            sequence,
        },
        message,
    );
    raw.raw_bytes().to_vec()
}

/// COMMAND_ACK for a command id the dialect may not define: encode with a stand-in id, then
/// write the real one into the payload and recompute the CRC.
pub fn encode_command_ack(
    system_id: u8,
    component_id: u8,
    sequence: u8,
    command_id: u16,
    ack: &crate::mavlink::dialect::COMMAND_ACK_DATA,
) -> Vec<u8> {
    use crate::mavlink::dialect::COMMAND_ACK_DATA;
    use mavlink::MessageData;
    let mut bytes = encode(
        system_id,
        component_id,
        sequence,
        &MavMessage::COMMAND_ACK(ack.clone()),
    );
    // v2 header is 10 bytes; the command id is the payload's first two bytes (little endian).
    let len = bytes[1] as usize;
    bytes[10..12].copy_from_slice(&command_id.to_le_bytes());
    let crc = mavlink::calculate_crc(&bytes[1..10 + len], COMMAND_ACK_DATA::EXTRA_CRC);
    bytes[10 + len..12 + len].copy_from_slice(&crc.to_le_bytes());
    bytes
}
