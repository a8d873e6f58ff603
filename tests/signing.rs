//! MAVLink 2 signing as ArduPilot does it, in virtual time with real frames: SETUP_SIGNING's
//! rules, every outgoing frame signed, unsigned / wrong-key / replayed frames dropped and
//! counted, RADIO_STATUS and trusted links excepted, the key and timestamp persisted and
//! restored a minute on.
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::Gcs;
use firedrone_sitl::mavlink::codec::{encode, split_datagram};
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::mavlink::signing::{Signing, key_from_file_text, key_from_passphrase};
use firedrone_sitl::mavlink::{LinkId, LinkInfo, MavlinkVehicle};
use mavlink::{Message, MessageData};
use sha2::{Digest, Sha256};

const KEY: [u8; 32] = [7u8; 32];
const OTHER_KEY: [u8; 32] = [9u8; 32];
/// 2026-12-15 in Unix µs (the wall clock the tests run at).
const NOW_US: u64 = 1_797_292_800_000_000;

/// A ground station that can sign what it sends.
struct SignedGcs {
    g: Gcs,
    signer: Signing,
    seq: u8,
}

impl SignedGcs {
    fn new() -> Self {
        let mut g = Gcs::new();
        // This GCS is on the same machine (a first key is accepted only from loopback).
        g.core.add_link_with(
            g.link,
            LinkInfo {
                loopback: true,
                trusted: false,
            },
        );
        g.core.set_wall_clock(NOW_US, 1);
        g.run(1.0);
        g.take();
        Self {
            g,
            signer: Signing::default(),
            seq: 0,
        }
    }

    /// The bytes of `msg` from this GCS (system 255), signed with `key` (None: unsigned).
    fn frame(&mut self, msg: &MavMessage, key: Option<[u8; 32]>) -> Vec<u8> {
        self.seq = self.seq.wrapping_add(1);
        let mut bytes = encode(255, 190, self.seq, msg);
        if let Some(k) = key {
            self.signer.set_key(k, 0);
            self.signer.set_wall_clock(NOW_US);
            self.signer
                .sign(&mut bytes, 3, MavMessage::extra_crc(msg.message_id()));
        }
        bytes
    }

    fn send(&mut self, msg: &MavMessage, key: Option<[u8; 32]>) -> Vec<u8> {
        let bytes = self.frame(msg, key);
        self.g.send_bytes(&bytes);
        bytes
    }

    fn setup_signing(&mut self, secret: [u8; 32], key: Option<[u8; 32]>) {
        let msg = MavMessage::SETUP_SIGNING(SETUP_SIGNING_DATA {
            initial_timestamp: 0,
            target_system: 1,
            target_component: 1,
            secret_key: secret,
        });
        self.send(&msg, key);
    }

    /// ARM via COMMAND_LONG; the results of the ACKs that came back.
    fn arm(&mut self, key: Option<[u8; 32]>) -> Vec<MavResult> {
        let c = common::gcs::command_long(
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        self.send(&MavMessage::COMMAND_LONG(c), key);
        self.g.acks().iter().map(|a| a.result).collect()
    }
}

#[test]
fn keys_from_files_are_hex_or_mavproxy_passphrases() {
    let hex = "07".repeat(32);
    assert_eq!(key_from_file_text(&format!("{hex}\n")).unwrap(), KEY);
    let k = key_from_file_text("correct horse battery staple\n").unwrap();
    assert_eq!(k, key_from_passphrase("correct horse battery staple"));
    let expected: [u8; 32] = Sha256::digest(b"correct horse battery staple").into();
    assert_eq!(k, expected);
    assert!(key_from_file_text("  \n").is_err());
}

#[test]
fn a_keyed_vehicle_signs_everything_and_obeys_only_signed_commands() {
    let mut s = SignedGcs::new();
    s.setup_signing(KEY, None); // first key, unsigned, from loopback: accepted
    assert!(s.g.core.signing_keyed());
    // Everything the vehicle sends now is signed with the key.
    s.g.take();
    for _ in 0..1000 {
        s.g.vehicle.step();
    }
    s.g.core.poll(&mut s.g.vehicle);
    let mut frames = 0;
    for out in s.g.core.take_outgoing() {
        let mut at = 0;
        while at < out.bytes.len() {
            let len = 12 + out.bytes[at + 1] as usize + 13;
            assert!(
                common::gcs::signed_with(&out.bytes[at..at + len], &KEY),
                "frame {frames}"
            );
            at += len;
            frames += 1;
        }
    }
    assert!(frames > 15, "{frames} frames at one poll");
    s.g.take();
    let mode = MavMessage::COMMAND_LONG(common::gcs::command_long(
        MavCmd::MAV_CMD_DO_SET_MODE,
        [1.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ));
    s.send(&mode, None); // unsigned: dropped, no ACK
    assert!(s.g.acks().is_empty());
    assert_ne!(
        s.g.vehicle.autopilot().mode(),
        firedrone_sitl::vehicle::FlightMode::Guided
    );
    s.send(&mode, Some(KEY));
    assert_eq!(s.g.acks().len(), 1);
    assert_eq!(
        s.g.vehicle.autopilot().mode(),
        firedrone_sitl::vehicle::FlightMode::Guided
    );
    // Unsigned and wrong-key commands are ignored: no ACK, not armed.
    assert!(s.arm(None).is_empty());
    assert!(s.arm(Some(OTHER_KEY)).is_empty());
    assert!(!s.g.vehicle.autopilot().is_armed());
    // The same signed bytes twice: obeyed once, the replay dropped.
    let c = common::gcs::command_long(
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let bytes = s.frame(&MavMessage::COMMAND_LONG(c), Some(KEY));
    s.g.send_bytes(&bytes);
    assert_eq!(s.g.acks().len(), 1);
    assert!(s.g.vehicle.autopilot().is_armed());
    s.g.send_bytes(&bytes);
    assert!(s.g.acks().is_empty(), "a replay gets no answer");
    let d = s.g.core.signing_drops();
    assert!(
        d.unsigned >= 2 && d.bad_signature >= 1 && d.replayed == 1,
        "{d:?}"
    );
    // RADIO_STATUS is accepted unsigned (as ArduPilot does); nothing to assert but no drop.
    let before = s.g.core.signing_drops().total();
    s.send(
        &MavMessage::RADIO_STATUS(RADIO_STATUS_DATA::default()),
        None,
    );
    assert_eq!(s.g.core.signing_drops().total(), before);
    // The drops are reported once a minute as a STATUSTEXT.
    s.g.core.set_wall_clock(NOW_US + 61_000_000, 1);
    s.g.run(0.1);
    let texts = Gcs::status_texts(&s.g.take());
    assert!(
        texts.iter().any(|t| t.starts_with("Signing: dropped")),
        "{texts:?}"
    );
}

#[test]
fn setup_signing_follows_arducopters_rules() {
    // Armed: refused with ArduPilot's text.
    let mut s = SignedGcs::new();
    assert_eq!(s.g.set_mode(4), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(s.g.arm(), MavResult::MAV_RESULT_ACCEPTED);
    s.g.take();
    s.setup_signing(KEY, None);
    assert!(!s.g.core.signing_keyed());
    let texts = Gcs::status_texts(&s.g.take());
    assert!(
        texts.contains(&"ERROR: Won't setup signing when armed".to_string()),
        "{texts:?}"
    );

    // From another machine, the first key is refused.
    let mut s = SignedGcs::new();
    s.g.core.add_link_with(s.g.link, LinkInfo::default());
    s.setup_signing(KEY, None);
    assert!(!s.g.core.signing_keyed());

    // Keyed: a new key unsigned is dropped; signed with the wrong key too; with the current
    // key it is taken; a signed zero key turns signing off.
    let mut s = SignedGcs::new();
    s.setup_signing(KEY, None);
    s.setup_signing(OTHER_KEY, None);
    s.setup_signing(OTHER_KEY, Some(OTHER_KEY));
    assert!(s.arm(Some(OTHER_KEY)).is_empty(), "still the first key");
    s.setup_signing(OTHER_KEY, Some(KEY));
    s.g.take();
    assert_eq!(s.arm(Some(OTHER_KEY)).len(), 1, "the new key is the key");
    assert!(s.arm(Some(KEY)).is_empty(), "the old one is not");
}

#[test]
fn a_signed_zero_key_turns_signing_off() {
    let mut s = SignedGcs::new();
    s.setup_signing(KEY, None);
    assert!(s.g.core.signing_keyed());
    s.setup_signing([0u8; 32], Some(KEY));
    assert!(!s.g.core.signing_keyed());
    assert_eq!(
        s.g.set_mode(4),
        MavResult::MAV_RESULT_ACCEPTED,
        "unsigned obeyed again"
    );
    assert_eq!(
        s.g.core.take_signing_to_persist(),
        Some(None),
        "the key file goes"
    );
}

#[test]
fn the_key_survives_a_restart_a_minute_on() {
    let mut s = SignedGcs::new();
    s.setup_signing(KEY, None);
    let Some(Some(text)) = s.g.core.take_signing_to_persist() else {
        panic!("persisted")
    };
    assert!(text.contains(&"07".repeat(32)), "{text}");
    let mut core = MavlinkVehicle::new(0);
    core.restore_signing(&text).unwrap();
    assert!(core.signing_keyed());
    // Frames signed a minute before the stored timestamp on a new stream are refused as stale;
    // fresh ones are obeyed.
    let mut g = Gcs::with(
        s.g.vehicle.rebooted().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    g.core = core;
    g.core.add_link(LinkId(1));
    let mut signer = Signing::default();
    signer.set_key(KEY, 0);
    signer.set_wall_clock(NOW_US - 120_000_000);
    let c = common::gcs::command_long(
        MavCmd::MAV_CMD_DO_SET_MODE,
        [1.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let msg = MavMessage::COMMAND_LONG(c);
    let mut old = encode(255, 190, 1, &msg);
    signer.sign(&mut old, 2, MavMessage::extra_crc(msg.message_id()));
    g.core.set_wall_clock(NOW_US, 1);
    for f in split_datagram(&old) {
        g.core.handle(g.link, &f, &mut g.vehicle);
    }
    assert_eq!(g.core.signing_drops().stale, 1);
    signer.set_wall_clock(NOW_US + 120_000_000);
    let mut fresh = encode(255, 190, 2, &msg);
    signer.sign(&mut fresh, 2, MavMessage::extra_crc(msg.message_id()));
    for f in split_datagram(&fresh) {
        g.core.handle(g.link, &f, &mut g.vehicle);
    }
    assert_eq!(
        g.vehicle.autopilot().mode(),
        firedrone_sitl::vehicle::FlightMode::Guided
    );
    let _ = COMMAND_LONG_DATA::ID;
}

#[test]
fn a_trusted_link_may_send_unsigned() {
    let mut s = SignedGcs::new();
    s.setup_signing(KEY, None);
    s.g.core.add_link_with(
        s.g.link,
        LinkInfo {
            loopback: true,
            trusted: true,
        },
    );
    assert_eq!(s.g.set_mode(4), MavResult::MAV_RESULT_ACCEPTED);
}

/// The binary with `args` and a fresh state directory; its exit status and stderr if it ends
/// within `wait`, else None (it was started and is then killed).
fn start_binary(args: &[&str], wait: std::time::Duration) -> Option<(i32, String)> {
    use std::io::Read;
    let state = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
        .args(args)
        .arg("--state-dir")
        .arg(state.path())
        .args(["--video", "none"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + wait;
    while std::time::Instant::now() < deadline {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            child
                .stderr
                .take()
                .unwrap()
                .read_to_string(&mut err)
                .unwrap();
            return Some((status.code().unwrap_or(-1), err));
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

#[test]
fn remote_listening_without_a_key_does_not_start() {
    let port = common::sitl::free_port().to_string();
    // Bound on every address (reachable from other hosts), no key: refused, saying how.
    let listen = format!("tcp:0.0.0.0:{port}");
    let base = [
        "run",
        "--out",
        "none",
        "--listen",
        &listen,
        "--allow-remote",
    ];
    let (code, err) =
        start_binary(&base, std::time::Duration::from_secs(10)).expect("it exits at once");
    assert_ne!(code, 0);
    assert!(
        err.contains("--signing-key") && err.contains("signing"),
        "{err}"
    );
    // With a key it starts (it is still running after a second).
    let dir = tempfile::tempdir().unwrap();
    let key = dir.path().join("key.txt");
    std::fs::write(&key, "a passphrase for the crew\n").unwrap();
    let mut with_key: Vec<&str> = base.to_vec();
    with_key.extend(["--signing-key", key.to_str().unwrap()]);
    assert!(start_binary(&with_key, std::time::Duration::from_secs(1)).is_none());
    // --insecure starts too, with a warning.
    let mut insecure: Vec<&str> = base.to_vec();
    insecure.push("--insecure");
    assert!(start_binary(&insecure, std::time::Duration::from_secs(1)).is_none());
    // A bad key file is named.
    std::fs::write(&key, "\n").unwrap();
    let (code, err) = start_binary(&with_key, std::time::Duration::from_secs(10)).unwrap();
    assert_ne!(code, 0);
    assert!(err.contains("key.txt"), "{err}");
}
