//! `--video` and `--thermal`: the live streams' destinations, as a `video::VideoPlan`.
//!
//! `--video udp:HOST:PORT` (repeatable) sends the aiming stream to each destination; none given,
//! to QGroundControl's port on this machine (5600, + 10 per instance); `none` turns it off.
//! `--thermal udp:HOST:PORT` (repeatable, off by default) adds the thermal stream. A destination
//! off loopback needs `--allow-remote`, as a MAVLink listener does; it does not make the
//! vehicle reachable (nothing sent back to a video socket is read), so it does not call for
//! signing.

use std::net::SocketAddr;

use crate::link::Endpoint;
use crate::video::{QGC_VIDEO_PORT, StreamKind, StreamPlan, VideoPlan};

/// The streams of `--video` (`videos`) and `--thermal` (`thermals`) for instance `instance`.
pub fn video_plan(
    videos: &[String],
    thermals: &[String],
    instance: u16,
    allow_remote: bool,
) -> Result<VideoPlan, String> {
    let aiming = if videos.is_empty() {
        let port = QGC_VIDEO_PORT.wrapping_add(10 * instance);
        vec![SocketAddr::from(([127, 0, 0, 1], port))]
    } else {
        destinations("--video", videos, allow_remote)?
    };
    let thermal = destinations("--thermal", thermals, allow_remote)?;
    let streams = [(StreamKind::Aiming, aiming), (StreamKind::Thermal, thermal)]
        .into_iter()
        .filter(|(_, d)| !d.is_empty())
        .map(|(kind, destinations)| StreamPlan { kind, destinations })
        .collect();
    Ok(VideoPlan { streams })
}

/// `udp:HOST:PORT` words (`none` skipped), each once, on loopback unless `allow_remote`.
fn destinations(
    option: &str,
    given: &[String],
    allow_remote: bool,
) -> Result<Vec<SocketAddr>, String> {
    let mut out = Vec::new();
    for word in given.iter().filter(|w| *w != "none") {
        let addr = match word.parse::<Endpoint>() {
            Ok(Endpoint::Udp(a)) => a,
            Ok(Endpoint::Tcp(_)) => {
                return Err(format!(
                    "{option} {word}: only udp:HOST:PORT (RTP over UDP)"
                ));
            }
            Err(e) => return Err(format!("{option} {e}")),
        };
        if addr.port() == 0 {
            return Err(format!("{option} {word}: a destination needs a port"));
        }
        if !addr.ip().is_loopback() && !allow_remote {
            return Err(format!(
                "refusing to send video to {addr}: off this machine; pass --allow-remote"
            ));
        }
        if !out.contains(&addr) {
            out.push(addr);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(w: &[&str]) -> Vec<String> {
        w.iter().map(|s| s.to_string()).collect()
    }

    fn addr(s: &str) -> SocketAddr {
        s.parse().unwrap()
    }

    #[test]
    fn by_default_the_aiming_stream_goes_to_qgroundcontrols_port_per_instance() {
        let plan = video_plan(&[], &[], 0, false).unwrap();
        assert_eq!(
            plan.streams,
            vec![StreamPlan {
                kind: StreamKind::Aiming,
                destinations: vec![addr("127.0.0.1:5600")],
            }]
        );
        let third = video_plan(&[], &[], 2, false).unwrap();
        assert_eq!(third.streams[0].destinations, vec![addr("127.0.0.1:5620")]);
    }

    #[test]
    fn video_is_repeatable_none_turns_it_off_and_thermal_is_a_second_stream() {
        let plan = video_plan(
            &words(&[
                "udp:127.0.0.1:5600",
                "udp:127.0.0.1:5601",
                "udp:127.0.0.1:5600",
            ]),
            &words(&["udp:127.0.0.1:5700"]),
            0,
            false,
        )
        .unwrap();
        assert_eq!(plan.streams.len(), 2);
        assert_eq!(
            plan.streams[0].destinations,
            vec![addr("127.0.0.1:5600"), addr("127.0.0.1:5601")],
            "each destination once"
        );
        assert_eq!(plan.streams[1].kind, StreamKind::Thermal);
        assert_eq!(plan.streams[1].destinations, vec![addr("127.0.0.1:5700")]);
        assert!(
            video_plan(&words(&["none"]), &[], 0, false)
                .unwrap()
                .streams
                .is_empty()
        );
        let thermal_only =
            video_plan(&words(&["none"]), &words(&["udp:127.0.0.1:5700"]), 0, false).unwrap();
        assert_eq!(thermal_only.streams.len(), 1);
        assert_eq!(thermal_only.streams[0].kind, StreamKind::Thermal);
    }

    #[test]
    fn a_bad_or_remote_destination_is_refused_with_its_words() {
        let refusal = |v: &[&str], remote| video_plan(&words(v), &[], 0, remote).unwrap_err();
        assert_eq!(
            refusal(&["tcp:127.0.0.1:5600"], false),
            "--video tcp:127.0.0.1:5600: only udp:HOST:PORT (RTP over UDP)"
        );
        assert!(refusal(&["udp:nowhere"], false).starts_with("--video "));
        assert_eq!(
            refusal(&["udp:127.0.0.1:0"], false),
            "--video udp:127.0.0.1:0: a destination needs a port"
        );
        assert_eq!(
            refusal(&["udp:192.0.2.7:5600"], false),
            "refusing to send video to 192.0.2.7:5600: off this machine; pass --allow-remote"
        );
        let remote = video_plan(&words(&["udp:192.0.2.7:5600"]), &[], 0, true).unwrap();
        assert_eq!(remote.streams[0].destinations, vec![addr("192.0.2.7:5600")]);
        let thermal = video_plan(&[], &words(&["udp:192.0.2.7:1"]), 0, false).unwrap_err();
        assert!(thermal.starts_with("refusing to send video"), "{thermal}");
    }
}
