//! MAVLink FTP without a file system: every request is answered at once with a NAK (file not
//! found), so that clients that try FTP first (MAVProxy's parameter download) fall back without
//! waiting for their timeout.

use crate::mavlink::dialect::{FILE_TRANSFER_PROTOCOL_DATA, MavMessage};
use crate::mavlink::outbox::{Outbox, Peer};

/// The NAK opcode and the "file not found" error code.
const NAK: u8 = 129;
const ERR_FILE_NOT_FOUND: u8 = 10;

/// The NAK for request `f` from `peer`.
pub fn answer(peer: Peer, f: &FILE_TRANSFER_PROTOCOL_DATA, out: &mut Outbox) {
    // Payload: seq (2), session, opcode, size, req_opcode, burst_complete, padding, offset (4),
    // data.
    let mut payload = [0u8; 251];
    let seq = u16::from_le_bytes([f.payload[0], f.payload[1]]).wrapping_add(1);
    payload[..2].copy_from_slice(&seq.to_le_bytes()); // reply = request + 1
    payload[2] = f.payload[2]; // session
    payload[3] = NAK;
    payload[4] = 1; // size: one error byte
    payload[5] = f.payload[3]; // the request's opcode
    payload[12] = ERR_FILE_NOT_FOUND;
    let reply = MavMessage::FILE_TRANSFER_PROTOCOL(FILE_TRANSFER_PROTOCOL_DATA {
        target_network: 0,
        target_system: peer.system,
        target_component: peer.component,
        payload,
    });
    out.send(peer.link, reply);
}
