//! The video streams the camera component announces (VIDEO_STREAM_INFORMATION), from the
//! camera parameters: one stream, to QGroundControl's default UDP port 5600.
//!
//! A stand-in: the `--video` plan (the video stream's own options) is to decide the streams
//! and whether they run; until then the stream is announced as not running.

use crate::camera::{CameraConfig, View};
use crate::mavlink::VideoStream;

/// QGroundControl's default video port (it listens on udp://0.0.0.0:5600).
pub const DEFAULT_VIDEO_PORT: u16 = 5600;
/// The stream's bitrate until the video stream's parameter decides it, bit/s.
const DEFAULT_BITRATE_BPS: u32 = 2_000_000;

/// The aiming camera's stream as QGroundControl is to receive it.
pub fn streams(camera: &CameraConfig) -> Vec<VideoStream> {
    let thermal = camera.view == View::Thermal;
    vec![VideoStream {
        id: 1,
        name: if thermal { "Thermal" } else { "Aiming" }.into(),
        uri: format!("udp://0.0.0.0:{DEFAULT_VIDEO_PORT}"),
        width: camera.width_px as u16,
        height: camera.height_px as u16,
        fps: camera.fps as f32,
        bitrate_bps: DEFAULT_BITRATE_BPS,
        hfov_deg: camera.hfov_deg.round() as u16,
        thermal,
        running: false,
    }]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_stream_from_the_camera_parameters() {
        let camera = CameraConfig {
            width_px: 1280,
            height_px: 720,
            fps: 25.0,
            hfov_deg: 69.6,
            ..CameraConfig::default()
        };
        let [s] = &streams(&camera)[..] else { panic!() };
        assert_eq!((s.id, s.name.as_str()), (1, "Aiming"));
        assert_eq!(s.uri, "udp://0.0.0.0:5600");
        assert_eq!(
            (s.width, s.height, s.fps, s.hfov_deg),
            (1280, 720, 25.0, 70)
        );
        assert!(!s.thermal && !s.running);
        let thermal = streams(&CameraConfig {
            view: View::Thermal,
            ..camera
        });
        assert_eq!(
            (thermal[0].name.as_str(), thermal[0].thermal),
            ("Thermal", true)
        );
    }
}
