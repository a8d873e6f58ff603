//! The camera's commands, by name: the message requests (REQUEST_MESSAGE and the older
//! REQUEST_CAMERA_* commands), the camera mode, photos and video capture. A refusal carries its
//! MAV_RESULT and a STATUSTEXT that says why; any other command is UNSUPPORTED.

// The REQUEST_CAMERA_* commands are deprecated in the XML but still what QGroundControl sends
// on every other attempt.
#![allow(deprecated)]

use mavlink::MessageData;

use super::{CameraRequest, CameraService, capture, messages};
use crate::mavlink::dialect::*;
use crate::mavlink::outbox::{Outbox, Peer};
use crate::mavlink::services::command::Command;
use crate::mavlink::services::finite;
use crate::sim::SimVehicle;
use crate::vehicle::{Refusal, Severity};

/// A refused command: its result and why.
struct No(MavResult, String);

impl From<Refusal> for No {
    fn from(r: Refusal) -> Self {
        No(MavResult::MAV_RESULT_DENIED, r.0)
    }
}

type Answer = Result<MavResult, No>;
const ACCEPTED: Answer = Ok(MavResult::MAV_RESULT_ACCEPTED);

/// Runs `c`; the refusal's reason goes out after the ACK (`out` is the ACK's "later").
pub(super) fn execute(
    cam: &mut CameraService,
    c: &Command,
    peer: Peer,
    v: &SimVehicle,
    out: &mut Outbox,
) -> MavResult {
    match table(cam, c, peer, v, out) {
        Ok(result) => result,
        Err(No(result, why)) => {
            out.text(Severity::Warning, why);
            result
        }
    }
}

fn table(
    cam: &mut CameraService,
    c: &Command,
    peer: Peer,
    v: &SimVehicle,
    out: &mut Outbox,
) -> Answer {
    use MavCmd as C;
    let Some(name) = c.name() else {
        return Ok(MavResult::MAV_RESULT_UNSUPPORTED);
    };
    let [p1, p2, p3, _] = c.p;
    match name {
        C::MAV_CMD_REQUEST_MESSAGE => {
            let id = finite(p1, "Camera: message id")?;
            if !(0.0..=u32::MAX as f64).contains(&id) || id.fract() != 0.0 {
                return Err(Refusal(format!("Camera: message id {id} is not one")).into());
            }
            send_message(cam, id as u32, p2, peer, v, out)
        }
        C::MAV_CMD_REQUEST_CAMERA_INFORMATION => {
            send_message(cam, CAMERA_INFORMATION_DATA::ID, 0.0, peer, v, out)
        }
        C::MAV_CMD_REQUEST_CAMERA_SETTINGS => {
            send_message(cam, CAMERA_SETTINGS_DATA::ID, 0.0, peer, v, out)
        }
        C::MAV_CMD_REQUEST_STORAGE_INFORMATION => {
            send_message(cam, STORAGE_INFORMATION_DATA::ID, p1, peer, v, out)
        }
        C::MAV_CMD_REQUEST_CAMERA_CAPTURE_STATUS => {
            send_message(cam, CAMERA_CAPTURE_STATUS_DATA::ID, 0.0, peer, v, out)
        }
        C::MAV_CMD_REQUEST_VIDEO_STREAM_INFORMATION => {
            send_message(cam, VIDEO_STREAM_INFORMATION_DATA::ID, p1, peer, v, out)
        }
        C::MAV_CMD_REQUEST_VIDEO_STREAM_STATUS => {
            send_message(cam, VIDEO_STREAM_STATUS_DATA::ID, p1, peer, v, out)
        }
        C::MAV_CMD_SET_CAMERA_MODE => set_mode(cam, p2),
        C::MAV_CMD_IMAGE_START_CAPTURE => {
            let started = start_photos(cam, p2, p3, v);
            if started.is_err() {
                // QGroundControl shows "taking a photo" until a status says idle.
                out.send(peer.link, cam.capture_status(v));
            }
            started
        }
        C::MAV_CMD_IMAGE_STOP_CAPTURE => {
            cam.capture.stop();
            ACCEPTED
        }
        C::MAV_CMD_VIDEO_START_CAPTURE => start_video(cam, p1, v),
        C::MAV_CMD_VIDEO_STOP_CAPTURE => stop_video(cam),
        _ => Ok(MavResult::MAV_RESULT_UNSUPPORTED),
    }
}

/// Message `id` to the asker; `which` the stream or storage id REQUEST_MESSAGE's param2 (or
/// the older command's param1) names, 0 for all.
fn send_message(
    cam: &CameraService,
    id: u32,
    which: f32,
    peer: Peer,
    v: &SimVehicle,
    out: &mut Outbox,
) -> Answer {
    let which = finite(which, "Camera: stream or storage id")?;
    let msgs = match id {
        CAMERA_INFORMATION_DATA::ID => vec![messages::camera_information(v, cam.flags())],
        CAMERA_SETTINGS_DATA::ID => vec![messages::camera_settings(v, cam.mode)],
        CAMERA_CAPTURE_STATUS_DATA::ID => vec![cam.capture_status(v)],
        STORAGE_INFORMATION_DATA::ID => {
            if which != 0.0 && which != 1.0 {
                return Err(Refusal(format!("Camera: no storage {which} (there is 1)")).into());
            }
            vec![messages::storage_information(v, cam.storage)]
        }
        VIDEO_STREAM_INFORMATION_DATA::ID => {
            let count = cam.setup.streams.len() as u8;
            streams(cam, which)?
                .map(|s| messages::video_stream_information(s, count))
                .collect()
        }
        VIDEO_STREAM_STATUS_DATA::ID => streams(cam, which)?
            .map(messages::video_stream_status)
            .collect(),
        CAMERA_IMAGE_CAPTURED_DATA::ID => {
            let photo = cam.captured.iter().find(|c| c.image_index as f64 == which);
            let Some(photo) = photo else {
                return Err(Refusal(format!("Camera: no photo {which} kept")).into());
            };
            vec![MavMessage::CAMERA_IMAGE_CAPTURED(photo.clone())]
        }
        HEARTBEAT_DATA::ID => vec![messages::heartbeat()],
        _ => {
            return Err(No(
                MavResult::MAV_RESULT_UNSUPPORTED,
                format!("Camera: no message {id}"),
            ));
        }
    };
    for msg in msgs {
        out.send(peer.link, msg);
    }
    ACCEPTED
}

/// The streams `which` names: 0 all, else the one with that id.
fn streams(
    cam: &CameraService,
    which: f64,
) -> Result<impl Iterator<Item = &super::VideoStream>, No> {
    let all = &cam.setup.streams;
    if all.is_empty() {
        return Err(Refusal("Camera: no video streams".into()).into());
    }
    let known = all.iter().any(|s| s.id as f64 == which);
    if which != 0.0 && !known {
        let ids: Vec<String> = all.iter().map(|s| s.id.to_string()).collect();
        return Err(Refusal(format!(
            "Camera: no video stream {which} (streams: {})",
            ids.join(", ")
        ))
        .into());
    }
    Ok(all
        .iter()
        .filter(move |s| which == 0.0 || s.id as f64 == which))
}

/// SET_CAMERA_MODE: param2 0 image, 1 video (video only with video capture).
fn set_mode(cam: &mut CameraService, mode: f32) -> Answer {
    cam.mode = match finite(mode, "Camera mode")? {
        0.0 => CameraMode::CAMERA_MODE_IMAGE,
        1.0 if cam.setup.video_capture => CameraMode::CAMERA_MODE_VIDEO,
        m => return Err(Refusal(format!("Camera: no mode {m}")).into()),
    };
    ACCEPTED
}

/// IMAGE_START_CAPTURE: param2 the interval (s), param3 the count (1 single, 0 until stopped).
fn start_photos(cam: &mut CameraService, interval: f32, count: f32, v: &SimVehicle) -> Answer {
    let plan = capture::plan(interval, count)?;
    cam.storage_ok()
        .map_err(|why| No(MavResult::MAV_RESULT_FAILED, format!("Photo: {why}")))?;
    if v.site().is_none() {
        return Err(No(
            MavResult::MAV_RESULT_FAILED,
            "Photo: nothing to photograph (no site loaded)".into(),
        ));
    }
    cam.capture
        .start(plan, v.time())
        .map_err(|r| No(MavResult::MAV_RESULT_TEMPORARILY_REJECTED, r.0))?;
    if !cam.take_photo(v) {
        cam.capture.stop();
        return Err(No(
            MavResult::MAV_RESULT_TEMPORARILY_REJECTED,
            "Photo: still writing the last photos".into(),
        ));
    }
    ACCEPTED
}

/// VIDEO_START_CAPTURE: param1 the stream (0 the first); only with a capture sink.
fn start_video(cam: &mut CameraService, stream: f32, v: &SimVehicle) -> Answer {
    if !cam.setup.video_capture {
        return Err(No(
            MavResult::MAV_RESULT_UNSUPPORTED,
            "Video capture needs --video".into(),
        ));
    }
    if cam.recording_since.is_some() {
        return Err(No(
            MavResult::MAV_RESULT_TEMPORARILY_REJECTED,
            "Video capture: already recording".into(),
        ));
    }
    let which = finite(stream, "Video stream")?;
    let stream_id = match streams(cam, which)?.next() {
        Some(s) => s.id,
        None => return Err(Refusal("Camera: no video streams".into()).into()),
    };
    if !cam.request(CameraRequest::StartVideo { stream_id }) {
        return Err(No(
            MavResult::MAV_RESULT_TEMPORARILY_REJECTED,
            "Video capture: busy".into(),
        ));
    }
    cam.recording_since = Some(v.time());
    ACCEPTED
}

fn stop_video(cam: &mut CameraService) -> Answer {
    if !cam.setup.video_capture {
        return Err(No(
            MavResult::MAV_RESULT_UNSUPPORTED,
            "Video capture needs --video".into(),
        ));
    }
    if cam.recording_since.take().is_some() && !cam.request(CameraRequest::StopVideo) {
        return Err(No(
            MavResult::MAV_RESULT_TEMPORARILY_REJECTED,
            "Video capture: busy".into(),
        ));
    }
    ACCEPTED
}
