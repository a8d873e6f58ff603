//! The camera's messages, built from its state and the vehicle's (wire units: mm, e7, ms).

use mavlink::MessageData;

use super::{Storage, VideoStream};
use crate::camera::CameraConfig;
use crate::mavlink::dialect::*;
use crate::mavlink::telemetry;
use crate::sim::SimVehicle;

/// The pixel pitch the sensor size is given for, mm (a small CMOS sensor's): the focal length
/// follows from it, the width and the field of view.
const PIXEL_PITCH_MM: f64 = 0.003;
const VENDOR: &str = "Firedrone";
const MODEL: &str = "SITL aiming camera";

fn time_boot_ms(v: &SimVehicle) -> u32 {
    (v.time().as_micros() / 1000) as u32
}

/// `text` in a fixed byte field, cut to fit.
fn bytes<const N: usize>(text: &str) -> [u8; N] {
    let mut out = [0; N];
    let n = text.len().min(N);
    out[..n].copy_from_slice(&text.as_bytes()[..n]);
    out
}

pub fn heartbeat() -> MavMessage {
    // MAV_AUTOPILOT_INVALID: pymavlink, DroneKit and QGroundControl do not take it for the
    // autopilot (and QGC applies no ArduPilot re-encoding to it).
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_CAMERA,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

/// The crate's version as CAMERA_INFORMATION encodes it: major | minor << 8 | patch << 16.
fn firmware_version() -> u32 {
    let part = |s: &str| s.parse::<u32>().unwrap_or(0) & 0xff;
    part(env!("CARGO_PKG_VERSION_MAJOR"))
        | part(env!("CARGO_PKG_VERSION_MINOR")) << 8
        | part(env!("CARGO_PKG_VERSION_PATCH")) << 16
}

/// Sensor width, height and focal length, mm, for `camera`'s size and field of view.
pub fn optics(camera: &CameraConfig) -> (f32, f32, f32) {
    let width = camera.width_px as f64 * PIXEL_PITCH_MM;
    let height = camera.height_px as f64 * PIXEL_PITCH_MM;
    let focal = width / 2.0 / (camera.hfov_deg.to_radians() / 2.0).tan();
    (width as f32, height as f32, focal as f32)
}

pub fn camera_information(v: &SimVehicle, flags: CameraCapFlags) -> MavMessage {
    let camera = v.config().camera;
    let (sensor_h, sensor_v, focal) = optics(&camera);
    MavMessage::CAMERA_INFORMATION(CAMERA_INFORMATION_DATA {
        time_boot_ms: time_boot_ms(v),
        firmware_version: firmware_version(),
        focal_length: focal,
        sensor_size_h: sensor_h,
        sensor_size_v: sensor_v,
        flags,
        resolution_h: camera.width_px as u16,
        resolution_v: camera.height_px as u16,
        cam_definition_version: 0,
        vendor_name: bytes(VENDOR),
        model_name: bytes(MODEL),
        lens_id: 0,
        // Empty: a "basic" camera, no definition file and no PARAM_EXT (QGroundControl).
        cam_definition_uri: "".into(),
        gimbal_device_id: 0,
        camera_device_id: 0,
    })
}

fn stream_flags(s: &VideoStream) -> VideoStreamStatusFlags {
    let mut flags = VideoStreamStatusFlags::empty();
    if s.running {
        flags |= VideoStreamStatusFlags::VIDEO_STREAM_STATUS_FLAGS_RUNNING;
    }
    if s.thermal {
        flags |= VideoStreamStatusFlags::VIDEO_STREAM_STATUS_FLAGS_THERMAL;
    }
    flags
}

pub fn video_stream_information(s: &VideoStream, count: u8) -> MavMessage {
    MavMessage::VIDEO_STREAM_INFORMATION(VIDEO_STREAM_INFORMATION_DATA {
        framerate: s.fps,
        bitrate: s.bitrate_bps,
        flags: stream_flags(s),
        resolution_h: s.width,
        resolution_v: s.height,
        rotation: 0,
        hfov: s.hfov_deg,
        stream_id: s.id,
        count,
        mavtype: VideoStreamType::VIDEO_STREAM_TYPE_RTPUDP,
        name: s.name.as_str().into(),
        uri: s.uri.as_str().into(),
        encoding: VideoStreamEncoding::VIDEO_STREAM_ENCODING_H264,
        camera_device_id: 0,
    })
}

pub fn video_stream_status(s: &VideoStream) -> MavMessage {
    MavMessage::VIDEO_STREAM_STATUS(VIDEO_STREAM_STATUS_DATA {
        framerate: s.fps,
        bitrate: s.bitrate_bps,
        flags: stream_flags(s),
        resolution_h: s.width,
        resolution_v: s.height,
        rotation: 0,
        hfov: s.hfov_deg,
        stream_id: s.id,
        camera_device_id: 0,
    })
}

pub fn camera_settings(v: &SimVehicle, mode: CameraMode) -> MavMessage {
    MavMessage::CAMERA_SETTINGS(CAMERA_SETTINGS_DATA {
        time_boot_ms: time_boot_ms(v),
        mode_id: mode,
        // No zoom or focus: NaN says "not supported".
        zoomLevel: f32::NAN,
        focusLevel: f32::NAN,
        camera_device_id: 0,
    })
}

/// What CAMERA_CAPTURE_STATUS says besides the vehicle's time.
#[derive(Clone, Copy, Debug)]
pub struct CaptureStatus {
    pub image_status: u8,
    pub image_interval_s: f32,
    pub image_count: u32,
    /// Recording for this long, ms (None: not recording).
    pub recording_ms: Option<u32>,
    pub available_bytes: Option<u64>,
}

pub fn capture_status(v: &SimVehicle, s: CaptureStatus) -> MavMessage {
    MavMessage::CAMERA_CAPTURE_STATUS(CAMERA_CAPTURE_STATUS_DATA {
        time_boot_ms: time_boot_ms(v),
        image_interval: s.image_interval_s,
        recording_time_ms: s.recording_ms.unwrap_or(0),
        available_capacity: s.available_bytes.map_or(0.0, mib),
        image_status: s.image_status,
        video_status: s.recording_ms.is_some() as u8,
        image_count: s.image_count as i32,
        camera_device_id: 0,
    })
}

/// Bytes as MiB, the unit of the storage messages.
fn mib(bytes: u64) -> f32 {
    (bytes as f64 / (1024.0 * 1024.0)) as f32
}

/// The one storage (the photos folder's filesystem); without one, NOT_SUPPORTED.
pub fn storage_information(v: &SimVehicle, storage: Option<Storage>) -> MavMessage {
    let (status, total, available) = match storage {
        Some(s) => (
            StorageStatus::STORAGE_STATUS_READY,
            s.total_bytes,
            s.available_bytes,
        ),
        None => (StorageStatus::STORAGE_STATUS_NOT_SUPPORTED, 0, 0),
    };
    MavMessage::STORAGE_INFORMATION(STORAGE_INFORMATION_DATA {
        time_boot_ms: time_boot_ms(v),
        total_capacity: mib(total),
        used_capacity: mib(total.saturating_sub(available)),
        available_capacity: mib(available),
        // Unknown.
        read_speed: 0.0,
        write_speed: 0.0,
        storage_id: 1,
        storage_count: 1,
        status,
        mavtype: StorageType::STORAGE_TYPE_HD,
        name: "photos".into(),
        storage_usage: StorageUsageFlag::STORAGE_USAGE_FLAG_SET
            | StorageUsageFlag::STORAGE_USAGE_FLAG_PHOTO,
    })
}

/// CAMERA_IMAGE_CAPTURED for a photo taken now, its index, result and URL still to fill in:
/// where the vehicle is (its estimate, as GLOBAL_POSITION_INT says it) and how it is turned.
pub fn taken_now(v: &SimVehicle, unix_epoch_us: u64) -> CAMERA_IMAGE_CAPTURED_DATA {
    let mut taken = CAMERA_IMAGE_CAPTURED_DATA {
        time_utc: unix_epoch_us + v.time().as_micros(),
        time_boot_ms: time_boot_ms(v),
        camera_id: 0,
        capture_result: MavBool::MAV_BOOL_FALSE,
        ..Default::default()
    };
    if let Some(MavMessage::GLOBAL_POSITION_INT(p)) =
        telemetry::build(GLOBAL_POSITION_INT_DATA::ID, v, unix_epoch_us)
    {
        (taken.lat, taken.lon) = (p.lat, p.lon);
        (taken.alt, taken.relative_alt) = (p.alt, p.relative_alt);
    }
    if let Some(MavMessage::ATTITUDE_QUATERNION(q)) =
        telemetry::build(ATTITUDE_QUATERNION_DATA::ID, v, unix_epoch_us)
    {
        taken.q = [q.q1, q.q2, q.q3, q.q4];
    }
    taken
}

/// `url` in CAMERA_IMAGE_CAPTURED's file_url (205 bytes): None when it does not fit.
pub fn file_url(url: &str) -> Option<mavlink::types::CharArray<205>> {
    (url.len() <= 205).then(|| url.into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_focal_length_gives_back_the_field_of_view() {
        let camera = CameraConfig::default();
        let (width, height, focal) = optics(&camera);
        assert!((width - 1.92).abs() < 1e-6, "{width}");
        assert!((height - 1.08).abs() < 1e-6, "{height}");
        let hfov = 2.0 * (width as f64 / 2.0 / focal as f64).atan();
        assert!((hfov.to_degrees() - camera.hfov_deg).abs() < 1e-4);
    }
}
