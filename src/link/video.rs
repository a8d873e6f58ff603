//! The loop's part in the live video (`crate::video`): the streams started with the links
//! (a banner line per destination), a snapshot handed over when a stream asks for one, and a
//! recorded session's `flight.mp4` captured from its start to its end.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::camera::VideoCaptureSink;
use super::photos::highest_numbered;
use super::{Bound, Direction};
use crate::mavlink::VideoStream;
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

/// The running streams as the camera component announces them (VIDEO_STREAM_INFORMATION):
/// ids from 1 in the plan's order, the URI QGroundControl listens on (`udp://0.0.0.0:PORT`,
/// the first destination's port).
pub(super) fn announced(video: &Video) -> Vec<VideoStream> {
    (1..)
        .zip(video.streams())
        .map(|(id, info)| VideoStream {
            id,
            name: info.kind.name().into(),
            uri: format!("udp://0.0.0.0:{}", info.port),
            width: u16::try_from(info.width_px).unwrap_or(u16::MAX),
            height: u16::try_from(info.height_px).unwrap_or(u16::MAX),
            fps: info.fps as f32,
            bitrate_bps: info.bitrate_bps,
            hfov_deg: info.hfov_deg.round() as u16,
            thermal: info.thermal,
            running: true,
        })
        .collect()
}

/// Where MAV_CMD_VIDEO_START_CAPTURE records: the aiming stream's MP4 writer, into `dir`'s
/// next `video-NNNN.mp4`. None without video or without a folder.
pub(super) fn capture_sink(
    video: Option<&Arc<Video>>,
    dir: Option<PathBuf>,
) -> Option<Box<dyn VideoCaptureSink>> {
    Some(Box::new(CommandedCapture {
        video: Arc::clone(video?),
        dir: dir?,
        file: None,
    }))
}

/// A capture started by command (a recorded session's `flight.mp4` is not one: a stop by
/// command leaves it running).
struct CommandedCapture {
    video: Arc<Video>,
    dir: PathBuf,
    file: Option<PathBuf>,
}

impl VideoCaptureSink for CommandedCapture {
    fn start(&mut self, stream_id: u8) -> Result<(), String> {
        if stream_id > 1 {
            return Err(format!("stream {stream_id}: only 1 is recorded"));
        }
        if self.video.is_capturing() {
            return Err("already recording".into());
        }
        std::fs::create_dir_all(&self.dir).map_err(|e| format!("storage: {}", e.kind()))?;
        let number = highest_numbered(&self.dir, "video-", ".mp4") + 1;
        let path = self.dir.join(format!("video-{number:04}.mp4"));
        self.video
            .start_capture(&path)
            .map_err(|e| format!("video: {}", e.reason))?;
        self.file = Some(path);
        Ok(())
    }

    fn stop(&mut self) -> Result<(), String> {
        if self.file.take().is_none() {
            return Err("not recording".into());
        }
        match self.video.stop_capture() {
            Ok(s) => {
                tracing::info!(
                    "{}: {} frames, {:.1} s",
                    s.path.display(),
                    s.frames,
                    s.duration_s
                );
                Ok(())
            }
            Err(e) => Err(format!("video: {}", e.reason)),
        }
    }
}
