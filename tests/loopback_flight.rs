//! A ground station over real loopback TCP against the binary (at 10× real time): read all
//! parameters, set one and upload a mission, read both back after a restart, GUIDED, arm,
//! take off to 32 m, LOCAL_NED point, GLOBAL point, LOCAL_OFFSET_NED altitude change, hold under a datagram flood, land,
//! disarm. Positions and acknowledgements are asserted with numbers.
#![allow(deprecated)]

mod common;

use std::io::{Read, Write};
use std::net::{TcpStream, UdpSocket};
use std::time::{Duration, Instant};

use common::gcs::{HOME, command_long};
use common::sitl::{Sitl, free_port, run_command};
use firedrone_sitl::mavlink::codec::{FrameSplitter, encode};
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::vehicle::LocalFrame;
use nalgebra::Vector3;

fn start(tcp: u16, udp: u16, state: &std::path::Path, wipe: bool) -> Sitl {
    let mut c = run_command(state);
    c.args(["--out", "none", "--speedup", "10"])
        .arg(format!("--listen=tcp:127.0.0.1:{tcp}"))
        .arg(format!("--listen=udp:127.0.0.1:{udp}"));
    if wipe {
        c.arg("--wipe");
    }
    Sitl(c.spawn().unwrap())
}

struct Gcs {
    stream: TcpStream,
    splitter: FrameSplitter,
    /// Frames read but not yet looked at.
    pending: std::collections::VecDeque<MavMessage>,
    seq: u8,
    /// Latest LOCAL_POSITION_NED.
    local: Option<LOCAL_POSITION_NED_DATA>,
    armed: bool,
}

impl Gcs {
    fn connect(tcp: u16) -> Self {
        let end = Instant::now() + Duration::from_secs(10);
        let stream = loop {
            match TcpStream::connect(("127.0.0.1", tcp)) {
                Ok(s) => break s,
                Err(_) if Instant::now() < end => std::thread::sleep(Duration::from_millis(50)),
                Err(e) => panic!("cannot connect: {e}"),
            }
        };
        stream
            .set_read_timeout(Some(Duration::from_millis(20)))
            .unwrap();
        let mut g = Self {
            stream,
            splitter: FrameSplitter::default(),
            pending: Default::default(),
            seq: 0,
            local: None,
            armed: false,
        };
        assert!(
            g.wait(5.0, |m| matches!(m, MavMessage::HEARTBEAT(_)))
                .is_some(),
            "no heartbeat"
        );
        g
    }

    fn send(&mut self, msg: MavMessage) {
        self.seq = self.seq.wrapping_add(1);
        self.stream
            .write_all(&encode(255, 190, self.seq, &msg))
            .unwrap();
    }

    /// Reads until `pred` accepts a message (returned) or `timeout` wall seconds pass.
    fn wait(
        &mut self,
        timeout: f64,
        mut pred: impl FnMut(&MavMessage) -> bool,
    ) -> Option<MavMessage> {
        let end = Instant::now() + Duration::from_secs_f64(timeout);
        let mut buf = [0u8; 8192];
        while Instant::now() < end {
            if self.pending.is_empty() {
                let n = match self.stream.read(&mut buf) {
                    Ok(0) => panic!("the vehicle closed the connection"),
                    Ok(n) => n,
                    Err(_) => continue,
                };
                let frames = self.splitter.push(&buf[..n]);
                self.pending
                    .extend(frames.into_iter().filter_map(|f| f.message));
            }
            while let Some(m) = self.pending.pop_front() {
                match &m {
                    MavMessage::LOCAL_POSITION_NED(p) => self.local = Some(p.clone()),
                    MavMessage::HEARTBEAT(h) if common::sitl::from_autopilot(h) => {
                        self.armed = h
                            .base_mode
                            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
                    }
                    _ => {}
                }
                if pred(&m) {
                    return Some(m);
                }
            }
        }
        None
    }

    fn command(&mut self, command: MavCmd, p: [f32; 7]) -> MavResult {
        self.send(MavMessage::COMMAND_LONG(command_long(command, p)));
        match self.wait(
            3.0,
            |m| matches!(m, MavMessage::COMMAND_ACK(a) if a.command == command),
        ) {
            Some(MavMessage::COMMAND_ACK(a)) => a.result,
            _ => panic!("no COMMAND_ACK for {command:?}"),
        }
    }

    fn position(&self) -> Vector3<f64> {
        let p = self.local.as_ref().expect("LOCAL_POSITION_NED streamed");
        Vector3::new(p.x as f64, p.y as f64, p.z as f64)
    }

    /// Waits (wall seconds) until the vehicle is within `tol` of `target` and slow.
    fn reach(&mut self, target: Vector3<f64>, tol: f64, timeout: f64) -> f64 {
        let start = Instant::now();
        let got = self.wait(timeout, |m| {
            matches!(m, MavMessage::LOCAL_POSITION_NED(p)
                if (Vector3::new(p.x as f64, p.y as f64, p.z as f64) - target).norm() < tol
                    && Vector3::new(p.vx as f64, p.vy as f64, p.vz as f64).norm() < 0.2)
        });
        assert!(
            got.is_some(),
            "did not reach {target}: at {}",
            self.position()
        );
        start.elapsed().as_secs_f64()
    }

    fn local_target(&mut self, frame: MavFrame, mask: u16, p: [f32; 3]) {
        self.send(MavMessage::SET_POSITION_TARGET_LOCAL_NED(
            SET_POSITION_TARGET_LOCAL_NED_DATA {
                x: p[0],
                y: p[1],
                z: p[2],
                type_mask: PositionTargetTypemask::from_bits_truncate(mask),
                target_system: 1,
                target_component: 1,
                coordinate_frame: frame,
                ..Default::default()
            },
        ));
    }

    fn param(&mut self, name: &str) -> f32 {
        self.send(MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: -1,
            target_system: 1,
            target_component: 1,
            param_id: name.into(),
        }));
        match self.wait(3.0, |m| matches!(m, MavMessage::PARAM_VALUE(p) if p.param_id.to_str().unwrap_or("").trim_end_matches('\0') == name)) {
            Some(MavMessage::PARAM_VALUE(p)) => p.param_value,
            _ => panic!("no PARAM_VALUE for {name}"),
        }
    }
}

#[test]
fn guided_flight_over_tcp_with_parameters_surviving_a_restart() {
    let state = tempfile::tempdir().unwrap();
    let (tcp, udp) = (free_port(), free_port());
    let sitl = start(tcp, udp, state.path(), true);
    let mut g = Gcs::connect(tcp);

    // Parameters: all of them, then one set and read back after a restart.
    g.send(MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
        target_system: 1,
        target_component: 1,
    }));
    let mut seen = std::collections::BTreeSet::new();
    let mut count = usize::MAX;
    while seen.len() < count {
        match g.wait(3.0, |m| matches!(m, MavMessage::PARAM_VALUE(_))) {
            Some(MavMessage::PARAM_VALUE(p)) => {
                count = p.param_count as usize;
                seen.insert(p.param_index);
            }
            _ => panic!("parameter download stalled at {} of {count}", seen.len()),
        }
    }
    assert!(count >= 50);
    assert_eq!(g.param("WPNAV_SPEED"), 500.0);
    g.send(MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: 700.0,
        target_system: 1,
        target_component: 1,
        param_id: "WPNAV_SPEED".into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    }));
    assert!(
        g.wait(
            3.0,
            |m| matches!(m, MavMessage::PARAM_VALUE(p) if p.param_value == 700.0)
        )
        .is_some()
    );
    // A two-item mission (home and a take-off to 12 m), uploaded before the restart too.
    g.send(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
        count: 2,
        target_system: 1,
        target_component: 1,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        opaque_id: 0,
    }));
    for seq in 0..2u16 {
        assert!(
            g.wait(
                3.0,
                |m| matches!(m, MavMessage::MISSION_REQUEST_INT(r) if r.seq == seq)
            )
            .is_some(),
            "item {seq} requested"
        );
        g.send(MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
            seq,
            command: if seq == 0 {
                MavCmd::MAV_CMD_NAV_WAYPOINT
            } else {
                MavCmd::MAV_CMD_NAV_TAKEOFF
            },
            frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            z: 12.0,
            target_system: 1,
            target_component: 1,
            autocontinue: 1,
            ..Default::default()
        }));
    }
    assert!(
        g.wait(3.0, |m| matches!(m, MavMessage::MISSION_ACK(a)
            if a.mavtype == MavMissionResult::MAV_MISSION_ACCEPTED))
            .is_some()
    );
    // The state directory has it once the loop has written it.
    let mission_file = state.path().join("mission.toml");
    let end = Instant::now() + Duration::from_secs(3);
    while !mission_file.exists() && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(20));
    }
    drop(g);
    drop(sitl);
    let _sitl = start(tcp, udp, state.path(), false);
    let mut g = Gcs::connect(tcp);
    assert_eq!(
        g.param("WPNAV_SPEED"),
        700.0,
        "persisted across the restart"
    );
    g.send(MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq: 1,
        target_system: 1,
        target_component: 1,
        mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
    }));
    match g.wait(3.0, |m| matches!(m, MavMessage::MISSION_ITEM_INT(_))) {
        Some(MavMessage::MISSION_ITEM_INT(i)) => {
            assert_eq!(
                (i.command, i.z),
                (MavCmd::MAV_CMD_NAV_TAKEOFF, 12.0),
                "mission persisted"
            )
        }
        _ => panic!("no mission item after the restart"),
    }

    // GUIDED, arm, take off to 32 m.
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_DO_SET_MODE,
            [1.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        MavResult::MAV_RESULT_ACCEPTED
    );
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        MavResult::MAV_RESULT_ACCEPTED
    );
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 32.0]
        ),
        MavResult::MAV_RESULT_ACCEPTED
    );
    g.reach(Vector3::new(0.0, 0.0, -32.0), 0.3, 10.0);
    // A LOCAL_NED point.
    g.local_target(MavFrame::MAV_FRAME_LOCAL_NED, 0x0DF8, [15.0, 10.0, -32.0]);
    g.reach(Vector3::new(15.0, 10.0, -32.0), 0.3, 10.0);
    // A GLOBAL point (relative altitude).
    let goal = LocalFrame { origin: HOME }.to_geo(&Vector3::new(-10.0, 5.0, -32.0));
    g.send(MavMessage::SET_POSITION_TARGET_GLOBAL_INT(
        SET_POSITION_TARGET_GLOBAL_INT_DATA {
            lat_int: (goal.lat_deg * 1e7).round() as i32,
            lon_int: (goal.lon_deg * 1e7).round() as i32,
            alt: 32.0,
            type_mask: PositionTargetTypemask::from_bits_truncate(0x0DF8),
            target_system: 1,
            target_component: 1,
            coordinate_frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            ..Default::default()
        },
    ));
    // Settle close in: the offset below is taken from wherever the vehicle is.
    g.reach(Vector3::new(-10.0, 5.0, -32.0), 0.05, 10.0);
    // Change altitude with LOCAL_OFFSET_NED (QGroundControl's way): 6 m down.
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_OFFSET_NED,
        0xFFF8,
        [0.0, 0.0, 6.0],
    );
    g.reach(Vector3::new(-10.0, 5.0, -26.0), 0.1, 10.0);

    // Hold for 10 simulated seconds while another socket floods the UDP port with garbage.
    let hold = g.position();
    let flood = UdpSocket::bind("127.0.0.1:0").unwrap();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let sent_so_far = std::sync::Arc::new(std::sync::atomic::AtomicU32::new(0));
    let flooder = {
        let (stop, sent_so_far) = (stop.clone(), sent_so_far.clone());
        std::thread::spawn(move || {
            let mut n = 0u32;
            while !stop.load(std::sync::atomic::Ordering::Relaxed) && n < 20_000 {
                let junk: Vec<u8> = (0..(n % 290)).map(|k| (k ^ n) as u8).collect();
                let _ = flood.send_to(&junk, ("127.0.0.1", udp));
                n += 1;
                sent_so_far.store(n, std::sync::atomic::Ordering::Relaxed);
                std::thread::sleep(Duration::from_micros(100));
            }
            n
        })
    };
    let mut worst: f64 = 0.0;
    // At least 1 s and 5,000 datagrams (a loaded machine sends them more slowly).
    let end = Instant::now() + Duration::from_secs(1);
    let give_up = Instant::now() + Duration::from_secs(30);
    while (Instant::now() < end || sent_so_far.load(std::sync::atomic::Ordering::Relaxed) < 5_000)
        && Instant::now() < give_up
    {
        g.wait(0.05, |_| false);
        worst = worst.max((g.position() - hold).norm());
    }
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            [148.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        MavResult::MAV_RESULT_ACCEPTED,
        "answers during the flood"
    );
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let sent = flooder.join().unwrap();
    assert!(sent > 5_000, "the flood sent {sent} datagrams");
    assert!(worst < 0.1, "hold error {worst} m under the flood");

    // Land and disarm.
    assert_eq!(
        g.command(MavCmd::MAV_CMD_NAV_LAND, [0.0; 7]),
        MavResult::MAV_RESULT_ACCEPTED
    );
    let landed = g.wait(15.0, |m| matches!(m, MavMessage::HEARTBEAT(h) if common::sitl::from_autopilot(h) && !h.base_mode.contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)));
    assert!(
        landed.is_some(),
        "did not land and disarm: at {}",
        g.position()
    );
    g.wait(0.3, |_| false);
    let p = g.position();
    assert!(
        p.z.abs() < 0.05 && (p.xy() - nalgebra::Vector2::new(-10.0, 5.0)).norm() < 0.3,
        "landed at {p}"
    );
}
