//! The camera: component 100 (MAV_COMP_ID_CAMERA), the MAVLink camera protocol as
//! QGroundControl and MAVSDK use it. Its own HEARTBEAT on every link (MAV_TYPE_CAMERA,
//! MAV_AUTOPILOT_INVALID); its commands answered through its own ledger, ACK first
//! (`commands`); its messages (`messages`); photos scheduled in simulated time (`capture`).
//!
//! Sans-IO: it renders and writes nothing. A photo is a `CameraRequest::Photo` carrying the
//! camera's view as it is now; the I/O edge (`link::photos`) renders and writes it and tells
//! `photo_done`, which sends CAMERA_IMAGE_CAPTURED. Video capture is asked of a sink the edge
//! was given (`CameraSetup::video_capture`); without one it is UNSUPPORTED.
//!
//! Only commands addressed to component 100 itself come here: a broadcast (component 0) is the
//! autopilot's, so a script never gets two COMMAND_ACKs for one command.

use std::collections::VecDeque;

use crate::camera::{CameraConfig, Site, Snapshot};
use crate::mavlink::dialect::{
    CAMERA_CAPTURE_STATUS_DATA, CAMERA_IMAGE_CAPTURED_DATA, CAMERA_INFORMATION_DATA,
    CAMERA_SETTINGS_DATA, CameraCapFlags, CameraMode, MavBool, MavMessage,
    STORAGE_INFORMATION_DATA, VIDEO_STREAM_INFORMATION_DATA, VIDEO_STREAM_STATUS_DATA,
};
use crate::mavlink::outbox::{Outbox, Peer};
use crate::mavlink::services::command::{Command, CommandLedger};
use crate::sim::SimVehicle;
use crate::sim::camera_view::snapshot;
use crate::time::SimTime;
use crate::vehicle::Severity;
use mavlink::MessageData;

mod capture;
mod commands;
mod messages;
#[cfg(test)]
mod tests;

/// MAV_COMP_ID_CAMERA.
pub const CAMERA_COMPONENT: u8 = 100;
/// The camera's HEARTBEAT period, µs of simulated time (stretched like telemetry at high
/// speedups, see `StreamService::scale`).
const HEARTBEAT_US: u64 = 1_000_000;
/// Below this much free space no photo is started, bytes.
pub const MIN_FREE_BYTES: u64 = 64 * 1024 * 1024;

/// The camera protocol's messages: what the autopilot (component 1) answers UNSUPPORTED when
/// asked for them, as it is no camera.
pub const CAMERA_MESSAGES: [u32; 7] = [
    CAMERA_INFORMATION_DATA::ID,
    CAMERA_SETTINGS_DATA::ID,
    STORAGE_INFORMATION_DATA::ID,
    CAMERA_CAPTURE_STATUS_DATA::ID,
    CAMERA_IMAGE_CAPTURED_DATA::ID,
    VIDEO_STREAM_INFORMATION_DATA::ID,
    VIDEO_STREAM_STATUS_DATA::ID,
];

/// One video stream the camera offers (VIDEO_STREAM_INFORMATION), as plain data.
#[derive(Clone, Debug, PartialEq)]
pub struct VideoStream {
    /// 1, 2, … (0 means "all" on the wire).
    pub id: u8,
    /// "Aiming", "Thermal".
    pub name: String,
    /// As QGroundControl reads it for RTP/UDP: a port ("5600") or "udp://0.0.0.0:5600".
    pub uri: String,
    pub width: u16,
    pub height: u16,
    pub fps: f32,
    pub bitrate_bps: u32,
    pub hfov_deg: u16,
    /// QGroundControl shows a thermal stream in its thermal view.
    pub thermal: bool,
    /// Frames are being sent.
    pub running: bool,
}

/// What the camera is given at start.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CameraSetup {
    pub streams: Vec<VideoStream>,
    /// A video capture sink exists at the edge (VIDEO_START_CAPTURE can be served).
    pub video_capture: bool,
}

/// The photos folder's filesystem, as the edge measured it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Storage {
    pub total_bytes: u64,
    pub available_bytes: u64,
}

/// A photo to render and write: the camera's view at the moment it was taken.
#[derive(Clone, Debug)]
pub struct PhotoRequest {
    /// CAMERA_IMAGE_CAPTURED's image_index (0, 1, … in this run).
    pub index: u32,
    pub snapshot: Snapshot,
    pub site: Site,
    pub camera: CameraConfig,
}

/// What the camera asks of the I/O edge.
#[derive(Clone, Debug)]
pub enum CameraRequest {
    Photo(Box<PhotoRequest>),
    StartVideo { stream_id: u8 },
    StopVideo,
}

/// What the edge did with a photo: the file's URL (file://…), or why it has none.
pub type PhotoResult = Result<String, String>;

/// Requests waiting for the edge, at most (it takes them every turn).
const MAX_REQUESTS: usize = 16;
/// CAMERA_IMAGE_CAPTURED messages kept to be asked for again.
const KEPT_CAPTURES: usize = 32;

#[derive(Debug)]
pub struct CameraService {
    setup: CameraSetup,
    ledger: CommandLedger,
    next_heartbeat: SimTime,
    /// The vehicle's time at the last `poll` (it goes back when the vehicle reboots).
    last_poll: SimTime,
    mode: CameraMode,
    capture: capture::Capture,
    storage: Option<Storage>,
    /// Since when video is being recorded.
    recording_since: Option<SimTime>,
    requests: Vec<CameraRequest>,
    /// The last photos' CAMERA_IMAGE_CAPTURED, for a client that missed one (REQUEST_MESSAGE
    /// 263 with its index, as MAVSDK asks).
    captured: VecDeque<CAMERA_IMAGE_CAPTURED_DATA>,
    unix_epoch_us: u64,
}

impl CameraService {
    /// `unix_epoch_us`: the wall clock's Unix time at simulated zero (CAMERA_IMAGE_CAPTURED's
    /// time_utc).
    pub fn new(setup: CameraSetup, unix_epoch_us: u64) -> Self {
        Self {
            setup,
            ledger: CommandLedger::default(),
            next_heartbeat: SimTime::ZERO,
            last_poll: SimTime::ZERO,
            mode: CameraMode::CAMERA_MODE_IMAGE,
            capture: capture::Capture::default(),
            storage: None,
            recording_since: None,
            requests: Vec::new(),
            captured: VecDeque::new(),
            unix_epoch_us,
        }
    }

    /// COMMAND_LONG or COMMAND_INT to the camera: executed once, ACKed first (from `out`'s
    /// component, the camera's).
    pub fn command(&mut self, peer: Peer, cmd: Command, v: &SimVehicle, out: &mut Outbox) {
        let mut ledger = std::mem::take(&mut self.ledger);
        ledger.answer(peer, &cmd, v.time(), out, |out| {
            commands::execute(self, &cmd, peer, v, out)
        });
        self.ledger = ledger;
    }

    /// The HEARTBEAT when due (every `scale` s) and the interval's photos, to every link.
    pub fn poll(&mut self, v: &SimVehicle, scale: u64, out: &mut Outbox) {
        let now = v.time();
        if now < self.last_poll {
            // A reboot: the new vehicle's clock starts again at zero.
            self.next_heartbeat = now;
            self.capture.stop();
            self.recording_since = None;
        }
        self.last_poll = now;
        if now >= self.next_heartbeat {
            out.broadcast(messages::heartbeat());
            self.next_heartbeat = now.after_micros(HEARTBEAT_US * scale.max(1));
        }
        if self.capture.due(now) {
            if let Err(why) = self.storage_ok() {
                self.capture.stop();
                out.text(Severity::Warning, format!("Photo interval stopped: {why}"));
            } else {
                self.take_photo(v);
            }
        }
    }

    /// The edge's report of photo `index`: CAMERA_IMAGE_CAPTURED to every link, and the reason
    /// when it failed.
    pub fn photo_done(&mut self, index: u32, result: PhotoResult, out: &mut Outbox) {
        let url = match &result {
            Ok(url) => messages::file_url(url),
            Err(_) => None,
        };
        let Some(mut captured) = self.capture.finish(index) else {
            return;
        };
        match (result, url) {
            (Ok(_), Some(url)) => {
                captured.capture_result = MavBool::MAV_BOOL_TRUE;
                captured.file_url = url;
            }
            (Ok(url), None) => out.text(
                Severity::Warning,
                format!("Photo {index}: its path is too long for MAVLink: {url}"),
            ),
            (Err(why), _) => out.text(Severity::Warning, format!("Photo {index}: {why}")),
        }
        if self.captured.len() >= KEPT_CAPTURES {
            self.captured.pop_front();
        }
        self.captured.push_back(captured.clone());
        out.broadcast(MavMessage::CAMERA_IMAGE_CAPTURED(captured));
    }

    /// The photos folder's filesystem as measured now (None: there is none, or it cannot be
    /// read).
    pub fn set_storage(&mut self, storage: Option<Storage>) {
        self.storage = storage;
    }

    /// The sink could not start (or stop) recording: the camera is not recording.
    pub fn video_capture_failed(&mut self, why: &str, out: &mut Outbox) {
        self.recording_since = None;
        out.text(Severity::Warning, format!("Video capture: {why}"));
    }

    /// What the edge is to do, oldest first.
    pub fn take_requests(&mut self) -> Vec<CameraRequest> {
        std::mem::take(&mut self.requests)
    }

    fn flags(&self) -> CameraCapFlags {
        let mut flags = CameraCapFlags::CAMERA_CAP_FLAGS_CAPTURE_IMAGE;
        if !self.setup.streams.is_empty() {
            flags |= CameraCapFlags::CAMERA_CAP_FLAGS_HAS_VIDEO_STREAM;
        }
        if self.setup.video_capture {
            flags |= CameraCapFlags::CAMERA_CAP_FLAGS_CAPTURE_VIDEO
                | CameraCapFlags::CAMERA_CAP_FLAGS_HAS_MODES
                | CameraCapFlags::CAMERA_CAP_FLAGS_CAN_CAPTURE_IMAGE_IN_VIDEO_MODE;
        }
        flags
    }

    fn capture_status(&self, v: &SimVehicle) -> MavMessage {
        let recording_ms = self
            .recording_since
            .map(|t| (v.time().micros_since(t) / 1000) as u32);
        messages::capture_status(
            v,
            messages::CaptureStatus {
                image_status: self.capture.image_status(),
                image_interval_s: self.capture.interval_s(),
                image_count: self.capture.reported(),
                recording_ms,
                available_bytes: self.storage.map(|s| s.available_bytes),
            },
        )
    }

    /// Whether a photo can be written now.
    fn storage_ok(&self) -> Result<(), String> {
        match self.storage {
            None => Err("no storage for photos".into()),
            Some(s) if s.available_bytes < MIN_FREE_BYTES => Err(format!(
                "storage full ({} MiB free, {} MiB needed)",
                s.available_bytes >> 20,
                MIN_FREE_BYTES >> 20
            )),
            Some(_) => Ok(()),
        }
    }

    /// A photo of the view now, asked of the edge (skipped when the edge is behind or there
    /// is no scene).
    fn take_photo(&mut self, v: &SimVehicle) -> bool {
        let Some(site) = v.site() else {
            return false;
        };
        if self.requests.len() >= MAX_REQUESTS {
            return false;
        }
        let Some(index) = self
            .capture
            .take(messages::taken_now(v, self.unix_epoch_us))
        else {
            return false;
        };
        self.requests
            .push(CameraRequest::Photo(Box::new(PhotoRequest {
                index,
                snapshot: snapshot(v),
                site,
                camera: v.config().camera,
            })));
        true
    }

    /// A video start or stop for the edge.
    fn request(&mut self, request: CameraRequest) -> bool {
        if self.requests.len() >= MAX_REQUESTS {
            return false;
        }
        self.requests.push(request);
        true
    }
}
