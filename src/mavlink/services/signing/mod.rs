//! The signing microservice: SETUP_SIGNING with ArduPilot's rules, the check of every incoming
//! frame before any other service sees it, the signature on every outgoing MAVLink 2 frame, the
//! key's persistence and the once-a-minute report of what was dropped. The arithmetic and
//! ArduPilot's acceptance policy are `policy`.

use crate::mavlink::codec::Frame;
use crate::mavlink::dialect::{MavMessage, SETUP_SIGNING_DATA};
use crate::mavlink::outbox::{LinkId, Outbox};
use crate::vehicle::Severity;

mod policy;

pub use policy::{
    DropCounts, Rejected, Signing, StoredSigning, key_from_file_text, key_from_passphrase,
    timestamp_of_unix_us,
};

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

#[derive(Clone, Debug, Default)]
pub struct SigningService {
    signing: Signing,
    /// What the last report of dropped frames said, and when (wall clock, µs).
    drops_reported: DropCounts,
    drops_reported_at: u64,
}

impl SigningService {
    /// Whether every outgoing frame is signed and incoming ones are checked.
    pub fn is_keyed(&self) -> bool {
        self.signing.is_keyed()
    }

    /// Frames dropped by the policy so far.
    pub fn drops(&self) -> DropCounts {
        self.signing.drops()
    }

    /// The wall clock now, µs since the Unix epoch (our timestamps never fall behind it); says
    /// what was dropped since the last report, at most once a minute.
    pub fn set_wall_clock(&mut self, unix_us: u64, out: &mut Outbox) {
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
            out.text(Severity::Warning, text);
            self.drops_reported = drops;
            self.drops_reported_at = unix_us;
        }
    }

    /// `--signing-key`: a key at start (persisted like one set over MAVLink).
    pub fn provision_key(&mut self, key: [u8; 32]) {
        let ts = self.signing.timestamp();
        self.signing.set_key(key, ts);
    }

    /// The key persisted in the state directory (TOML): restored one minute past its
    /// timestamp. Returns why it was not usable.
    pub fn restore(&mut self, text: &str) -> Result<(), String> {
        let stored: StoredSigning = toml::from_str(text).map_err(|e| e.to_string())?;
        self.signing.restore(&stored)
    }

    /// The key and timestamp to persist, if they changed: Some(Some(toml)) to write,
    /// Some(None) to remove (signing turned off).
    pub fn take_to_persist(&mut self) -> Option<Option<String>> {
        let stored = self.signing.take_to_persist()?;
        Some(stored.map(|s| toml::to_string(&s).unwrap_or_default()))
    }

    /// Whether `frame`, from a link with `info`, may be handled under the policy.
    pub fn allows(&mut self, frame: &Frame, info: LinkInfo) -> bool {
        self.signing.check(frame, info.trusted).is_ok()
    }

    /// Signs an encoded frame for `link` (a no-op without a key).
    pub fn sign(&mut self, link: LinkId, bytes: &mut Vec<u8>) {
        if !self.signing.is_keyed() || bytes.len() < 10 {
            return;
        }
        let id = u32::from_le_bytes([bytes[7], bytes[8], bytes[9], 0]);
        let extra = <MavMessage as mavlink::Message>::extra_crc(id);
        self.signing.sign(bytes, (link.0 & 0xFF) as u8, extra);
    }

    /// SETUP_SIGNING in `frame`, from a link with `info`, with ArduPilot's rules.
    pub fn setup(
        &mut self,
        frame: &Frame,
        s: &SETUP_SIGNING_DATA,
        info: LinkInfo,
        armed: bool,
        out: &mut Outbox,
    ) {
        let keyed = self.signing.is_keyed();
        let refusal = if armed {
            Some("ERROR: Won't setup signing when armed")
        } else if !keyed && !info.loopback {
            Some("Signing: a first key only from this machine (loopback)")
        } else if keyed && !info.trusted && !self.signing.signed_with_key(frame) {
            Some("Signing: a new key must be signed with the current one")
        } else {
            None
        };
        if let Some(text) = refusal {
            out.text(Severity::Error, text);
            return;
        }
        self.signing.set_key(s.secret_key, s.initial_timestamp);
        let text = if s.secret_key == [0u8; 32] {
            "Signing off"
        } else {
            "Signing on"
        };
        out.text(Severity::Notice, text);
    }
}
