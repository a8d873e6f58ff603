//! The camera's I/O edge: what the camera service asks (`MavlinkVehicle::take_camera_requests`)
//! carried out after every turn's frames and telemetry — photos to the worker (`photos`),
//! video starts and stops to the capture sink — and what comes back told to the service: each
//! photo written, and the photos folder's free space (measured here, at the edge).

use std::path::{Path, PathBuf};

use crate::mavlink::MavlinkVehicle;
use crate::mavlink::{CameraRequest, Storage};

use super::photos::Photographer;

/// Where MAV_CMD_VIDEO_START_CAPTURE / STOP end up: the video stream's recorder (an MP4
/// writer, `link::video::capture_sink`), made at start when video runs; without one the
/// camera answers VIDEO_START_CAPTURE with UNSUPPORTED.
pub trait VideoCaptureSink: Send {
    /// Start recording stream `stream_id`; why not, if it cannot.
    fn start(&mut self, stream_id: u8) -> Result<(), String>;
    /// Stop recording (the file is finished).
    fn stop(&mut self) -> Result<(), String>;
}

/// The camera's edge: the photo worker and its folder, the video sink.
pub(super) struct CameraEdge {
    photos: Option<Photographer>,
    dir: Option<PathBuf>,
    video: Option<Box<dyn VideoCaptureSink>>,
}

impl CameraEdge {
    /// Photos into `dir` (None: no storage, photos are refused), video into `video`.
    pub fn start(
        dir: Option<PathBuf>,
        video: Option<Box<dyn VideoCaptureSink>>,
    ) -> std::io::Result<Self> {
        let photos = match &dir {
            Some(dir) => Some(Photographer::start(dir.clone())?),
            None => None,
        };
        Ok(Self { photos, dir, video })
    }

    /// The camera's requests since the last call carried out, and the photos finished since
    /// reported to it (with the storage's new free space).
    pub fn serve(&mut self, core: &mut MavlinkVehicle, sysid: u8) {
        for request in core.take_camera_requests() {
            match request {
                CameraRequest::Photo(photo) => self.photo(*photo, core, sysid),
                CameraRequest::StartVideo { stream_id } => {
                    let started = self.video.as_mut().map(|v| v.start(stream_id));
                    if let Some(Err(why)) = started {
                        core.video_capture_failed(&why, sysid);
                    }
                }
                CameraRequest::StopVideo => {
                    if let Some(Err(why)) = self.video.as_mut().map(|v| v.stop()) {
                        core.video_capture_failed(&why, sysid);
                    }
                }
            }
        }
        let finished = self.photos.as_ref().map(Photographer::finished);
        let finished = finished.unwrap_or_default();
        if !finished.is_empty() {
            self.measure_storage(core);
        }
        for (index, result) in finished {
            core.photo_done(index, result, sysid);
        }
    }

    /// The photos folder's filesystem, measured now and told to the camera.
    pub fn measure_storage(&self, core: &mut MavlinkVehicle) {
        core.set_camera_storage(self.dir.as_deref().and_then(storage_of));
    }

    fn photo(&mut self, photo: crate::mavlink::PhotoRequest, core: &mut MavlinkVehicle, sysid: u8) {
        let Some(photos) = self.photos.as_ref() else {
            core.photo_done(photo.index, Err("no photos folder".into()), sysid);
            return;
        };
        if let Err((index, why)) = photos.submit(photo) {
            core.photo_done(index, Err(why), sysid);
        }
    }
}

/// The filesystem `dir` is (or will be) on: its size and the space free to us. None when
/// `dir` cannot hold photos: something else is in its place, or the folder it would be made
/// in is not writable.
pub fn storage_of(dir: &Path) -> Option<Storage> {
    if dir.exists() && !dir.is_dir() {
        return None;
    }
    let existing = dir.ancestors().find(|p| p.is_dir())?;
    filesystem(existing)
}

#[cfg(unix)]
fn filesystem(dir: &Path) -> Option<Storage> {
    rustix::fs::access(dir, rustix::fs::Access::WRITE_OK).ok()?;
    let s = rustix::fs::statvfs(dir).ok()?;
    Some(Storage {
        total_bytes: s.f_blocks.saturating_mul(s.f_frsize),
        available_bytes: s.f_bavail.saturating_mul(s.f_frsize),
    })
}

#[cfg(not(unix))]
fn filesystem(_dir: &Path) -> Option<Storage> {
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn storage_is_the_filesystem_of_the_nearest_folder_that_exists() {
        let dir = tempfile::tempdir().unwrap();
        let s = storage_of(&dir.path().join("photos/not/yet")).unwrap();
        assert!(
            s.total_bytes > 0 && s.available_bytes <= s.total_bytes,
            "{s:?}"
        );
        assert_eq!(
            Some(s.total_bytes),
            storage_of(dir.path()).map(|s| s.total_bytes)
        );
    }
}
