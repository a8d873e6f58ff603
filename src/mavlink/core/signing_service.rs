//! The signing microservice on the core: SETUP_SIGNING with ArduPilot's rules, the check of
//! every incoming frame, signing of every outgoing MAVLink 2 frame, the key's persistence and
//! the once-a-minute report of what was dropped. The policy itself is `super::super::signing`.

use super::*;
use crate::mavlink::signing::StoredSigning;

/// Dropped frames are reported at most this often (wall clock), µs.
const REPORT_EVERY_US: u64 = 60_000_000;

/// What the I/O layer knows of a link.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LinkInfo {
    /// The peer is on this machine (a first key is accepted only from such a link).
    pub loopback: bool,
    /// Unsigned frames are accepted on it (`--accept-unsigned`).
    pub trusted: bool,
}

impl MavlinkVehicle {
    /// A new peer, with what the I/O layer knows of it.
    pub fn add_link_with(&mut self, link: LinkId, info: LinkInfo) {
        let l = self.links.entry(link).or_default();
        l.info = info;
    }

    /// The wall clock now, µs since the Unix epoch (signing timestamps never fall behind it).
    pub fn set_wall_clock(&mut self, unix_us: u64, sysid: u8) {
        self.signing.set_wall_clock(unix_us);
        let drops = self.signing.drops();
        if drops.total() > self.drops_reported.total()
            && unix_us >= self.drops_reported_at + REPORT_EVERY_US
        {
            let text = format!(
                "Signing: dropped {} unsigned, {} bad, {} replayed, {} stale",
                drops.unsigned, drops.bad_signature, drops.replayed, drops.stale
            );
            tracing::warn!("{text}");
            self.status_text(sysid, Severity::Warning, &text);
            self.drops_reported = drops;
            self.drops_reported_at = unix_us;
        }
    }

    /// Whether every outgoing frame is signed and incoming ones are checked.
    pub fn signing_keyed(&self) -> bool {
        self.signing.is_keyed()
    }

    /// Frames dropped by the signing policy so far.
    pub fn signing_drops(&self) -> crate::mavlink::signing::DropCounts {
        self.signing.drops()
    }

    /// `--signing-key`: a key at start (persisted like one set over MAVLink).
    pub fn provision_key(&mut self, key: [u8; 32]) {
        let ts = self.signing.timestamp();
        self.signing.set_key(key, ts);
    }

    /// The key persisted in the state directory (TOML): restored one minute past its
    /// timestamp. Returns why it was not usable.
    pub fn restore_signing(&mut self, text: &str) -> Result<(), String> {
        let stored: StoredSigning = toml::from_str(text).map_err(|e| e.to_string())?;
        self.signing.restore(&stored)
    }

    /// The key and timestamp to persist, if they changed: Some(Some(toml)) to write,
    /// Some(None) to remove (signing turned off).
    pub fn take_signing_to_persist(&mut self) -> Option<Option<String>> {
        let stored = self.signing.take_to_persist()?;
        Some(stored.map(|s| toml::to_string(&s).unwrap_or_default()))
    }

    /// Whether `frame` from `link` may be handled under the signing policy.
    pub(super) fn signing_allows(&mut self, link: LinkId, frame: &Frame) -> bool {
        let trusted = self.links.get(&link).is_some_and(|l| l.info.trusted);
        self.signing.check(frame, trusted).is_ok()
    }

    /// Signs an outgoing frame for `link` (a no-op without a key).
    pub(super) fn sign_outgoing(&mut self, link: LinkId, bytes: &mut Vec<u8>) {
        if !self.signing.is_keyed() || bytes.len() < 10 {
            return;
        }
        let id = u32::from_le_bytes([bytes[7], bytes[8], bytes[9], 0]);
        let extra = <MavMessage as mavlink::Message>::extra_crc(id);
        self.signing.sign(bytes, (link.0 & 0xFF) as u8, extra);
    }

    /// SETUP_SIGNING, with ArduPilot's rules.
    pub(super) fn setup_signing(
        &mut self,
        link: LinkId,
        frame: &Frame,
        s: &SETUP_SIGNING_DATA,
        v: &SimVehicle,
    ) {
        let sysid = v.autopilot().sysid();
        let info = self.links.get(&link).map(|l| l.info).unwrap_or_default();
        let refusal = if v.autopilot().is_armed() {
            Some("ERROR: Won't setup signing when armed")
        } else if !self.signing.is_keyed() && !info.loopback {
            Some("Signing: a first key only from this machine (loopback)")
        } else if self.signing.is_keyed() && !info.trusted && !self.signing.signed_with_key(frame) {
            Some("Signing: a new key must be signed with the current one")
        } else {
            None
        };
        if let Some(text) = refusal {
            self.status_text(sysid, Severity::Error, text);
            return;
        }
        self.signing.set_key(s.secret_key, s.initial_timestamp);
        let text = if s.secret_key == [0u8; 32] {
            "Signing off"
        } else {
            "Signing on"
        };
        self.status_text(sysid, Severity::Notice, text);
    }
}
