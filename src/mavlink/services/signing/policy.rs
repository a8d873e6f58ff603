//! MAVLink 2 signing, with ArduPilot's policy (GCS_Signing.cpp), sans-IO.
//!
//! - A signed frame ends with link id, a 48-bit timestamp (10 µs since 2015-01-01) and the
//!   first 48 bits of SHA-256(key ‖ frame through CRC ‖ link id ‖ timestamp).
//! - Replay protection per (system, component, link id) stream, one table for every link, so
//!   a frame cannot be replayed onto another link; a new stream more than a minute behind our
//!   own timestamp is refused.
//! - While keyed, unsigned frames are dropped except RADIO_STATUS and RADIO, and on links the
//!   operator marked trusted (`--accept-unsigned`, like ArduPilot's first serial port).
//! - Our own timestamp never goes back: at least the wall clock, +1 for every frame we sign;
//!   after a restart one minute past the stored one, as ArduPilot does.
//! - The key and timestamp persist (the caller writes `to_persist` to the state directory).

// RADIO is deprecated in the XML, but old radio modems still inject it.
#![allow(deprecated)]

use std::collections::BTreeMap;

use mavlink::MessageData;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::mavlink::codec::{Frame, IFLAG_SIGNED, SignatureBlock};
use crate::mavlink::dialect::{RADIO_DATA, RADIO_STATUS_DATA};

/// 2015-01-01 00:00:00 UTC in Unix microseconds.
const EPOCH_2015_US: u64 = 1_420_070_400_000_000;
/// One minute in signing units (10 µs).
const ONE_MINUTE: u64 = 6_000_000;
/// Streams remembered at most; the stalest is forgotten beyond this (bounded memory).
const MAX_STREAMS: usize = 1024;
/// The timestamp is saved when it has moved this far since the last save (30 s).
const SAVE_EVERY: u64 = 3_000_000;

/// Why an incoming frame was dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rejected {
    Unsigned,
    BadSignature,
    Replayed,
    /// A new stream more than a minute behind.
    Stale,
}

/// Frames dropped since start, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DropCounts {
    pub unsigned: u64,
    pub bad_signature: u64,
    pub replayed: u64,
    pub stale: u64,
}

impl DropCounts {
    pub fn total(&self) -> u64 {
        self.unsigned + self.bad_signature + self.replayed + self.stale
    }
}

/// What persists in the state directory (`signing.toml`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub struct StoredSigning {
    /// 64 hex digits.
    pub secret_key: String,
    /// 10 µs units since 2015-01-01.
    pub timestamp: u64,
}

#[derive(Clone, Debug, Default)]
pub struct Signing {
    key: Option<[u8; 32]>,
    timestamp: u64,
    streams: BTreeMap<(u8, u8, u8), u64>,
    drops: DropCounts,
    saved_timestamp: u64,
    /// The key changed (or the timestamp moved enough): persist.
    dirty: bool,
}

/// The key MAVProxy's `signing setup PASSPHRASE` makes: SHA-256 of the passphrase.
pub fn key_from_passphrase(passphrase: &str) -> [u8; 32] {
    Sha256::digest(passphrase.as_bytes()).into()
}

/// A key file's text: 64 hex digits, or else a passphrase (MAVProxy's derivation).
pub fn key_from_file_text(text: &str) -> Result<[u8; 32], String> {
    let t = text.trim();
    if t.is_empty() {
        return Err("empty: write 64 hex digits or a passphrase".into());
    }
    if t.len() == 64 && t.chars().all(|c| c.is_ascii_hexdigit()) {
        let mut key = [0u8; 32];
        hex::decode_to_slice(t, &mut key).map_err(|e| e.to_string())?;
        return Ok(key);
    }
    Ok(key_from_passphrase(t))
}

/// Signing units (10 µs since 2015) of a Unix time in µs.
pub fn timestamp_of_unix_us(unix_us: u64) -> u64 {
    unix_us.saturating_sub(EPOCH_2015_US) / 10
}

fn digest(key: &[u8; 32], signed: &[u8], link_id: u8, timestamp: u64) -> [u8; 6] {
    let mut h = Sha256::new();
    h.update(key);
    h.update(signed);
    h.update([link_id]);
    h.update(&timestamp.to_le_bytes()[..6]);
    let out = h.finalize();
    out[..6].try_into().expect("SHA-256 is 32 bytes")
}

impl Signing {
    pub fn is_keyed(&self) -> bool {
        self.key.is_some()
    }

    pub fn drops(&self) -> DropCounts {
        self.drops
    }

    pub fn timestamp(&self) -> u64 {
        self.timestamp
    }

    /// The stored key, one minute past its stored timestamp (ArduPilot after a reboot).
    pub fn restore(&mut self, stored: &StoredSigning) -> Result<(), String> {
        let mut key = [0u8; 32];
        hex::decode_to_slice(stored.secret_key.trim(), &mut key)
            .map_err(|e| format!("secret_key: {e}"))?;
        self.install(key, stored.timestamp.saturating_add(ONE_MINUTE));
        self.saved_timestamp = self.timestamp;
        self.dirty = false;
        Ok(())
    }

    /// SETUP_SIGNING or `--signing-key`: a new key (all zeros: signing off) and a timestamp
    /// that ours will not fall below.
    pub fn set_key(&mut self, key: [u8; 32], initial_timestamp: u64) {
        self.install(key, initial_timestamp);
        self.dirty = true;
    }

    fn install(&mut self, key: [u8; 32], initial_timestamp: u64) {
        if key == [0u8; 32] {
            self.key = None;
            self.streams.clear();
            return;
        }
        self.key = Some(key);
        self.timestamp = self.timestamp.max(initial_timestamp);
        self.streams.clear();
    }

    /// The wall clock now (our timestamp is never behind it).
    pub fn set_wall_clock(&mut self, unix_us: u64) {
        self.timestamp = self.timestamp.max(timestamp_of_unix_us(unix_us));
        if self.key.is_some() && self.timestamp >= self.saved_timestamp + SAVE_EVERY {
            self.dirty = true;
        }
    }

    /// The key and timestamp to persist, if they changed (None also when signing was just
    /// turned off: the caller then removes the file, see `is_keyed`).
    pub fn take_to_persist(&mut self) -> Option<Option<StoredSigning>> {
        if !std::mem::take(&mut self.dirty) {
            return None;
        }
        self.saved_timestamp = self.timestamp;
        Some(self.key.map(|k| StoredSigning {
            secret_key: hex::encode(k),
            timestamp: self.timestamp,
        }))
    }

    /// Whether `frame`, from a link that is `trusted` (accepts unsigned frames), may be
    /// handled. Counts what it drops.
    pub fn check(&mut self, frame: &Frame, trusted: bool) -> Result<(), Rejected> {
        let Some(key) = self.key else {
            return Ok(());
        };
        let result = match &frame.signature {
            // Radio telemetry modems inject these unsigned (ArduPilot accepts them).
            None if trusted
                || matches!(frame.message_id, RADIO_STATUS_DATA::ID | RADIO_DATA::ID) =>
            {
                Ok(())
            }
            None => Err(Rejected::Unsigned),
            Some(sig) => self.verify(&key, frame, sig),
        };
        if let Err(r) = result {
            let d = &mut self.drops;
            match r {
                Rejected::Unsigned => d.unsigned += 1,
                Rejected::BadSignature => d.bad_signature += 1,
                Rejected::Replayed => d.replayed += 1,
                Rejected::Stale => d.stale += 1,
            }
        }
        result
    }

    /// Whether `frame` carries a valid signature with the current key (SETUP_SIGNING to a
    /// keyed vehicle must).
    pub fn signed_with_key(&self, frame: &Frame) -> bool {
        match (&self.key, &frame.signature) {
            (Some(key), Some(sig)) => {
                digest(key, &sig.signed, sig.link_id, sig.timestamp) == sig.signature
            }
            _ => false,
        }
    }

    fn verify(
        &mut self,
        key: &[u8; 32],
        frame: &Frame,
        sig: &SignatureBlock,
    ) -> Result<(), Rejected> {
        if digest(key, &sig.signed, sig.link_id, sig.timestamp) != sig.signature {
            return Err(Rejected::BadSignature);
        }
        let stream = (frame.system_id, frame.component_id, sig.link_id);
        match self.streams.get(&stream) {
            Some(&last) if sig.timestamp <= last => return Err(Rejected::Replayed),
            None if sig.timestamp + ONE_MINUTE < self.timestamp => return Err(Rejected::Stale),
            _ => {}
        }
        if !self.streams.contains_key(&stream) && self.streams.len() >= MAX_STREAMS {
            // Forget the stream heard from longest ago.
            if let Some(oldest) = self
                .streams
                .iter()
                .min_by_key(|(_, ts)| **ts)
                .map(|(k, _)| *k)
            {
                self.streams.remove(&oldest);
            }
        }
        self.streams.insert(stream, sig.timestamp);
        // A valid signature from the future moves our clock on (as ArduPilot does).
        self.timestamp = self.timestamp.max(sig.timestamp);
        Ok(())
    }

    /// Signs an encoded MAVLink 2 frame in place for link `link_id` (nothing without a key,
    /// or for a MAVLink 1 frame). `extra_crc` is the message's CRC seed.
    pub fn sign(&mut self, frame: &mut Vec<u8>, link_id: u8, extra_crc: u8) {
        let Some(key) = self.key else {
            return;
        };
        if frame.first() != Some(&0xFD) || frame.len() < 12 {
            return;
        }
        let len = frame[1] as usize;
        if frame.len() != 12 + len {
            return;
        }
        frame[2] |= IFLAG_SIGNED;
        let crc = mavlink::calculate_crc(&frame[1..10 + len], extra_crc);
        frame[10 + len..12 + len].copy_from_slice(&crc.to_le_bytes());
        self.timestamp += 1;
        let ts = self.timestamp;
        let sig = digest(&key, frame, link_id, ts);
        frame.push(link_id);
        frame.extend_from_slice(&ts.to_le_bytes()[..6]);
        frame.extend_from_slice(&sig);
    }
}
