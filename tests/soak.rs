//! The hostile-input soak (issue 12, part 2): seeded streams of valid, mutated and random
//! MAVLink frames fed through the sans-IO core while the vehicle holds a GUIDED position at 10 m
//! in the paper's world, and a share of them through the binary's UDP and TCP listeners.
//!
//! The generator: every message of the dialect in turn (`MavMessage::random_message_from_id`,
//! the fields drawn by `arbitrary` from a seeded ChaCha8 stream), sent as MAVLink 2 or 1, and
//! the same frames with bit flips, truncations, wrong CRCs, signed flags with bad 13-byte
//! signatures, 32-bit system ids, header lengths larger than the data, raw payload bytes that
//! make out-of-range enums, command ids the dialect lacks, huge counts (MISSION_COUNT 65535,
//! PARAM_REQUEST_READ index 32767, −1 with unknown names, MISSION_REQUEST 65535, stream rates
//! 65535 Hz), random garbage, empty and 65,000-byte datagrams, and several frames in one
//! datagram or stream write. Stream links see the bytes in random chunks, so frames arrive
//! split anywhere.
//!
//! The hostile senders are never the GCS (SYSID_MYGCS 255), and a frame that is a legitimate
//! order to this vehicle is filtered out before the core sees it (`moves_vehicle`): the 5 cm
//! hold then means that nothing else can move it. The filtered kinds are COMMAND_LONG,
//! COMMAND_INT (also raw, with an enum the dialect cannot decode but a known command), SET_MODE,
//! SET_POSITION_TARGET_LOCAL_NED, SET_POSITION_TARGET_GLOBAL_INT, PARAM_SET, MISSION_SET_CURRENT,
//! SETUP_SIGNING and MISSION_ITEM(_INT) with current = 2 (a guided go-to), addressed to system
//! 0 or 1 and component 0 or 1, and anything from system 255 (its HEARTBEAT arms the GCS
//! failsafe, its MANUAL_CONTROL and RC override are sticks). The generator aims the valid ones
//! at other systems, so the core still sees them and must ignore them; the filter only catches
//! what a mutation or a CRC collision happens to turn into one (a handful in a million).
//!
//! The second half of the core soak runs with a signing key: then nothing hostile may be
//! answered at all, every frame but the exempt ones (our own ids, unsigned RADIO_STATUS and
//! RADIO) must be counted as dropped, the GCS's signed requests must be answered, and their
//! replays, on its link or another, dropped. The socket share goes to two binaries, one without
//! a key and one with `--signing-key`.
//!
//! Asserted: no panic (each frame is handled under `catch_unwind`; a panic reports the seed, the
//! input number and the frame in hex), no hang (a watchdog thread allows `BATCH_BUDGET` per
//! 1,000 inputs), replies per input bounded (`MAX_REPLIES_PER_LINK` × links; PARAM_REQUEST_LIST
//! answers with every parameter and is bounded apart), peak memory growth below 64 MiB (VmHWM
//! and VmRSS, sampled), the hold within 5 cm at every physics step, every message id generated,
//! the signing counts, and the binaries alive, answering and disarmed after their share.
//!
//! `legitimate_orders_with_garbage_fields_never_panic` sends the filtered orders, from the GCS,
//! with garbage fields (NaN, infinities, extremes), to a flying vehicle: no panic, replies
//! bounded, and the simulated state stays finite. On a failure it replays its log and cuts it
//! down to the few orders that cause it, which it prints. The two bugs it found (a
//! SET_MESSAGE_INTERVAL long enough to overflow the schedule; model parameters that made the
//! state NaN) are fixed and its orders reach them.
//!
//! `FIREDRONE_SOAK_FRAMES` (default 50,000; the orders test sends a fifth as many orders) and
//! `FIREDRONE_SOAK_SEED` (default 12) choose the run; the report prints with `--nocapture`. The
//! million-frame soak:
//!
//! ```sh
//! FIREDRONE_SOAK_FRAMES=1000000 cargo test --release --test soak -- --nocapture
//! ```
#![allow(deprecated)]

mod common;

use std::collections::BTreeMap;
use std::convert::Infallible;
use std::fmt::Write as _;
use std::io::{Read, Write};
use std::net::{TcpStream, UdpSocket};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use ::rand::{Rng, RngCore, SeedableRng};
use common::gcs::Gcs;
use common::sitl::{Sitl, free_port, is_version_ack, run_command, udp_wait};
use firedrone_sitl::mavlink::codec::{Frame, FrameSplitter, split_datagram};
use firedrone_sitl::mavlink::dialect::arbitrary::{Arbitrary, Unstructured};
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::mavlink::signing::Signing;
use firedrone_sitl::mavlink::{LinkId, MavlinkVehicle};
use firedrone_sitl::params::PARAMS;
use mavlink::{MAVLinkV1MessageRaw, MAVLinkV2MessageRaw, MavHeader, Message, MessageData};
use rand_chacha::ChaCha8Rng;

const DEFAULT_FRAMES: u64 = 50_000;
const DEFAULT_SEED: u64 = 12;
/// The vehicle's system id and the GCS's (SYSID_MYGCS).
const VEHICLE: u8 = 1;
const GCS_SYSID: u8 = 255;
/// Inputs between physics steps (1 kHz), and steps between polls, as the real loop's 10 ms.
const INPUTS_PER_STEP: u64 = 4;
const STEPS_PER_POLL: u64 = 10;
/// The watchdog's allowance for one batch of `BATCH` inputs (debug builds do a batch in well
/// under a second).
const BATCH: u64 = 1_000;
const BATCH_BUDGET: Duration = Duration::from_secs(30);
/// Replies one input frame may cause on each link (an ACK, a STATUSTEXT in up to 4 chunks that
/// goes to every link, a HEARTBEAT on a change, MISSION_CURRENT...).
const MAX_REPLIES_PER_LINK: usize = 8;
/// How far the hold may wander, m, and how much the process may grow, KiB.
const HOLD_TOLERANCE_M: f64 = 0.05;
const MAX_GROWTH_KIB: u64 = 64 * 1024;
/// Hostile links on the core: datagram peers and stream (TCP-like) peers, besides the GCS's.
const DATAGRAM_LINKS: u64 = 4;
const STREAM_LINKS: u64 = 3;
/// The socket share: 1 % of the inputs, at least 2,000 and at most 5,000, sent at this rate.
const SOCKET_INPUTS: (u64, u64) = (2_000, 5_000);
const SOCKET_RATE_PER_S: u64 = 10_000;

/// The second half of the core soak runs with this signing key (`MavlinkVehicle::provision_key`),
/// and so does the second half of the socket share (`--signing-key`); the GCS signs with it.
const SOAK_KEY: [u8; 32] = *b"firedrone hostile-input soak key";
/// The wall clock the keyed half starts at (µs since the Unix epoch; any fixed time will do).
const WALL_CLOCK_US: u64 = 1_781_000_000_000_000;
/// While keyed, the GCS sends a signed request every this many inputs, and the hostile links
/// replay it.
const SIGNED_EVERY: u64 = 500;

/// One soak at a time in this process, so that its memory figures are its own.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn env_u64(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v
            .trim()
            .replace('_', "")
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v}: not a whole number")),
        Err(_) => default,
    }
}

fn frames() -> u64 {
    env_u64("FIREDRONE_SOAK_FRAMES", DEFAULT_FRAMES)
}

fn seed() -> u64 {
    env_u64("FIREDRONE_SOAK_SEED", DEFAULT_SEED)
}

// ---------------------------------------------------------------------------------------------
// The generator.

/// ChaCha8 as the rand 0.10 generator that the bindings' `random_message_from_id` takes (it
/// fills 1,024 bytes from it and hands them to `arbitrary::Unstructured`).
struct Feed(ChaCha8Rng);

impl firedrone_sitl::mavlink::dialect::rand::TryRng for Feed {
    type Error = Infallible;
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(self.0.next_u32())
    }
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(self.0.next_u64())
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        self.0.fill_bytes(dst);
        Ok(())
    }
}

/// What an input is, for the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    ValidV2,
    ValidV1,
    Aimed,
    UnknownEnum,
    BitFlips,
    Truncated,
    WrongCrc,
    BadSignature,
    SignedNoSignature,
    Sysid32,
    HugeLength,
    RawPayload,
    Garbage,
    Empty,
    Jumbo,
    Concatenated,
}

struct Input {
    kind: Kind,
    bytes: Vec<u8>,
    /// Sent on a stream link (in random chunks) rather than as one datagram.
    stream: bool,
}

struct Generator {
    /// Decisions: which input, which mutation, where.
    rng: ChaCha8Rng,
    /// Field contents, through `arbitrary`.
    feed: Feed,
    ids: &'static [u32],
    /// Next id in round robin over `ids`, so that every id comes once in each cycle.
    next_id: usize,
    /// Valid messages generated, by id.
    coverage: BTreeMap<u32, u64>,
    sequence: u8,
}

fn interesting_f32(rng: &mut ChaCha8Rng) -> f32 {
    const VALUES: [f32; 14] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        2.0,
        4.0,
        10.0,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MAX,
        f32::MIN,
        1e-40,
        65535.0,
    ];
    if rng.random_bool(0.5) {
        VALUES[rng.random_range(0..VALUES.len())]
    } else {
        f32::from_bits(rng.next_u32())
    }
}

impl Generator {
    fn new(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        let mut fields = ChaCha8Rng::seed_from_u64(seed);
        fields.set_stream(2);
        Self {
            rng,
            feed: Feed(fields),
            ids: MavMessage::all_ids(),
            next_id: 0,
            coverage: BTreeMap::new(),
            sequence: 0,
        }
    }

    /// A value of `T` from 1,024 bytes of the field stream.
    fn arb<T: for<'a> Arbitrary<'a> + Default>(&mut self) -> T {
        let mut buf = [0u8; 1024];
        self.feed.0.fill_bytes(&mut buf);
        T::arbitrary(&mut Unstructured::new(&buf)).unwrap_or_default()
    }

    /// A random valid message of the next id, aimed as `aim` says.
    fn message(&mut self) -> MavMessage {
        let id = self.ids[self.next_id];
        self.next_id = (self.next_id + 1) % self.ids.len();
        let mut m = MavMessage::random_message_from_id(id, &mut self.feed)
            .unwrap_or_else(|| panic!("no random message for id {id}"));
        *self.coverage.entry(id).or_default() += 1;
        self.aim(&mut m);
        m
    }

    /// Targets: the orders this vehicle would obey go to other systems; everything else to us
    /// (system 1 or broadcast) most of the time, so that the core's handlers run.
    fn aim(&mut self, m: &mut MavMessage) {
        let order = is_order(m);
        let pick = self.rng.random_range(0..10u8);
        let system = if order {
            self.rng.random_range(2..=255u8)
        } else {
            match pick {
                0..4 => VEHICLE,
                4..7 => 0,
                _ => self.rng.random(),
            }
        };
        if let Some(t) = m.target_system_id_mut() {
            *t = system;
        }
        let component = match self.rng.random_range(0..10u8) {
            0..4 => 1,
            4..7 => 0,
            _ => self.rng.random(),
        };
        if let Some(c) = m.target_component_id_mut() {
            *c = component;
        }
        match m {
            // current = 2 is a guided go-to: keep these mission-upload items.
            MavMessage::MISSION_ITEM(i) if i.current == 2 => i.current = 0,
            MavMessage::MISSION_ITEM_INT(i) if i.current == 2 => i.current = 0,
            MavMessage::MANUAL_CONTROL(c) if pick < 5 => c.target = VEHICLE,
            _ => {}
        }
    }

    /// A hostile sender: never the GCS; now and then our own ids.
    fn sender(&mut self) -> (u8, u8) {
        match self.rng.random_range(0..20u8) {
            0 => (VEHICLE, 1),
            1 => (VEHICLE, self.rng.random_range(2..=255)),
            _ => (self.rng.random_range(2..=254), self.rng.random()),
        }
    }

    fn header(&mut self) -> MavHeader {
        let (system, component) = self.sender();
        self.sequence = self.sequence.wrapping_add(1);
        MavHeader {
            system_id: system as u32,
            component_id: component,
            sequence: self.sequence,
        }
    }

    fn v2(&mut self, m: &MavMessage) -> Vec<u8> {
        let header = self.header();
        encode_v2(header, m)
    }

    fn valid_v2(&mut self) -> Vec<u8> {
        let m = self.message();
        self.v2(&m)
    }

    /// MAVLink 1 where the id fits in its byte, else 2.
    fn valid_v1(&mut self) -> Vec<u8> {
        let m = self.message();
        if m.message_id() > 255 {
            return self.v2(&m);
        }
        let mut raw = MAVLinkV1MessageRaw::new();
        raw.serialize_message(self.header(), &m);
        raw.raw_bytes().to_vec()
    }

    /// Protocol messages aimed at this vehicle that are not orders: huge counts and indices,
    /// stream rates, time sync, FTP, parameter and mission reads, sticks from a non-GCS system.
    fn aimed(&mut self) -> Vec<u8> {
        let target_component = if self.rng.random_bool(0.5) { 1 } else { 0 };
        let count = |rng: &mut ChaCha8Rng| match rng.random_range(0..4u8) {
            0 => u16::MAX,
            1 => 0,
            2 => rng.random_range(1..10),
            _ => rng.random(),
        };
        let m = match self.rng.random_range(0..15u8) {
            0 | 1 => {
                let mut d: MISSION_COUNT_DATA = self.arb();
                d.count = count(&mut self.rng);
                d.target_system = VEHICLE;
                d.target_component = target_component;
                if self.rng.random_bool(0.7) {
                    d.mission_type = MavMissionType::MAV_MISSION_TYPE_MISSION;
                }
                MavMessage::MISSION_COUNT(d)
            }
            2 | 3 => {
                let mut d: PARAM_REQUEST_READ_DATA = self.arb();
                d.param_index = match self.rng.random_range(0..4u8) {
                    0 => i16::MAX,
                    1 => i16::MIN,
                    2 => -1, // by name: an unknown one (printable garbage)
                    _ => self.rng.random(),
                };
                d.target_system = VEHICLE;
                d.target_component = target_component;
                MavMessage::PARAM_REQUEST_READ(d)
            }
            4 => {
                let mut d: MISSION_REQUEST_INT_DATA = self.arb();
                d.seq = count(&mut self.rng);
                d.target_system = VEHICLE;
                d.target_component = target_component;
                MavMessage::MISSION_REQUEST_INT(d)
            }
            5 => {
                let mut d: MISSION_REQUEST_DATA = self.arb();
                d.seq = count(&mut self.rng);
                d.target_system = VEHICLE;
                d.target_component = target_component;
                MavMessage::MISSION_REQUEST(d)
            }
            6 => {
                let mut d: MISSION_ITEM_INT_DATA = self.arb();
                d.seq = count(&mut self.rng);
                d.current = 0;
                d.target_system = VEHICLE;
                d.target_component = target_component;
                d.mission_type = MavMissionType::MAV_MISSION_TYPE_MISSION;
                MavMessage::MISSION_ITEM_INT(d)
            }
            7 => {
                let mut d: REQUEST_DATA_STREAM_DATA = self.arb();
                if self.rng.random_bool(0.5) {
                    d.req_message_rate = u16::MAX;
                }
                d.target_system = VEHICLE;
                d.target_component = target_component;
                MavMessage::REQUEST_DATA_STREAM(d)
            }
            8 => {
                let mut d: TIMESYNC_DATA = self.arb();
                d.tc1 = 0;
                MavMessage::TIMESYNC(d)
            }
            9 => {
                let mut d: FILE_TRANSFER_PROTOCOL_DATA = self.arb();
                d.target_system = VEHICLE;
                d.target_component = target_component;
                MavMessage::FILE_TRANSFER_PROTOCOL(d)
            }
            10 => {
                let mut d: MANUAL_CONTROL_DATA = self.arb();
                d.target = VEHICLE;
                MavMessage::MANUAL_CONTROL(d)
            }
            11 => {
                let mut d: RC_CHANNELS_OVERRIDE_DATA = self.arb();
                d.target_system = VEHICLE;
                d.target_component = target_component;
                MavMessage::RC_CHANNELS_OVERRIDE(d)
            }
            12 => {
                let mut d: HEARTBEAT_DATA = self.arb();
                d.mavtype = MavType::MAV_TYPE_GCS;
                MavMessage::HEARTBEAT(d)
            }
            13 => {
                let mut d: MISSION_ACK_DATA = self.arb();
                d.target_system = VEHICLE;
                d.target_component = target_component;
                MavMessage::MISSION_ACK(d)
            }
            _ => {
                let mut d: MISSION_CLEAR_ALL_DATA = self.arb();
                d.target_system = VEHICLE;
                d.target_component = target_component;
                MavMessage::MISSION_CLEAR_ALL(d)
            }
        };
        self.v2(&m)
    }

    /// COMMAND_LONG or COMMAND_INT with a command id the dialect lacks (answered UNSUPPORTED),
    /// or a MISSION_ITEM_INT with an unknown command or frame: enums out of range, aimed at us.
    fn unknown_enum(&mut self) -> Vec<u8> {
        let unknown_command = |rng: &mut ChaCha8Rng| loop {
            let id: u16 = rng.random();
            if <MavCmd as num_traits::FromPrimitive>::from_u16(id).is_none() {
                return id;
            }
        };
        let (m, offset_value): (MavMessage, Vec<(usize, Vec<u8>)>) =
            match self.rng.random_range(0..3u8) {
                0 => {
                    let mut d: COMMAND_LONG_DATA = self.arb();
                    d.target_system = VEHICLE;
                    d.target_component = 1;
                    let id = unknown_command(&mut self.rng);
                    (
                        MavMessage::COMMAND_LONG(d),
                        vec![(28, id.to_le_bytes().to_vec())],
                    )
                }
                1 => {
                    let mut d: COMMAND_INT_DATA = self.arb();
                    d.target_system = VEHICLE;
                    d.target_component = 1;
                    let id = unknown_command(&mut self.rng);
                    (
                        MavMessage::COMMAND_INT(d),
                        vec![(28, id.to_le_bytes().to_vec())],
                    )
                }
                _ => {
                    let mut d: MISSION_ITEM_INT_DATA = self.arb();
                    d.target_system = VEHICLE;
                    d.target_component = 1;
                    d.current = 0;
                    d.mission_type = MavMissionType::MAV_MISSION_TYPE_MISSION;
                    let edit = if self.rng.random_bool(0.5) {
                        let id = unknown_command(&mut self.rng);
                        (30, id.to_le_bytes().to_vec())
                    } else {
                        (34, vec![self.rng.random_range(22..=255u8)]) // no such MAV_FRAME
                    };
                    (MavMessage::MISSION_ITEM_INT(d), vec![edit])
                }
            };
        let mut bytes = self.v2(&m);
        let len = bytes[1] as usize;
        // MAVLink 2 trims trailing zeros: write within the payload as encoded, else pad it.
        for (offset, value) in offset_value {
            let need = offset + value.len();
            if need > len {
                let crc_at = 10 + len;
                bytes.splice(crc_at..crc_at, std::iter::repeat_n(0, need - len));
                bytes[1] = need as u8;
            }
            bytes[10 + offset..10 + need].copy_from_slice(&value);
        }
        recrc_v2(&mut bytes, MavMessage::extra_crc(m.message_id()));
        bytes
    }

    /// A valid frame (either version) to mutate.
    fn base(&mut self) -> Vec<u8> {
        if self.rng.random_bool(0.8) {
            self.valid_v2()
        } else {
            self.valid_v1()
        }
    }

    fn bit_flips(&mut self) -> Vec<u8> {
        let mut b = self.base();
        for _ in 0..self.rng.random_range(1..=8) {
            let i = self.rng.random_range(0..b.len());
            b[i] ^= 1 << self.rng.random_range(0..8);
        }
        b
    }

    fn truncated(&mut self) -> Vec<u8> {
        let mut b = self.base();
        let keep = self.rng.random_range(0..b.len());
        b.truncate(keep);
        b
    }

    fn wrong_crc(&mut self) -> Vec<u8> {
        let mut b = self.base();
        let n = b.len();
        let x: u16 = self.rng.random_range(1..=u16::MAX);
        b[n - 2] ^= x as u8;
        b[n - 1] ^= (x >> 8) as u8;
        b
    }

    /// A MAVLink 2 frame with the signed flag, a valid CRC and a 13-byte signature that is
    /// random, or has a current-looking timestamp and a random hash, or a replayed one.
    fn bad_signature(&mut self) -> Vec<u8> {
        let mut b = self.valid_v2();
        b[2] |= 0x01;
        let extra = extra_crc_of(&b);
        recrc_v2(&mut b, extra);
        let mut sig = [0u8; 13];
        self.rng.fill_bytes(&mut sig);
        if self.rng.random_bool(0.5) {
            // 10 µs units since 2015-01-01, about now.
            let now = 37_000_000_000_000u64 + self.rng.random_range(0..1_000_000_000);
            sig[1..7].copy_from_slice(&now.to_le_bytes()[..6]);
        }
        b.extend_from_slice(&sig);
        b
    }

    /// The signed flag and no signature (or a short one): the splitter waits for bytes that are
    /// the next frame's.
    fn signed_no_signature(&mut self) -> Vec<u8> {
        let mut b = self.valid_v2();
        b[2] |= 0x01;
        let extra = extra_crc_of(&b);
        recrc_v2(&mut b, extra);
        for _ in 0..self.rng.random_range(0..13) {
            b.push(self.rng.random());
        }
        b
    }

    /// mavlink-core's 32-bit system id flag (three more header bytes).
    fn sysid32(&mut self) -> Vec<u8> {
        let m = self.message();
        let mut header = self.header();
        header.system_id = self.rng.random_range(256..=u32::MAX);
        encode_v2(header, &m)
    }

    /// A header that claims more payload than follows.
    fn huge_length(&mut self) -> Vec<u8> {
        let mut b = self.base();
        b[1] = self.rng.random_range(b[1].max(200)..=255);
        if self.rng.random_bool(0.5) && b[0] == 0xFD {
            b[2] |= 0x01; // and a signature: the longest a frame can claim
        }
        b
    }

    /// A valid frame whose payload bytes are overwritten (0xFF or random) and its CRC made
    /// right again: enums and flags out of range, lengths and indices at their limits.
    fn raw_payload(&mut self) -> Vec<u8> {
        let mut b = self.valid_v2();
        let len = b[1] as usize;
        if len > 0 {
            for _ in 0..self.rng.random_range(1..=3) {
                let i = 10 + self.rng.random_range(0..len);
                b[i] = if self.rng.random_bool(0.5) {
                    0xFF
                } else {
                    self.rng.random()
                };
            }
        }
        let extra = extra_crc_of(&b);
        recrc_v2(&mut b, extra);
        b
    }

    fn garbage(&mut self) -> Vec<u8> {
        let n = self.rng.random_range(1..=600);
        let mut b = vec![0u8; n];
        self.rng.fill_bytes(&mut b);
        if self.rng.random_bool(0.5) {
            for _ in 0..self.rng.random_range(1..=8) {
                let i = self.rng.random_range(0..n);
                b[i] = if self.rng.random_bool(0.5) {
                    0xFD
                } else {
                    0xFE
                };
            }
        }
        b
    }

    fn jumbo(&mut self) -> Vec<u8> {
        let mut b = vec![0u8; 65_000];
        self.rng.fill_bytes(&mut b);
        for i in (0..b.len()).step_by(97) {
            b[i] = 0xFD;
        }
        b
    }

    /// One input of any kind but `Concatenated`.
    fn single(&mut self) -> (Kind, Vec<u8>) {
        let r = self.rng.random_range(0..1000u32);
        match r {
            0..300 => (Kind::ValidV2, self.valid_v2()),
            300..380 => (Kind::ValidV1, self.valid_v1()),
            380..480 => (Kind::Aimed, self.aimed()),
            480..520 => (Kind::UnknownEnum, self.unknown_enum()),
            520..610 => (Kind::BitFlips, self.bit_flips()),
            610..680 => (Kind::Truncated, self.truncated()),
            680..740 => (Kind::WrongCrc, self.wrong_crc()),
            740..800 => (Kind::BadSignature, self.bad_signature()),
            800..820 => (Kind::SignedNoSignature, self.signed_no_signature()),
            820..840 => (Kind::Sysid32, self.sysid32()),
            840..860 => (Kind::HugeLength, self.huge_length()),
            860..920 => (Kind::RawPayload, self.raw_payload()),
            920..998 => (Kind::Garbage, self.garbage()),
            998 => (Kind::Empty, Vec::new()),
            _ => (Kind::Jumbo, self.jumbo()),
        }
    }

    fn next(&mut self) -> Input {
        let (kind, bytes) = if self.rng.random_bool(0.06) {
            let mut b = Vec::new();
            for _ in 0..self.rng.random_range(2..=6) {
                let (kind, part) = self.single();
                if kind != Kind::Jumbo {
                    b.extend_from_slice(&part);
                }
            }
            (Kind::Concatenated, b)
        } else {
            self.single()
        };
        Input {
            kind,
            bytes,
            stream: self.rng.random_bool(0.4),
        }
    }
}

fn encode_v2(header: MavHeader, m: &MavMessage) -> Vec<u8> {
    let mut raw = MAVLinkV2MessageRaw::new();
    raw.serialize_message(header, m);
    raw.raw_bytes().to_vec()
}

/// The CRC_EXTRA of a MAVLink 2 frame's message id (0 for an id the dialect lacks).
fn extra_crc_of(b: &[u8]) -> u8 {
    let header = if b[2] & 0x02 != 0 { 12 } else { 9 };
    let id = u32::from_le_bytes([b[header - 2], b[header - 1], b[header], 0]);
    MavMessage::extra_crc(id)
}

/// Recomputes a MAVLink 2 frame's CRC (over header and payload), whatever its flags.
fn recrc_v2(b: &mut [u8], extra_crc: u8) {
    let header = if b[2] & 0x02 != 0 { 13 } else { 10 };
    let len = b[1] as usize;
    let crc = mavlink::calculate_crc(&b[1..header + len], extra_crc);
    b[header + len..header + len + 2].copy_from_slice(&crc.to_le_bytes());
}

/// The messages this vehicle obeys as orders (what `moves_vehicle` filters when aimed at it).
fn is_order(m: &MavMessage) -> bool {
    matches!(
        m,
        MavMessage::COMMAND_LONG(_)
            | MavMessage::COMMAND_INT(_)
            | MavMessage::SET_MODE(_)
            | MavMessage::SET_POSITION_TARGET_LOCAL_NED(_)
            | MavMessage::SET_POSITION_TARGET_GLOBAL_INT(_)
            | MavMessage::PARAM_SET(_)
            | MavMessage::MISSION_SET_CURRENT(_)
            | MavMessage::SETUP_SIGNING(_)
    )
}

fn for_us(system: u8, component: Option<u8>) -> bool {
    (system == 0 || system == VEHICLE) && component.is_none_or(|c| c == 0 || c == 1)
}

/// Whether `f` is a legitimate order to this vehicle (which may move it): the kind of it, or
/// None. See the module documentation.
fn moves_vehicle(f: &Frame) -> Option<&'static str> {
    if f.system_id == GCS_SYSID {
        return Some("from SYSID_MYGCS");
    }
    match &f.message {
        Some(m) => {
            let aimed = m
                .target_system_id()
                .is_some_and(|s| for_us(s, m.target_component_id()));
            let guided_item = match m {
                MavMessage::MISSION_ITEM(i) => i.current == 2,
                MavMessage::MISSION_ITEM_INT(i) => i.current == 2,
                _ => false,
            };
            (aimed && (is_order(m) || guided_item)).then(|| m.message_name())
        }
        None => {
            let p = &f.payload;
            let command = matches!(f.message_id, 75 | 76) && p.len() >= 32;
            let known = command
                && <MavCmd as num_traits::FromPrimitive>::from_u16(u16::from_le_bytes([
                    p[28], p[29],
                ]))
                .is_some();
            (known && for_us(p[30], Some(p[31]))).then_some("undecodable command")
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Measurements.

/// A /proc/PID/status field in KiB (VmRSS, VmHWM), for this process or a child.
fn status_kib(pid: Option<u32>, key: &str) -> u64 {
    let path = match pid {
        Some(p) => format!("/proc/{p}/status"),
        None => "/proc/self/status".to_string(),
    };
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    text.lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix(':'))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

#[derive(Default, Clone, Copy)]
struct Memory {
    rss_kib: u64,
    hwm_kib: u64,
}

impl Memory {
    fn now(pid: Option<u32>) -> Self {
        Self {
            rss_kib: status_kib(pid, "VmRSS"),
            hwm_kib: status_kib(pid, "VmHWM"),
        }
    }
}

fn mib(kib: u64) -> f64 {
    kib as f64 / 1024.0
}

fn hex(b: &[u8]) -> String {
    let mut s = String::with_capacity(b.len() * 2);
    for x in b.iter().take(600) {
        let _ = write!(s, "{x:02x}");
    }
    if b.len() > 600 {
        s.push_str("...");
    }
    s
}

/// The outgoing frames and bytes since the last call, and a running digest of them (FNV-1a),
/// so that two runs of one seed can be compared.
#[derive(Default)]
struct Replies {
    frames: u64,
    bytes: u64,
    digest: u64,
}

impl Replies {
    fn take(&mut self, core: &mut MavlinkVehicle) -> usize {
        let out = core.take_outgoing();
        for o in &out {
            self.bytes += o.bytes.len() as u64;
            for &b in &o.bytes {
                self.digest = (self.digest ^ b as u64).wrapping_mul(0x100_0000_01b3);
            }
        }
        self.frames += out.len() as u64;
        out.len()
    }
}

/// Where and how a panic happened, to reproduce it.
struct Failure {
    input: u64,
    kind: Option<Kind>,
    what: String,
    bytes: Vec<u8>,
}

fn panic_text(e: &(dyn std::any::Any + Send)) -> String {
    e.downcast_ref::<String>()
        .cloned()
        .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "(no message)".into())
}

// ---------------------------------------------------------------------------------------------
// The core soak.

#[derive(Default)]
struct CoreReport {
    inputs: u64,
    input_bytes: u64,
    by_kind: BTreeMap<Kind, u64>,
    frames_decoded: u64,
    frames_undecodable: u64,
    filtered: BTreeMap<String, u64>,
    handled: BTreeMap<&'static str, u64>,
    ids_generated: usize,
    ids_total: usize,
    replies: Replies,
    max_replies: usize,
    max_replies_kind: &'static str,
    param_list_max: usize,
    param_lists: u64,
    max_poll: usize,
    steps: u64,
    sim_s: f64,
    hold_error_m: f64,
    wall: Duration,
    max_batch: Duration,
    memory_start: Memory,
    memory_end: Memory,
    memory_peak_rss_kib: u64,
    failure: Option<Failure>,
    socket_inputs: Vec<Input>,
    links: usize,
    /// The keyed half: its first input, the hostile frames handled in it (of which exempt:
    /// our own ids, RADIO_STATUS, RADIO), replays of the GCS's signed frames, what the signing
    /// policy dropped, and the GCS's signed requests answered.
    keyed_from: u64,
    keyed_handled: u64,
    keyed_exempt: u64,
    replays: u64,
    signing_drops: firedrone_sitl::mavlink::signing::DropCounts,
    signed_answered: u64,
}

/// What a soak's worker thread tells its watchdog.
enum Progress {
    Batch(u64),
}

/// Hostile links on the core: (link, stream splitter if it is a stream link).
struct HostileLinks {
    datagram: Vec<LinkId>,
    stream: Vec<(LinkId, FrameSplitter, Vec<u8>)>,
}

fn run_core_soak(frames: u64, seed: u64, progress: &mpsc::Sender<Progress>) -> CoreReport {
    let mut g = Gcs::airborne(10.0);
    let mut report = CoreReport {
        ids_total: MavMessage::all_ids().len(),
        ..Default::default()
    };
    let hold = g.vehicle.world().truth().position;
    let mut links = HostileLinks {
        datagram: (0..DATAGRAM_LINKS).map(|i| LinkId(100 + i)).collect(),
        stream: (0..STREAM_LINKS)
            .map(|i| (LinkId(200 + i), FrameSplitter::default(), Vec::new()))
            .collect(),
    };
    for &l in &links.datagram {
        g.core.add_link(l);
    }
    for (l, _, _) in &links.stream {
        g.core.add_link(*l);
    }
    report.links = g.core.links().count();
    let reply_bound = report.links * MAX_REPLIES_PER_LINK;
    let param_list_bound = PARAMS.len() + reply_bound;
    let socket_stride = (frames / (frames / 100).clamp(SOCKET_INPUTS.0, SOCKET_INPUTS.1)).max(1);
    report.keyed_from = frames / 2;
    let mut gcs_signer = Signing::default();
    let mut gcs_seq = 0u8;
    let mut replays: Vec<Vec<u8>> = Vec::new();
    let mut gen_ = Generator::new(seed);
    let mut chunker = ChaCha8Rng::seed_from_u64(seed);
    chunker.set_stream(3);
    g.take();
    report.replies.take(&mut g.core);

    report.memory_start = Memory::now(None);
    report.memory_peak_rss_kib = report.memory_start.rss_kib;
    let start = Instant::now();
    let mut batch_start = start;
    let mut steps_since_poll = 0;
    'inputs: for n in 0..frames {
        let keyed = n >= report.keyed_from;
        if n == report.keyed_from {
            g.core.set_wall_clock(WALL_CLOCK_US, VEHICLE);
            g.core.provision_key(SOAK_KEY);
            gcs_signer.set_key(SOAK_KEY, 0);
            gcs_signer.set_wall_clock(WALL_CLOCK_US);
        }
        if keyed && (n - report.keyed_from).is_multiple_of(SIGNED_EVERY) {
            // The GCS, signed, is answered at once in the middle of it all; its frame is then
            // replayed by the hostile links.
            gcs_seq = gcs_seq.wrapping_add(1);
            let bytes = request_version(gcs_seq, Some(&mut gcs_signer));
            for f in split_datagram(&bytes) {
                g.core.handle(g.link, &f, &mut g.vehicle);
            }
            let acks = acks_of(&g.core.take_outgoing(), g.link);
            assert_eq!(
                acks, 1,
                "the signed GCS got {acks} ACKs at input {n} (seed {seed})"
            );
            report.signed_answered += 1;
            replays.push(bytes);
        }
        if keyed && !replays.is_empty() && chunker.random_bool(0.01) {
            let bytes = replays.swap_remove(chunker.random_range(0..replays.len()));
            let links = [g.link, links.datagram[0], links.stream[0].0];
            let link = links[chunker.random_range(0..links.len())];
            for f in split_datagram(&bytes) {
                g.core.handle(link, &f, &mut g.vehicle);
                report.replays += 1;
            }
            let out = g.core.take_outgoing();
            assert!(
                out.is_empty(),
                "a replayed signed frame was answered at input {n} (seed {seed}): {}",
                hex(&bytes)
            );
        }
        let input = gen_.next();
        report.inputs += 1;
        report.input_bytes += input.bytes.len() as u64;
        *report.by_kind.entry(input.kind).or_default() += 1;
        // The frames this input completes, on a datagram or a stream link.
        let (link, decoded) = if input.stream {
            let k = chunker.random_range(0..links.stream.len());
            let (link, splitter, pending) = &mut links.stream[k];
            pending.extend_from_slice(&input.bytes);
            let mut decoded = Vec::new();
            // Random chunks; what is left waits for the next input on this link.
            while !pending.is_empty() {
                let n = chunker.random_range(1..=2 * 280).min(pending.len());
                if chunker.random_bool(0.2) && pending.len() < 600 {
                    break;
                }
                let chunk: Vec<u8> = pending.drain(..n).collect();
                decoded.extend(splitter.push(&chunk));
            }
            (*link, decoded)
        } else {
            let k = chunker.random_range(0..links.datagram.len());
            (links.datagram[k], split_datagram(&input.bytes))
        };
        if n % socket_stride == socket_stride - 1 {
            let safe = split_datagram(&input.bytes)
                .iter()
                .all(|f| moves_vehicle(f).is_none());
            if safe {
                report.socket_inputs.push(Input {
                    kind: input.kind,
                    bytes: input.bytes.clone(),
                    stream: input.stream,
                });
            }
        }
        for f in decoded {
            report.frames_decoded += 1;
            if f.message.is_none() {
                report.frames_undecodable += 1;
            }
            if let Some(what) = moves_vehicle(&f) {
                let what = format!("{what} ({:?})", input.kind);
                *report.filtered.entry(what).or_default() += 1;
                continue;
            }
            let name = f
                .message
                .as_ref()
                .map_or("undecodable", |m| m.message_name());
            let handled = catch_unwind(AssertUnwindSafe(|| {
                g.core.handle(link, &f, &mut g.vehicle);
            }));
            if let Err(e) = handled {
                report.failure = Some(Failure {
                    input: n,
                    kind: Some(input.kind),
                    what: format!("MavlinkVehicle::handle({name}): {}", panic_text(&*e)),
                    bytes: input.bytes.clone(),
                });
                break 'inputs;
            }
            *report.handled.entry(name).or_default() += 1;
            let replies = report.replies.take(&mut g.core);
            if keyed {
                // Nothing hostile is signed with the key: all of it is dropped unanswered.
                report.keyed_handled += 1;
                // Our own ids are ignored before the check; RADIO_STATUS and RADIO pass
                // unsigned (and are then ignored).
                if (f.system_id, f.component_id) == (VEHICLE, 1)
                    || (matches!(f.message_id, 109 | 166) && f.signature.is_none())
                {
                    report.keyed_exempt += 1;
                }
                assert_eq!(
                    replies,
                    0,
                    "{name} answered while keyed (input {n}, seed {seed}): {}",
                    hex(&input.bytes)
                );
            }
            if name == "PARAM_REQUEST_LIST" {
                report.param_lists += 1;
                report.param_list_max = report.param_list_max.max(replies);
                assert!(
                    replies <= param_list_bound,
                    "PARAM_REQUEST_LIST: {replies} replies > {param_list_bound} (input {n}, seed {seed})"
                );
            } else {
                if replies > report.max_replies {
                    report.max_replies = replies;
                    report.max_replies_kind = name;
                }
                assert!(
                    replies <= reply_bound,
                    "{name}: {replies} replies > {reply_bound} (input {n}, seed {seed}): {}",
                    hex(&input.bytes)
                );
            }
        }
        if (n + 1) % INPUTS_PER_STEP == 0 {
            let stepped = catch_unwind(AssertUnwindSafe(|| {
                g.vehicle.step();
                steps_since_poll += 1;
                if steps_since_poll == STEPS_PER_POLL {
                    steps_since_poll = 0;
                    g.core.poll(&mut g.vehicle);
                }
            }));
            if let Err(e) = stepped {
                report.failure = Some(Failure {
                    input: n,
                    kind: None,
                    what: format!("step/poll: {}", panic_text(&*e)),
                    bytes: Vec::new(),
                });
                break;
            }
            report.steps += 1;
            if steps_since_poll == 0 {
                let polled = report.replies.take(&mut g.core);
                report.max_poll = report.max_poll.max(polled);
            }
            let truth = g.vehicle.world().truth();
            let error = (truth.position - hold).norm();
            report.hold_error_m = report.hold_error_m.max(error);
            assert!(
                error < HOLD_TOLERANCE_M,
                "the hold moved {error:.3} m by input {n} (seed {seed}); mode {:?}, armed {}",
                g.vehicle.autopilot().mode(),
                g.vehicle.autopilot().is_armed()
            );
        }
        if (n + 1) % BATCH == 0 {
            let now = Instant::now();
            report.max_batch = report.max_batch.max(now - batch_start);
            batch_start = now;
            let m = Memory::now(None);
            report.memory_peak_rss_kib = report.memory_peak_rss_kib.max(m.rss_kib);
            let _ = progress.send(Progress::Batch(n + 1));
        }
    }
    report.wall = start.elapsed();
    report.memory_end = Memory::now(None);
    report.memory_peak_rss_kib = report.memory_peak_rss_kib.max(report.memory_end.rss_kib);
    report.sim_s = report.steps as f64 * g.vehicle.config().sim.step_us as f64 * 1e-6;
    report.ids_generated = gen_.coverage.len();
    report.signing_drops = g.core.signing_drops();
    // The GCS's own link still works after all that (signed, if the soak got to the keyed half).
    gcs_seq = gcs_seq.wrapping_add(1);
    let signer = g.core.signing_keyed().then_some(&mut gcs_signer);
    for f in split_datagram(&request_version(gcs_seq, signer)) {
        g.core.handle(g.link, &f, &mut g.vehicle);
    }
    let acks = acks_of(&g.core.take_outgoing(), g.link);
    assert_eq!(acks, 1, "the GCS got {acks} ACKs after the soak");
    assert_eq!(
        g.vehicle.autopilot().mode(),
        firedrone_sitl::vehicle::FlightMode::Guided
    );
    assert!(g.vehicle.autopilot().is_armed());
    report
}

/// Runs `work` on its own thread and fails if it reports no progress for `BATCH_BUDGET`
/// (a hang); an assertion that fails in it fails here.
fn with_watchdog<R: Send + 'static>(
    what: &str,
    seed: u64,
    work: impl FnOnce(&mpsc::Sender<Progress>) -> R + Send + 'static,
) -> R {
    let (tx, rx) = mpsc::channel();
    let worker = std::thread::Builder::new()
        .name(what.into())
        .stack_size(32 << 20)
        .spawn(move || work(&tx))
        .unwrap();
    let mut done_so_far = 0;
    loop {
        match rx.recv_timeout(BATCH_BUDGET) {
            Ok(Progress::Batch(n)) => done_so_far = n,
            Err(mpsc::RecvTimeoutError::Timeout) => panic!(
                "{what}: hang: no progress for {BATCH_BUDGET:?} after input {done_so_far} \
                 (FIREDRONE_SOAK_SEED={seed})"
            ),
            // The worker is done (its sender dropped), or it panicked: pass that on.
            Err(mpsc::RecvTimeoutError::Disconnected) => match worker.join() {
                Ok(r) => return r,
                Err(e) => std::panic::resume_unwind(e),
            },
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The socket share.

#[derive(Default)]
struct SocketReport {
    keyed: bool,
    inputs: usize,
    datagrams: u64,
    stream_writes: u64,
    bytes: u64,
    probes: u32,
    answered: u32,
    received_frames: u64,
    reconnects: u32,
    wall: Duration,
    memory_start: Memory,
    memory_end: Memory,
}

/// The GCS's REQUEST_MESSAGE(AUTOPILOT_VERSION), signed by `signer` if given.
fn request_version(seq: u8, signer: Option<&mut Signing>) -> Vec<u8> {
    let mut bytes = firedrone_sitl::mavlink::codec::encode(
        GCS_SYSID,
        190,
        seq,
        &MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: 148.0,
            command: MavCmd::MAV_CMD_REQUEST_MESSAGE,
            target_system: 1,
            target_component: 1,
            ..Default::default()
        }),
    );
    if let Some(s) = signer {
        s.sign(&mut bytes, 0, MavMessage::extra_crc(COMMAND_LONG_DATA::ID));
    }
    bytes
}

/// The accepted REQUEST_MESSAGE ACKs for `link` among `out`.
fn acks_of(out: &[firedrone_sitl::mavlink::Outgoing], link: LinkId) -> usize {
    out.iter()
        .filter(|o| o.link == link)
        .flat_map(|o| split_datagram(&o.bytes))
        .filter(|f| f.message.as_ref().is_some_and(is_version_ack))
        .count()
}

/// Reads a TCP stream until `stop`, counting frames.
fn drain_tcp(mut s: TcpStream, stop: Arc<AtomicBool>, count: Arc<AtomicU64>) {
    s.set_read_timeout(Some(Duration::from_millis(50))).unwrap();
    let mut splitter = FrameSplitter::default();
    let mut buf = [0u8; 8192];
    while !stop.load(Ordering::Relaxed) {
        match s.read(&mut buf) {
            Ok(0) => return,
            Ok(n) => {
                let frames = splitter.push(&buf[..n]).len() as u64;
                count.fetch_add(frames, Ordering::Relaxed);
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return,
        }
    }
}

/// `inputs` through the binary's UDP and TCP listeners, keyed with `SOAK_KEY` if `keyed`
/// (the GCS then signs its probes).
fn run_socket_share(inputs: &[Input], seed: u64, keyed: bool) -> SocketReport {
    let mut report = SocketReport {
        keyed,
        ..Default::default()
    };
    let state = tempfile::tempdir().unwrap();
    let (udp_port, tcp_port) = (free_port(), free_port());
    let mut command = run_command(state.path());
    command
        .arg("--out=none")
        .arg(format!("--listen=udp:127.0.0.1:{udp_port}"))
        .arg(format!("--listen=tcp:127.0.0.1:{tcp_port}"))
        .arg("--wipe");
    let mut signer = None;
    if keyed {
        let file = state.path().join("soak.key");
        let digits: String = SOAK_KEY.iter().map(|b| format!("{b:02x}")).collect();
        std::fs::write(&file, digits).unwrap();
        command.arg("--signing-key").arg(&file);
        let mut s = Signing::default();
        s.set_key(SOAK_KEY, 0);
        let unix_us = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_micros() as u64;
        s.set_wall_clock(unix_us);
        signer = Some(s);
    }
    let mut probe = |seq: u8| request_version(seq, signer.as_mut());
    let sitl = Sitl(command.spawn().expect("the binary starts"));
    let pid = sitl.0.id();
    // A legitimate GCS on UDP: answered before, during and after.
    let gcs = UdpSocket::bind("127.0.0.1:0").unwrap();
    gcs.connect(("127.0.0.1", udp_port)).unwrap();
    let ready = Instant::now() + Duration::from_secs(20);
    let mut up = false;
    while !up && Instant::now() < ready {
        let _ = gcs.send(&probe(0));
        up = udp_wait(&gcs, Duration::from_millis(300), is_version_ack);
    }
    assert!(up, "the binary did not answer on udp:{udp_port}");
    report.memory_start = Memory::now(Some(pid));

    let hostile_udp: Vec<UdpSocket> = (0..4)
        .map(|_| {
            let s = UdpSocket::bind("127.0.0.1:0").unwrap();
            s.connect(("127.0.0.1", udp_port)).unwrap();
            s.set_nonblocking(true).unwrap();
            s
        })
        .collect();
    let stop = Arc::new(AtomicBool::new(false));
    let received = Arc::new(AtomicU64::new(0));
    let connect = |stop: &Arc<AtomicBool>, received: &Arc<AtomicU64>| {
        let s = TcpStream::connect(("127.0.0.1", tcp_port)).expect("tcp connects");
        s.set_write_timeout(Some(Duration::from_secs(5))).unwrap();
        let reader = s.try_clone().unwrap();
        let (stop, received) = (stop.clone(), received.clone());
        let handle = std::thread::spawn(move || drain_tcp(reader, stop, received));
        (s, handle)
    };
    let (mut tcp, mut reader) = connect(&stop, &received);
    let mut readers = Vec::new();
    let mut chunker = ChaCha8Rng::seed_from_u64(seed);
    chunker.set_stream(4);
    let mut buf = [0u8; 65_536];

    let start = Instant::now();
    report.inputs = inputs.len();
    for (i, input) in inputs.iter().enumerate() {
        if input.stream {
            let mut rest = &input.bytes[..];
            while !rest.is_empty() {
                let n = chunker.random_range(1..=300).min(rest.len());
                if tcp.write_all(&rest[..n]).is_err() {
                    report.reconnects += 1;
                    readers.push(reader);
                    (tcp, reader) = connect(&stop, &received);
                }
                report.stream_writes += 1;
                rest = &rest[n..];
            }
        } else {
            let s = &hostile_udp[i % hostile_udp.len()];
            let _ = s.send(&input.bytes);
            report.datagrams += 1;
        }
        report.bytes += input.bytes.len() as u64;
        for s in &hostile_udp {
            while let Ok(n) = s.recv(&mut buf) {
                report.received_frames += split_datagram(&buf[..n]).len() as u64;
            }
        }
        if i % 500 == 250 {
            report.probes += 1;
            let _ = gcs.send(&probe(i as u8));
            if udp_wait(&gcs, Duration::from_secs(1), is_version_ack) {
                report.answered += 1;
            }
        }
        let due = Duration::from_micros(1_000_000 * i as u64 / SOCKET_RATE_PER_S);
        if let Some(wait) = due.checked_sub(start.elapsed()) {
            std::thread::sleep(wait);
        }
    }
    report.wall = start.elapsed();
    // Afterwards: alive, answering on UDP and on a new TCP connection, and disarmed.
    std::thread::sleep(Duration::from_millis(200));
    report.probes += 1;
    let _ = gcs.send(&probe(1));
    let answered = udp_wait(&gcs, Duration::from_secs(3), is_version_ack);
    report.answered += answered as u32;
    let mut fresh = TcpStream::connect(("127.0.0.1", tcp_port)).expect("a new TCP client");
    fresh
        .set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    fresh.write_all(&probe(2)).unwrap();
    let (mut splitter, mut tcp_answered) = (FrameSplitter::default(), false);
    let end = Instant::now() + Duration::from_secs(3);
    while !tcp_answered && Instant::now() < end {
        if let Ok(n) = fresh.read(&mut buf) {
            tcp_answered = splitter
                .push(&buf[..n])
                .iter()
                .any(|f| f.message.as_ref().is_some_and(is_version_ack));
        }
    }
    let disarmed = udp_wait(&gcs, Duration::from_secs(3), |m| {
        matches!(m, MavMessage::HEARTBEAT(h)
            if common::sitl::from_autopilot(h) && !h.base_mode.contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED))
    });
    report.memory_end = Memory::now(Some(pid));
    stop.store(true, Ordering::Relaxed);
    let _ = tcp.shutdown(std::net::Shutdown::Both);
    let _ = reader.join();
    for r in readers {
        let _ = r.join();
    }
    report.received_frames += received.load(Ordering::Relaxed);
    let mut sitl = sitl;
    assert!(
        matches!(sitl.0.try_wait(), Ok(None)),
        "the binary exited during the socket share (seed {seed})"
    );
    assert!(answered, "no ACK on UDP after the socket share");
    assert!(
        tcp_answered,
        "no ACK on a new TCP connection after the socket share"
    );
    assert!(disarmed, "no disarmed HEARTBEAT after the socket share");
    report
}

// ---------------------------------------------------------------------------------------------
// The tests.

#[test]
fn hostile_input_soak() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (frames, seed) = (frames(), seed());
    let core = with_watchdog("core soak", seed, move |tx| run_core_soak(frames, seed, tx));
    if let Some(f) = &core.failure {
        panic!(
            "panic at input {} ({:?}) with FIREDRONE_SOAK_SEED={seed} FIREDRONE_SOAK_FRAMES={frames}: \
             {}\nframe: {}",
            f.input,
            f.kind,
            f.what,
            hex(&f.bytes)
        );
    }
    let half = core.socket_inputs.len() / 2;
    let sockets = [
        run_socket_share(&core.socket_inputs[..half], seed, false),
        run_socket_share(&core.socket_inputs[half..], seed, true),
    ];
    print_report(frames, seed, &core, &sockets);

    assert_eq!(core.inputs, frames);
    assert_eq!(
        core.ids_generated, core.ids_total,
        "not every message id was generated ({} of {})",
        core.ids_generated, core.ids_total
    );
    let growth = core
        .memory_end
        .hwm_kib
        .saturating_sub(core.memory_start.hwm_kib);
    assert!(
        growth < MAX_GROWTH_KIB,
        "peak memory grew {:.1} MiB",
        mib(growth)
    );
    let rss_growth = core
        .memory_peak_rss_kib
        .saturating_sub(core.memory_start.rss_kib);
    assert!(
        rss_growth < MAX_GROWTH_KIB,
        "memory grew {:.1} MiB",
        mib(rss_growth)
    );
    assert!(core.max_batch < BATCH_BUDGET);
    assert!(core.hold_error_m < HOLD_TOLERANCE_M);
    // While keyed, everything hostile was dropped by the signing policy, replays included.
    let drops = core.signing_drops;
    assert_eq!(
        drops.total(),
        core.keyed_handled - core.keyed_exempt + core.replays,
        "signing drops {drops:?}"
    );
    assert_eq!(drops.replayed, core.replays);
    for s in &sockets {
        let growth = s.memory_end.hwm_kib.saturating_sub(s.memory_start.hwm_kib);
        assert!(
            growth < MAX_GROWTH_KIB,
            "the binary's peak memory grew {:.1} MiB",
            mib(growth)
        );
        assert!(
            s.answered * 10 >= s.probes * 9,
            "the binary answered {} of {} probes",
            s.answered,
            s.probes
        );
    }
}

fn print_report(frames: u64, seed: u64, c: &CoreReport, sockets: &[SocketReport]) {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\n=== hostile-input soak: {frames} inputs, FIREDRONE_SOAK_SEED={seed} ==="
    );
    let rate = c.inputs as f64 / c.wall.as_secs_f64();
    let _ = writeln!(
        out,
        "core: {} inputs ({:.1} MB) in {:.2} s wall = {:.0} inputs/s; {} physics steps = {:.1} s simulated; slowest batch of {BATCH}: {:.3} s",
        c.inputs,
        c.input_bytes as f64 / 1e6,
        c.wall.as_secs_f64(),
        rate,
        c.steps,
        c.sim_s,
        c.max_batch.as_secs_f64()
    );
    let kinds: Vec<String> = c
        .by_kind
        .iter()
        .map(|(k, n)| format!("{k:?} {n}"))
        .collect();
    let _ = writeln!(out, "  inputs by kind: {}", kinds.join(", "));
    let _ = writeln!(
        out,
        "  message ids generated: {} of the dialect's {} (each with random fields)",
        c.ids_generated, c.ids_total
    );
    let _ = writeln!(
        out,
        "  CRC-valid frames out of the splitters: {} ({} undecodable); filtered as orders to the vehicle: {:?}",
        c.frames_decoded, c.frames_undecodable, c.filtered
    );
    let mut handled: Vec<(&&str, &u64)> = c.handled.iter().collect();
    handled.sort_by(|a, b| b.1.cmp(a.1));
    let top: Vec<String> = handled
        .iter()
        .take(12)
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    let _ = writeln!(
        out,
        "  handled by the core: {} kinds; most: {}",
        c.handled.len(),
        top.join(", ")
    );
    let _ = writeln!(
        out,
        "  replies: {} frames, {:.1} MB (digest {:016x}); most for one frame: {} ({}), bound {} = {} links x {MAX_REPLIES_PER_LINK}; PARAM_REQUEST_LIST x{}: at most {} (parameters: {}); most in one poll: {}",
        c.replies.frames,
        c.replies.bytes as f64 / 1e6,
        c.replies.digest,
        c.max_replies,
        c.max_replies_kind,
        c.links * MAX_REPLIES_PER_LINK,
        c.links,
        c.param_lists,
        c.param_list_max,
        PARAMS.len(),
        c.max_poll
    );
    let _ = writeln!(
        out,
        "  memory: VmRSS {:.1} -> {:.1} MiB (peak sampled {:.1}), VmHWM {:.1} -> {:.1} MiB; limit +{} MiB",
        mib(c.memory_start.rss_kib),
        mib(c.memory_end.rss_kib),
        mib(c.memory_peak_rss_kib),
        mib(c.memory_start.hwm_kib),
        mib(c.memory_end.hwm_kib),
        MAX_GROWTH_KIB / 1024
    );
    let _ = writeln!(
        out,
        "  hold at 10 m in GUIDED: worst error {:.2} mm (limit {:.0} mm), still GUIDED and armed, the GCS answered",
        c.hold_error_m * 1000.0,
        HOLD_TOLERANCE_M * 1000.0
    );
    let _ = writeln!(
        out,
        "  keyed from input {}: {} hostile frames handled ({} exempt: own ids, RADIO_STATUS, RADIO), {} replays of the GCS's signed frames, all unanswered; signing drops {:?}; {} signed GCS requests answered",
        c.keyed_from,
        c.keyed_handled,
        c.keyed_exempt,
        c.replays,
        c.signing_drops,
        c.signed_answered
    );
    for s in sockets {
        let _ = writeln!(
            out,
            "sockets ({}): {} inputs ({} datagrams on 4 UDP peers, {} TCP writes) in {:.2} s; {} of {} GCS probes answered; {} frames back to the hostile peers; {} TCP reconnects",
            if s.keyed {
                "binary with --signing-key"
            } else {
                "binary without a key"
            },
            s.inputs,
            s.datagrams,
            s.stream_writes,
            s.wall.as_secs_f64(),
            s.answered,
            s.probes,
            s.received_frames,
            s.reconnects
        );
        let _ = writeln!(
            out,
            "  the binary: VmRSS {:.1} -> {:.1} MiB, VmHWM {:.1} -> {:.1} MiB; alive, answering on UDP and TCP, disarmed",
            mib(s.memory_start.rss_kib),
            mib(s.memory_end.rss_kib),
            mib(s.memory_start.hwm_kib),
            mib(s.memory_end.hwm_kib)
        );
    }
    println!("{out}");
}

// ---------------------------------------------------------------------------------------------
// Orders with garbage fields.

#[derive(Default)]
struct OrdersReport {
    inputs: u64,
    by_kind: BTreeMap<&'static str, u64>,
    acks: BTreeMap<String, u64>,
    max_replies: usize,
    reboots: u64,
    relaunches: u64,
    /// When the simulated state stopped being finite, and the orders that did it.
    not_finite: Option<String>,
    wall: Duration,
    failure: Option<Failure>,
}

/// The orders of `moves_vehicle`, from the GCS, aimed at the vehicle (`sysid`: a PARAM_SET
/// may have changed SYSID_THISMAV), with garbage fields.
fn order(gen_: &mut Generator, sysid: u8) -> MavMessage {
    let target_component = if gen_.rng.random_bool(0.7) { 1 } else { 0 };
    let f = |g: &mut Generator| interesting_f32(&mut g.rng);
    match gen_.rng.random_range(0..11u8) {
        0..3 => {
            let mut d: COMMAND_LONG_DATA = gen_.arb();
            if gen_.rng.random_bool(0.5) {
                d.param1 = f(gen_);
                d.param2 = f(gen_);
                d.param3 = f(gen_);
                d.param4 = f(gen_);
                d.param5 = f(gen_);
                d.param6 = f(gen_);
                d.param7 = f(gen_);
            }
            d.target_system = sysid;
            d.target_component = target_component;
            MavMessage::COMMAND_LONG(d)
        }
        3 | 4 => {
            let mut d: COMMAND_INT_DATA = gen_.arb();
            if gen_.rng.random_bool(0.5) {
                d.param1 = f(gen_);
                d.param2 = f(gen_);
                d.param4 = f(gen_);
                d.z = f(gen_);
            }
            if gen_.rng.random_bool(0.5) {
                // Near home, so that go-tos are in range and fly.
                d.x = -353_632_610 + gen_.rng.random_range(-20_000..20_000);
                d.y = 1_491_652_300 + gen_.rng.random_range(-20_000..20_000);
            }
            d.target_system = sysid;
            d.target_component = target_component;
            MavMessage::COMMAND_INT(d)
        }
        5 => {
            let mut d: SET_MODE_DATA = gen_.arb();
            d.target_system = sysid;
            if gen_.rng.random_bool(0.7) {
                d.custom_mode = gen_.rng.random_range(0..30);
            }
            MavMessage::SET_MODE(d)
        }
        6 => {
            let mut d: SET_POSITION_TARGET_LOCAL_NED_DATA = gen_.arb();
            if gen_.rng.random_bool(0.5) {
                d.x = f(gen_);
                d.y = f(gen_);
                d.z = f(gen_);
                d.vx = f(gen_);
                d.vy = f(gen_);
                d.vz = f(gen_);
                d.yaw = f(gen_);
                d.yaw_rate = f(gen_);
            }
            d.target_system = sysid;
            d.target_component = target_component;
            MavMessage::SET_POSITION_TARGET_LOCAL_NED(d)
        }
        7 => {
            let mut d: SET_POSITION_TARGET_GLOBAL_INT_DATA = gen_.arb();
            if gen_.rng.random_bool(0.5) {
                d.lat_int = -353_632_610 + gen_.rng.random_range(-20_000..20_000);
                d.lon_int = 1_491_652_300 + gen_.rng.random_range(-20_000..20_000);
                d.alt = f(gen_);
                d.vx = f(gen_);
                d.yaw = f(gen_);
            }
            d.target_system = sysid;
            d.target_component = target_component;
            MavMessage::SET_POSITION_TARGET_GLOBAL_INT(d)
        }
        8 => {
            let mut d: PARAM_SET_DATA = gen_.arb();
            if gen_.rng.random_bool(0.8) {
                let p = &PARAMS[gen_.rng.random_range(0..PARAMS.len())];
                d.param_id = p.mav_name.into();
            }
            d.param_value = f(gen_);
            d.target_system = sysid;
            d.target_component = target_component;
            MavMessage::PARAM_SET(d)
        }
        9 => {
            let mut d: MISSION_ITEM_INT_DATA = gen_.arb();
            d.current = 2;
            d.x = -353_632_610 + gen_.rng.random_range(-20_000..20_000);
            d.y = 1_491_652_300 + gen_.rng.random_range(-20_000..20_000);
            d.z = f(gen_);
            d.target_system = sysid;
            d.target_component = target_component;
            MavMessage::MISSION_ITEM_INT(d)
        }
        _ => {
            let mut d: MISSION_SET_CURRENT_DATA = gen_.arb();
            d.target_system = sysid;
            d.target_component = target_component;
            MavMessage::MISSION_SET_CURRENT(d)
        }
    }
}

/// Physics steps per order, and orders between re-launches.
const STEPS_PER_ORDER: u64 = 4;
const RELAUNCH_EVERY: u64 = 2_000;

/// The vehicle of the orders soak: frames from the GCS's link, then `STEPS_PER_ORDER` physics
/// steps (a poll every `STEPS_PER_POLL`). `replay_orders` flies a recorded log through the same
/// code, so that a failure can be cut down to the orders that cause it.
struct OrdersFlight {
    g: Gcs,
    steps: u64,
}

impl OrdersFlight {
    fn new() -> Self {
        Self {
            g: Gcs::airborne(10.0),
            steps: 0,
        }
    }

    /// One order's frames; what the core sent back.
    fn order(&mut self, bytes: &[u8]) -> Vec<firedrone_sitl::mavlink::Outgoing> {
        for f in split_datagram(bytes) {
            self.g.core.handle(self.g.link, &f, &mut self.g.vehicle);
        }
        self.g.core.take_outgoing()
    }

    /// The steps after an order; whether a reboot was asked for.
    fn fly(&mut self) -> bool {
        let reboot = self.g.core.take_reboot_request();
        for _ in 0..STEPS_PER_ORDER {
            self.g.vehicle.step();
            self.steps += 1;
            if self.steps.is_multiple_of(STEPS_PER_POLL) {
                self.g.core.poll(&mut self.g.vehicle);
            }
        }
        self.g.core.take_outgoing();
        self.g.take();
        reboot
    }

    /// Whether the simulated state is still numbers.
    fn finite(&self) -> bool {
        let t = self.g.vehicle.world().truth();
        t.position.iter().all(|x| x.is_finite()) && t.velocity.iter().all(|x| x.is_finite())
    }
}

/// How an orders flight failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Failed {
    Panic,
    NotFinite,
}

/// Flies `log` (order number, frames) for `orders` orders; how and after which order it failed.
fn replay_orders(log: &[(u64, Vec<u8>)], orders: u64) -> Option<(Failed, u64)> {
    let mut flight = OrdersFlight::new();
    let mut next = log.iter().peekable();
    for n in 0..orders {
        let flown = catch_unwind(AssertUnwindSafe(|| {
            while let Some((_, bytes)) = next.next_if(|(k, _)| *k == n) {
                flight.order(bytes);
            }
            flight.fly();
        }));
        if flown.is_err() {
            return Some((Failed::Panic, n));
        }
        if !flight.finite() {
            return Some((Failed::NotFinite, n));
        }
    }
    None
}

/// The fewest frames of `log` that still fail as `how` within `orders` orders (removing
/// halves, quarters... while the failure stays), and the failure's text: the orders that do
/// it, each as its order number, frame and message.
fn minimise_orders(mut log: Vec<(u64, Vec<u8>)>, orders: u64, how: Failed) -> String {
    // Quiet: the replays panic on purpose.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut chunk = log.len().div_ceil(2);
    while chunk >= 1 {
        let mut i = 0;
        while i < log.len() {
            let mut trial = log.clone();
            trial.drain(i..(i + chunk).min(log.len()));
            if replay_orders(&trial, orders).is_some_and(|(h, _)| h == how) {
                log = trial;
            } else {
                i += chunk;
            }
        }
        if chunk == 1 {
            break;
        }
        chunk = chunk.div_ceil(2);
    }
    std::panic::set_hook(hook);
    let mut text = format!("{how:?}: the orders that do it (order: frame, message):");
    for (k, bytes) in &log {
        let m = split_datagram(bytes).pop().and_then(|f| f.message);
        let _ = write!(text, "\n  {k}: {}\n     {m:?}", hex(bytes));
    }
    text
}

fn run_orders(inputs: u64, seed: u64, progress: &mpsc::Sender<Progress>) -> OrdersReport {
    let mut flight = OrdersFlight::new();
    let mut report = OrdersReport::default();
    let mut gen_ = Generator::new(seed ^ 0x6f72_6465_7273);
    let reply_bound = flight.g.core.links().count().max(1) * MAX_REPLIES_PER_LINK;
    let mut log: Vec<(u64, Vec<u8>)> = Vec::new();
    let start = Instant::now();
    let mut seq = 0u8;
    for n in 0..inputs {
        let sysid = flight.g.vehicle.autopilot().sysid();
        // GUIDED, arm and take off again now and then, so that most orders find the vehicle
        // flying, whatever the garbage did to it.
        let mut msgs = Vec::new();
        if n.is_multiple_of(RELAUNCH_EVERY) {
            for (command, p) in [
                (
                    MavCmd::MAV_CMD_DO_SET_MODE,
                    [1.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                ),
                (
                    MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                ),
                (
                    MavCmd::MAV_CMD_NAV_TAKEOFF,
                    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0],
                ),
            ] {
                let mut c = common::gcs::command_long(command, p);
                c.target_system = sysid;
                msgs.push(MavMessage::COMMAND_LONG(c));
            }
            report.relaunches += 1;
        }
        let m = order(&mut gen_, sysid);
        let name = m.message_name();
        msgs.push(m);
        for m in msgs {
            seq = seq.wrapping_add(1);
            let bytes = firedrone_sitl::mavlink::codec::encode(GCS_SYSID, 190, seq, &m);
            *report.by_kind.entry(m.message_name()).or_default() += 1;
            let handled = catch_unwind(AssertUnwindSafe(|| flight.order(&bytes)));
            let out = match handled {
                Ok(out) => out,
                Err(e) => {
                    log.push((n, bytes.clone()));
                    report.failure = Some(Failure {
                        input: n,
                        kind: None,
                        what: format!(
                            "{name}: {}\n{}",
                            panic_text(&*e),
                            minimise_orders(log, n + 1, Failed::Panic)
                        ),
                        bytes,
                    });
                    return report;
                }
            };
            report.max_replies = report.max_replies.max(out.len());
            assert!(
                out.len() <= reply_bound,
                "{name}: {} replies (order {n}, seed {seed}): {}",
                out.len(),
                hex(&bytes)
            );
            for o in out {
                for r in split_datagram(&o.bytes) {
                    if let Some(MavMessage::COMMAND_ACK(a)) = r.message {
                        *report.acks.entry(format!("{:?}", a.result)).or_default() += 1;
                    }
                }
            }
            log.push((n, bytes));
        }
        report.inputs += 1;
        match catch_unwind(AssertUnwindSafe(|| flight.fly())) {
            Ok(reboot) => report.reboots += reboot as u64,
            Err(e) => {
                report.failure = Some(Failure {
                    input: n,
                    kind: None,
                    what: format!(
                        "step/poll after {name}: {}\n{}",
                        panic_text(&*e),
                        minimise_orders(log, n + 1, Failed::Panic)
                    ),
                    bytes: Vec::new(),
                });
                return report;
            }
        }
        if !flight.finite() {
            // Cut the log down to the orders that do it, for the report.
            let text = minimise_orders(log, n + 1, Failed::NotFinite);
            report.not_finite = Some(format!("after order {n}; {text}"));
            report.wall = start.elapsed();
            return report;
        }
        if (n + 1).is_multiple_of(BATCH) {
            let _ = progress.send(Progress::Batch(n + 1));
        }
    }
    report.wall = start.elapsed();
    report
}

#[test]
fn legitimate_orders_with_garbage_fields_never_panic() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (inputs, seed) = ((frames() / 5).max(1), seed());
    let r = with_watchdog("orders soak", seed, move |tx| run_orders(inputs, seed, tx));
    if let Some(f) = &r.failure {
        panic!(
            "panic at order {} with FIREDRONE_SOAK_SEED={seed}: {}",
            f.input, f.what
        );
    }
    if let Some(text) = &r.not_finite {
        panic!("the simulated state stopped being finite (FIREDRONE_SOAK_SEED={seed}) {text}");
    }
    println!(
        "\n=== orders with garbage fields, from the GCS, FIREDRONE_SOAK_SEED={seed}: {} in {:.2} s \
         ({:.0}/s, {} physics steps each); by kind {:?}; ACK results {:?}; most replies to one: \
         {}; reboot requests {}; re-launches {}; the state stayed \
         finite ===",
        r.inputs,
        r.wall.as_secs_f64(),
        r.inputs as f64 / r.wall.as_secs_f64(),
        STEPS_PER_ORDER,
        r.by_kind,
        r.acks,
        r.max_replies,
        r.reboots,
        r.relaunches,
    );
    assert_eq!(r.inputs, inputs);
}
