//! The loop's part in the live video (`crate::video`): the streams started with the links
//! (a banner line per destination), a snapshot handed over when a stream asks for one, and a
//! recorded session's `flight.mp4` captured from its start to its end.

use std::path::Path;

use super::{Bound, Direction};
use crate::params::Key;
use crate::record::VIDEO;
use crate::sim::SimVehicle;
use crate::sim::camera_view::snapshot;
use crate::video::{Video, VideoPlan};

/// The streams of `plan` over `vehicle`'s site, and their banner lines; no streams when the
/// plan has none or there is no building to film (said on the banner).
pub(super) fn start(
    plan: &VideoPlan,
    vehicle: &SimVehicle,
) -> std::io::Result<(Option<Video>, Vec<Bound>)> {
    if plan.streams.is_empty() {
        return Ok((None, Vec::new()));
    }
    let Some(site) = vehicle.site() else {
        let off = Bound {
            carries: "video",
            direction: Direction::SendsTo,
            address: "none".into(),
            note: "no building to film (no site)".into(),
        };
        return Ok((None, vec![off]));
    };
    let bitrate_bps = (vehicle.params().get(Key::CAMERA_BITRATE_KBPS) * 1000.0).round() as u32;
    let video = Video::start(plan, &site, vehicle.config().camera, bitrate_bps)
        .map_err(std::io::Error::other)?;
    let mut bound = Vec::new();
    for info in video.streams() {
        for uri in &info.uris {
            bound.push(Bound {
                carries: "video",
                direction: Direction::SendsTo,
                address: uri.replacen("udp://", "udp:", 1),
                note: format!(
                    "{} H.264 {}×{} {} fps {} kbit/s",
                    info.kind.name(),
                    info.width_px,
                    info.height_px,
                    info.fps,
                    info.bitrate_bps / 1000
                ),
            });
        }
    }
    Ok((Some(video), bound))
}

/// Once a turn: the state to a stream that asked for it (a flag's load otherwise).
pub(super) fn feed(video: Option<&Video>, vehicle: &SimVehicle) {
    if let Some(v) = video {
        v.offer(|| snapshot(vehicle));
    }
}

/// A recorded session's video, into `dir`'s `flight.mp4`.
pub(super) fn start_capture(video: Option<&Video>, dir: &Path) {
    if let Some(v) = video
        && let Err(e) = v.start_capture(&dir.join(VIDEO))
    {
        tracing::warn!("the session's video: {e}");
    }
}

/// The session's video finished (before its debrief, which links to it).
pub(super) fn stop_capture(video: Option<&Video>) {
    if let Some(v) = video.filter(|v| v.is_capturing()) {
        match v.stop_capture() {
            Ok(s) => tracing::info!(
                "{}: {} frames, {:.1} s, {} bytes",
                s.path.display(),
                s.frames,
                s.duration_s,
                s.bytes
            ),
            Err(e) => tracing::warn!("the session's video: {e}"),
        }
    }
}
