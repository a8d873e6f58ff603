//! The binary on real loopback sockets: UDP out (the vehicle sends first), UDP listen, TCP
//! listen, several clients at once, and a flood that must not stop the vehicle answering.
#![allow(deprecated)]

mod common;

use std::io::{Read, Write};
use std::net::{TcpStream, UdpSocket};
use std::process::Command;
use std::time::{Duration, Instant};

use common::sitl::{Sitl, free_port, is_version_ack, run_command, udp_wait};
use firedrone_sitl::mavlink::codec::{FrameSplitter, encode};
use firedrone_sitl::mavlink::dialect::*;

fn start(args: &[String], state: &std::path::Path) -> Sitl {
    Sitl(
        run_command(state)
            .args(args)
            .arg("--wipe")
            .spawn()
            .expect("binary starts"),
    )
}

fn request_version() -> Vec<u8> {
    encode(
        255,
        190,
        0,
        &MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: 148.0,
            command: MavCmd::MAV_CMD_REQUEST_MESSAGE,
            target_system: 1,
            target_component: 1,
            ..Default::default()
        }),
    )
}

#[test]
fn udp_out_udp_listen_and_tcp_clients_at_once_survive_a_flood() {
    let state = tempfile::tempdir().unwrap();
    let out_port = free_port();
    let udp_port = free_port();
    let tcp_port = free_port();
    let out = UdpSocket::bind(("127.0.0.1", out_port)).unwrap();
    let _sitl = start(
        &[
            format!("--out=udp:127.0.0.1:{out_port}"),
            format!("--listen=udp:127.0.0.1:{udp_port}"),
            format!("--listen=tcp:127.0.0.1:{tcp_port}"),
        ],
        state.path(),
    );
    // 1. The vehicle sends first to --out.
    assert!(
        udp_wait(&out, Duration::from_secs(10), |m| matches!(
            m,
            MavMessage::HEARTBEAT(_)
        )),
        "no heartbeat on --out"
    );

    // 2. A UDP client on the listening port.
    let client = UdpSocket::bind("127.0.0.1:0").unwrap();
    client.connect(("127.0.0.1", udp_port)).unwrap();
    client.send(&request_version()).unwrap();
    assert!(
        udp_wait(&client, Duration::from_secs(5), is_version_ack),
        "no ACK on the UDP listen port"
    );

    // 3. A TCP client.
    let mut tcp = TcpStream::connect(("127.0.0.1", tcp_port)).unwrap();
    tcp.set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    tcp.write_all(&request_version()).unwrap();
    let (mut splitter, mut buf, mut got) = (FrameSplitter::default(), [0u8; 4096], false);
    let end = Instant::now() + Duration::from_secs(5);
    while !got && Instant::now() < end {
        if let Ok(n) = tcp.read(&mut buf) {
            got = splitter
                .push(&buf[..n])
                .iter()
                .any(|f| f.message.as_ref().is_some_and(is_version_ack));
        }
    }
    assert!(got, "no ACK on TCP");

    // 4. A flood of 10,000 garbage and valid-but-foreign datagrams in about a second, from a
    //    third client, while the UDP client keeps asking: it must keep getting answers.
    let flood = UdpSocket::bind("127.0.0.1:0").unwrap();
    flood.connect(("127.0.0.1", udp_port)).unwrap();
    let foreign = encode(
        255,
        190,
        0,
        &MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            param1: 1.0,
            target_system: 99,
            target_component: 1,
            ..Default::default()
        }),
    );
    let start = Instant::now();
    let mut answered = 0;
    for i in 0..10_000u32 {
        let garbage: Vec<u8> = (0..(i % 280)).map(|k| (k * 31 + i) as u8).collect();
        let _ = flood.send(if i % 2 == 0 { &garbage } else { &foreign });
        if i % 1000 == 0 {
            // A GCS retries an unanswered command (QGroundControl and MAVProxy try 3 times):
            // a datagram the kernel dropped from a full socket buffer is a lost request,
            // exactly as on a radio link, but every retried request must be answered.
            let answer = (0..3).any(|_| {
                client.send(&request_version()).unwrap();
                udp_wait(&client, Duration::from_millis(500), is_version_ack)
            });
            answered += usize::from(answer);
        }
        // Pace at about 10,000 datagrams per second.
        let due = Duration::from_micros(100 * i as u64);
        if let Some(wait) = due.checked_sub(start.elapsed()) {
            std::thread::sleep(wait);
        }
    }
    assert!(
        answered == 10,
        "answered {answered} of 10 requests during the flood"
    );
    // Still flying (well, standing), still talking, and the foreign arm command did nothing.
    client.send(&request_version()).unwrap();
    assert!(udp_wait(&client, Duration::from_secs(2), is_version_ack));
    assert!(udp_wait(
        &client,
        Duration::from_secs(3),
        |m| matches!(m, MavMessage::HEARTBEAT(h) if common::sitl::from_autopilot(h) && !h.base_mode.contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED))
    ));
}

#[test]
fn refuses_to_listen_on_a_remote_address_without_the_flag() {
    let state = tempfile::tempdir().unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
        .args([
            "run",
            "--listen",
            "tcp:0.0.0.0:5999",
            "--out",
            "none",
            "--state-dir",
        ])
        .arg(state.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        stderr.contains("--allow-remote") && stderr.contains("0.0.0.0:5999"),
        "{stderr}"
    );
}
