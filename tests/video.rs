//! The live video through the binary, read as raw RTP (no GStreamer needed; the real
//! receivers are in tests/interop/test_video.py): `--video` and `--thermal` each get a stream
//! of RFC 6184 packets at the camera's rate, the banner names them, and a destination off this
//! machine is refused without `--allow-remote`.

mod common;

use std::io::Read;
use std::net::UdpSocket;
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::sitl::{Sitl, run_command};

/// The fields of an RTP header (RFC 3550 §5.1) and the payload's first bytes.
#[derive(Debug, Clone, Copy)]
struct Rtp {
    version: u8,
    marker: bool,
    payload_type: u8,
    sequence: u16,
    timestamp: u32,
    ssrc: u32,
    nal_type: u8,
    len: usize,
}

fn parse(p: &[u8]) -> Rtp {
    Rtp {
        version: p[0] >> 6,
        marker: p[1] & 0x80 != 0,
        payload_type: p[1] & 0x7f,
        sequence: u16::from_be_bytes([p[2], p[3]]),
        timestamp: u32::from_be_bytes([p[4], p[5], p[6], p[7]]),
        ssrc: u32::from_be_bytes([p[8], p[9], p[10], p[11]]),
        nal_type: p[12] & 0x1f,
        len: p.len(),
    }
}

/// Every packet that arrives on `socket` for `wall`.
fn receive(socket: &UdpSocket, wall: Duration) -> Vec<Rtp> {
    socket
        .set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    let end = Instant::now() + wall;
    let mut buf = [0u8; 2048];
    let mut packets = Vec::new();
    while Instant::now() < end {
        if let Ok(n) = socket.recv(&mut buf) {
            packets.push(parse(&buf[..n]));
        }
    }
    packets
}

fn receiver() -> (UdpSocket, u16) {
    let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let port = socket.local_addr().unwrap().port();
    (socket, port)
}

#[test]
fn each_stream_is_rfc_6184_rtp_at_the_cameras_rate() {
    let state = tempfile::tempdir().unwrap();
    let (aiming, aiming_port) = receiver();
    let (thermal, thermal_port) = receiver();
    let mut cmd = run_command(state.path());
    cmd.args(["--wipe", "--out", "none", "--listen", "udp:127.0.0.1:0"])
        .arg(format!("--video=udp:127.0.0.1:{aiming_port}"))
        .arg(format!("--thermal=udp:127.0.0.1:{thermal_port}"))
        .stdout(Stdio::piped());
    let mut sitl = Sitl(cmd.spawn().unwrap());
    let mut stdout = sitl.0.stdout.take().unwrap();
    let packets = receive(&aiming, Duration::from_secs(5));
    let thermal_packets = receive(&thermal, Duration::from_millis(500));
    drop(sitl);
    let mut banner = String::new();
    stdout.read_to_string(&mut banner).unwrap();
    assert!(
        banner.contains(&format!(
            "video sends to     udp:127.0.0.1:{aiming_port} (Aiming H.264 640×360 30 fps 2000 kbit/s)"
        )),
        "{banner}"
    );
    assert!(banner.contains(&format!("udp:127.0.0.1:{thermal_port} (Thermal")));

    assert!(packets.len() > 30, "{} packets", packets.len());
    let ssrc = packets[0].ssrc;
    for pair in packets.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        assert_eq!(b.sequence, a.sequence.wrapping_add(1), "no gap on loopback");
        assert_eq!(b.ssrc, ssrc);
        // A timestamp changes only after a marked packet (an access unit's last).
        if b.timestamp != a.timestamp {
            assert!(a.marker, "{a:?} then {b:?}");
        }
    }
    for p in &packets {
        assert_eq!((p.version, p.payload_type), (2, 96));
        assert!(p.len <= 1200);
        // Single NAL units (1, 5), a STAP-A of SPS and PPS (24), FU-A fragments (28).
        assert!([1, 5, 24, 28].contains(&p.nal_type), "{p:?}");
    }
    // Frames: one marked packet each, 3000 ticks of 90 kHz apart at 30 fps (a frame skipped on
    // a loaded machine makes a gap of a multiple of that). The rate itself is measured with the
    // release binary and a real decoder (tests/interop/test_video.py).
    let frames: Vec<u32> = packets
        .iter()
        .filter(|p| p.marker)
        .map(|p| p.timestamp)
        .collect();
    let steps: Vec<u32> = frames.windows(2).map(|w| w[1].wrapping_sub(w[0])).collect();
    assert!(
        steps
            .iter()
            .all(|s| *s >= 2999 && (s % 3000 <= 1 || s % 3000 >= 2999)),
        "{steps:?}"
    );
    let span_s = f64::from(frames.last().unwrap().wrapping_sub(frames[0])) / 90_000.0;
    // A STAP-A (SPS + PPS) opens each key frame, about once a second.
    let keys = packets.iter().filter(|p| p.nal_type == 24).count() as f64;
    assert!(
        (keys - span_s).abs() <= 1.5,
        "{keys} key frames in {span_s:.2} s"
    );

    assert!(thermal_packets.len() > 5);
    assert_ne!(thermal_packets[0].ssrc, ssrc, "each stream its own SSRC");
}

#[test]
fn video_off_this_machine_needs_allow_remote() {
    let state = tempfile::tempdir().unwrap();
    let out = run_command(state.path())
        .args(["--video", "udp:192.0.2.1:5600"])
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(
            "refusing to send video to 192.0.2.1:5600: off this machine; pass --allow-remote"
        ),
        "{stderr}"
    );
}
