//! Live video: the aiming camera's picture as RTP H.264 over UDP (what QGroundControl shows on
//! port 5600), a white-hot thermal stream beside it when asked, and an MP4 of the aiming stream
//! while capturing (a recorded session's `flight.mp4`). An I/O edge beside `link`; nothing
//! below `sim` knows of it.
//!
//! Time and cost: each stream is a thread of its own that renders (`camera::Renderer`),
//! encodes (`encoder`, openh264) and sends (`rtp`) at the camera's rate in wall-clock time,
//! whatever the speedup. It asks the simulation for the state through its `Feed`: it raises a
//! flag, the link loop sees it at its next turn (one atomic load a turn otherwise), takes a
//! `sim::camera_view::snapshot` and leaves it in the single slot. The loop never waits for a
//! frame; a frame whose snapshot has not come within one frame period is skipped.
//!
//! The rooms: `encoder` (pictures to Annex-B access units), `rtp` (access units to RFC 6184
//! packets), `capture` (access units to MP4), `worker` (a stream's thread and its feed).

mod capture;
mod encoder;
mod rtp;
mod worker;

pub use capture::{Capture, CaptureError, CaptureSummary};
pub use encoder::{AccessUnit, H264, nal_type, nal_units};
pub use rtp::{CLOCK_HZ, MAX_PACKET, PAYLOAD_TYPE, RtpStream, rtp_time};

use std::net::SocketAddr;
use std::path::Path;
use std::time::Duration;

use crate::camera::{CameraConfig, Renderer, Site, Snapshot, View};
use worker::Worker;

/// QGroundControl's default video port (`udp://0.0.0.0:5600`).
pub const QGC_VIDEO_PORT: u16 = 5600;

/// Which picture a stream shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StreamKind {
    /// The aiming camera as configured (`FD_CAM_VIEW`), HUD and all: "Aiming".
    Aiming,
    /// The same camera in the white-hot thermal palette: "Thermal".
    Thermal,
}

impl StreamKind {
    /// The stream's name, as the camera protocol's VIDEO_STREAM_INFORMATION gives it.
    pub fn name(self) -> &'static str {
        match self {
            StreamKind::Aiming => "Aiming",
            StreamKind::Thermal => "Thermal",
        }
    }
}

/// One stream to send: what it shows and where it goes (every destination gets the same
/// packets).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StreamPlan {
    pub kind: StreamKind,
    pub destinations: Vec<SocketAddr>,
}

/// The streams of a run, decided by `startup` (`--video`, `--thermal`); none: no video.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct VideoPlan {
    pub streams: Vec<StreamPlan>,
}

/// A stream as a GCS is told of it (VIDEO_STREAM_INFORMATION) and the banner says it.
#[derive(Clone, Debug, PartialEq)]
pub struct StreamInfo {
    pub kind: StreamKind,
    /// Where it goes, as QGroundControl parses a stream URI: `udp://HOST:PORT`.
    pub uris: Vec<String>,
    /// The first destination's port (where the GCS listens).
    pub port: u16,
    pub width_px: u32,
    pub height_px: u32,
    pub fps: f64,
    pub bitrate_bps: u32,
    pub hfov_deg: f64,
    /// Whether the picture is thermal (VIDEO_STREAM_STATUS_FLAGS_THERMAL).
    pub thermal: bool,
}

/// The running streams. Dropping it stops their threads (a capture in progress is finished).
pub struct Video {
    workers: Vec<Worker>,
    infos: Vec<StreamInfo>,
}

impl Video {
    /// Starts a thread per stream of `plan`, filming `site` through `camera` at `bitrate_bps`.
    /// An empty plan starts nothing.
    pub fn start(
        plan: &VideoPlan,
        site: &Site,
        camera: CameraConfig,
        bitrate_bps: u32,
    ) -> Result<Self, String> {
        let mut workers = Vec::new();
        let mut infos = Vec::new();
        for stream in &plan.streams {
            let config = match stream.kind {
                StreamKind::Aiming => camera,
                StreamKind::Thermal => CameraConfig {
                    view: View::Thermal,
                    ..camera
                },
            };
            let renderer = Renderer::new(site, config)
                .map_err(|e| format!("the {} stream's camera: {e}", stream.kind.name()))?;
            let encoder = H264::new(config.width_px, config.height_px, config.fps, bitrate_bps)?;
            let sockets = worker::sockets(&stream.destinations)
                .map_err(|e| format!("the {} stream's socket: {e}", stream.kind.name()))?;
            infos.push(StreamInfo {
                kind: stream.kind,
                uris: stream
                    .destinations
                    .iter()
                    .map(|d| format!("udp://{d}"))
                    .collect(),
                port: stream
                    .destinations
                    .first()
                    .map_or(QGC_VIDEO_PORT, |d| d.port()),
                width_px: config.width_px,
                height_px: config.height_px,
                fps: config.fps,
                bitrate_bps,
                hfov_deg: config.hfov_deg,
                thermal: config.view == View::Thermal,
            });
            workers.push(Worker::spawn(stream.kind, renderer, encoder, sockets)?);
        }
        Ok(Self { workers, infos })
    }

    /// The streams, in the plan's order.
    pub fn streams(&self) -> &[StreamInfo] {
        &self.infos
    }

    /// The link loop's hook, once a turn: when a stream has asked for the state, `snapshot`
    /// is taken (once, whichever streams asked) and left for it; otherwise nothing happens.
    pub fn offer(&self, snapshot: impl FnOnce() -> Snapshot) {
        if !self.workers.iter().any(|w| w.feed.wants()) {
            return;
        }
        let snapshot = snapshot();
        for worker in &self.workers {
            worker.feed.offer(&snapshot);
        }
    }

    /// Starts writing the aiming stream (the first) to an MP4 at `path` from its next key
    /// frame, which is asked for at once. Refused while capturing, without a stream, or when
    /// the file cannot be created.
    pub fn start_capture(&self, path: &Path) -> Result<(), CaptureError> {
        let refuse = |reason: &str| CaptureError {
            path: path.to_path_buf(),
            reason: reason.into(),
        };
        let (Some(worker), Some(info)) = (self.workers.first(), self.infos.first()) else {
            return Err(refuse("no video stream to capture (--video none)"));
        };
        let mut slot = worker.feed.capture();
        if let Some(c) = slot.as_ref() {
            return Err(refuse(&format!(
                "already capturing to {}",
                c.path().display()
            )));
        }
        *slot = Some(Capture::create(path, info.width_px, info.height_px)?);
        worker.feed.force_key_frame();
        Ok(())
    }

    /// Ends the capture: the MP4's index written, what it holds told. Refused when not
    /// capturing.
    pub fn stop_capture(&self) -> Result<CaptureSummary, CaptureError> {
        let taken = self.workers.first().and_then(|w| w.feed.capture().take());
        let Some(capture) = taken else {
            return Err(CaptureError {
                path: Default::default(),
                reason: "not capturing".into(),
            });
        };
        let fps = self.infos.first().map_or(30.0, |i| i.fps);
        capture.finish(Duration::from_secs_f64(1.0 / fps))
    }

    /// Whether an MP4 is being written.
    pub fn is_capturing(&self) -> bool {
        self.workers
            .first()
            .is_some_and(|w| w.feed.capture().is_some())
    }

    /// How many frames each stream has sent and skipped so far.
    pub fn counts(&self) -> Vec<(u64, u64)> {
        self.workers.iter().map(|w| w.feed.counts()).collect()
    }
}

impl Drop for Video {
    fn drop(&mut self) {
        if self.is_capturing()
            && let Err(e) = self.stop_capture()
        {
            tracing::warn!("video capture: {e}");
        }
        for worker in &mut self.workers {
            worker.stop();
        }
    }
}
