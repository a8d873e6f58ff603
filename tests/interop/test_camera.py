"""The MAVLink camera protocol with real clients: pymavlink and MAVSDK-Python's camera plugin.

The camera is component 100 (MAV_COMP_ID_CAMERA) of system 1: its own HEARTBEAT
(MAV_TYPE_CAMERA, MAV_AUTOPILOT_INVALID), its COMMAND_ACKs before the messages asked for,
photos written as PNG into the state folder's photos/ and announced by CAMERA_IMAGE_CAPTURED.
"""

from __future__ import annotations

import asyncio
import socket
import struct
import time
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

from conftest import free_port, mavlink

CAMERA = mavlink.MAV_COMP_ID_CAMERA  # 100
WIDTH, HEIGHT = 640, 360  # FD_CAM_WIDTH / FD_CAM_HEIGHT defaults


def camera_heartbeat(c, timeout=5.0):
    return c.recv("HEARTBEAT", timeout, cond=lambda m: m.get_srcComponent() == CAMERA,
                  what="HEARTBEAT from the camera (component 100)")


def ask(c, command, *params, component=CAMERA, until=None, timeout=5.0):
    """COMMAND_LONG to (1, component); every message from that component up to and including
    the first of type `until` (or the ACK when `until` is None), in order."""
    c.mav.command_long_send(1, component, command, 0, *(list(params) + [0.0] * (7 - len(params))))
    want = until or "COMMAND_ACK"
    got = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        c.gcs_heartbeat()
        m = c.conn.recv_match(blocking=True, timeout=0.2)
        if m is None or m.get_srcComponent() != component:
            continue
        if m.get_type() in ("HEARTBEAT", "BAD_DATA"):
            continue
        if m.get_type() == "COMMAND_ACK" and m.command != command:
            continue
        got.append(m)
        if m.get_type() == want:
            return got
    pytest.fail(f"command {command} to component {component}: no {want} within {timeout} s; "
                f"got {[m.get_type() for m in got]}", pytrace=False)


def acked_then(c, command, *params, until, result=mavlink.MAV_RESULT_ACCEPTED):
    """The message `until` a command brings, after its ACK (which must come first)."""
    got = ask(c, command, *params, until=until)
    assert got[0].get_type() == "COMMAND_ACK", [m.get_type() for m in got]
    assert got[0].result == result, got[0]
    return got[-1]


def refused(c, command, *params, result, reason):
    """A refusal: the ACK with `result`, then a STATUSTEXT containing `reason`."""
    got = ask(c, command, *params)
    ack = got[-1]
    assert ack.result == result, ack
    text = c.recv("STATUSTEXT", 3, cond=lambda m: reason in m.text,
                  what=f"STATUSTEXT with {reason!r}")
    assert text.get_srcComponent() == CAMERA
    return text


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def photo_path(captured) -> Path:
    url = urlparse(captured.file_url)
    assert url.scheme == "file", captured.file_url
    return Path(unquote(url.path))


def test_the_camera_is_component_100_with_its_own_heartbeat(sitl):
    c = sitl.tcp()
    c.wait_heartbeat()
    hb = camera_heartbeat(c)
    assert hb.get_srcSystem() == 1
    assert hb.type == mavlink.MAV_TYPE_CAMERA
    assert hb.autopilot == mavlink.MAV_AUTOPILOT_INVALID
    # about once a second
    start = time.monotonic()
    for _ in range(3):
        camera_heartbeat(c, timeout=3)
    assert 1.5 < time.monotonic() - start < 4.5
    # pymavlink still takes component 1 for the vehicle (the camera's heartbeat is no
    # autopilot's): the mode is ArduCopter's
    assert c.conn.flightmode == "STABILIZE"


def with_video(sitl_factory, *extra):
    """A vehicle streaming its live video to a free UDP port (nobody need listen)."""
    port = free_port(socket.SOCK_DGRAM)
    return sitl_factory(extra_args=("--video", f"udp:127.0.0.1:{port}") + extra), port


def test_camera_information_and_streams_by_request_message_ack_first(sitl_factory):
    sitl, port = with_video(sitl_factory)
    c = sitl.tcp()
    c.wait_heartbeat()
    info = acked_then(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 259, until="CAMERA_INFORMATION")
    assert info.flags & mavlink.CAMERA_CAP_FLAGS_CAPTURE_IMAGE
    assert info.flags & mavlink.CAMERA_CAP_FLAGS_HAS_VIDEO_STREAM
    assert info.flags & mavlink.CAMERA_CAP_FLAGS_CAPTURE_VIDEO, "the live video records"
    assert (info.resolution_h, info.resolution_v) == (WIDTH, HEIGHT)
    assert bytes(info.vendor_name).rstrip(b"\0") == b"Firedrone"
    assert info.cam_definition_uri == ""
    # The older command, as QGroundControl's odd attempts send it
    acked_then(c, mavlink.MAV_CMD_REQUEST_CAMERA_INFORMATION, 1, until="CAMERA_INFORMATION")
    stream = acked_then(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 269, 0,
                        until="VIDEO_STREAM_INFORMATION")
    assert (stream.stream_id, stream.count) == (1, 1)
    assert stream.type == mavlink.VIDEO_STREAM_TYPE_RTPUDP
    assert stream.encoding == mavlink.VIDEO_STREAM_ENCODING_H264
    assert stream.uri == f"udp://0.0.0.0:{port}"
    assert stream.flags & mavlink.VIDEO_STREAM_STATUS_FLAGS_RUNNING
    assert stream.name == "Aiming"
    assert (stream.resolution_h, stream.resolution_v, stream.hfov) == (WIDTH, HEIGHT, 70)
    for msg_id, name in [(260, "CAMERA_SETTINGS"), (262, "CAMERA_CAPTURE_STATUS"),
                         (261, "STORAGE_INFORMATION"), (270, "VIDEO_STREAM_STATUS")]:
        acked_then(c, mavlink.MAV_CMD_REQUEST_MESSAGE, msg_id, until=name)
    storage = acked_then(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 261, until="STORAGE_INFORMATION")
    assert storage.status == mavlink.STORAGE_STATUS_READY
    assert 0 < storage.available_capacity <= storage.total_capacity
    # The autopilot, probed as QGroundControl probes it: UNSUPPORTED, not silence
    for command, p1 in [(mavlink.MAV_CMD_REQUEST_MESSAGE, 259),
                        (mavlink.MAV_CMD_REQUEST_CAMERA_INFORMATION, 1)]:
        ack = ask(c, command, p1, component=1)[-1]
        assert ack.result == mavlink.MAV_RESULT_UNSUPPORTED, ack


def test_a_photo_is_a_png_of_the_cameras_size_in_the_state_folder(sitl):
    c = sitl.tcp()
    c.wait_heartbeat()
    captured = acked_then(c, mavlink.MAV_CMD_IMAGE_START_CAPTURE, 0, 0, 1,
                          until="CAMERA_IMAGE_CAPTURED")
    assert captured.capture_result == 1, captured
    assert captured.image_index == 0
    path = photo_path(captured)
    assert path.parent == (sitl.state_dir / "photos").resolve()
    assert png_size(path) == (WIDTH, HEIGHT)
    # where the vehicle sits (ArduPilot SITL's home)
    assert abs(captured.lat * 1e-7 - -35.363261) < 1e-4, captured
    assert abs(captured.lon * 1e-7 - 149.16523) < 1e-4, captured
    assert abs(sum(q * q for q in captured.q) - 1) < 1e-4
    assert abs(captured.time_utc / 1e6 - time.time()) < 30
    status = acked_then(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 262, until="CAMERA_CAPTURE_STATUS")
    assert (status.image_status, status.image_count) == (0, 1)


def test_while_recording_photos_go_into_the_session_folder(sitl_factory, tmp_path):
    session = tmp_path / "session"
    sitl = sitl_factory(extra_args=("--record", str(session)))
    c = sitl.tcp()
    c.wait_heartbeat()
    captured = acked_then(c, mavlink.MAV_CMD_IMAGE_START_CAPTURE, 0, 0, 1,
                          until="CAMERA_IMAGE_CAPTURED")
    path = photo_path(captured)
    assert path.parent == (session / "photos").resolve(), path
    assert png_size(path) == (WIDTH, HEIGHT)
    assert not (sitl.state_dir / "photos").exists()


@pytest.mark.sitl_speedup(4)
def test_an_interval_takes_its_photos_in_simulated_time(sitl):
    c = sitl.tcp()
    c.wait_heartbeat()
    got = ask(c, mavlink.MAV_CMD_IMAGE_START_CAPTURE, 0, 0.5, 3, until="CAMERA_IMAGE_CAPTURED")
    assert got[0].get_type() == "COMMAND_ACK" and got[0].result == 0
    shots = [got[-1]]
    for _ in range(2):
        shots.append(c.recv("CAMERA_IMAGE_CAPTURED", 5))
    assert [s.image_index for s in shots] == [0, 1, 2]
    gaps = [b.time_boot_ms - a.time_boot_ms for a, b in zip(shots, shots[1:])]
    assert all(480 <= g <= 520 for g in gaps), gaps
    assert all(png_size(photo_path(s)) == (WIDTH, HEIGHT) for s in shots)
    # the count is done: nothing more comes
    assert c.recv("CAMERA_IMAGE_CAPTURED", 1.5, fail=False) is None


def test_bad_camera_requests_are_refused_with_a_reason(sitl_factory):
    sitl, _ = with_video(sitl_factory)
    c = sitl.tcp()
    c.wait_heartbeat()
    denied = mavlink.MAV_RESULT_DENIED
    refused(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 269, 7, result=denied,
            reason="no video stream 7")
    refused(c, mavlink.MAV_CMD_IMAGE_START_CAPTURE, 0, 0.01, 5, result=denied,
            reason="interval 0.01")
    refused(c, mavlink.MAV_CMD_IMAGE_START_CAPTURE, 0, 1e6, 0, result=denied,
            reason="interval 1000000")
    refused(c, mavlink.MAV_CMD_IMAGE_START_CAPTURE, 0, 1, 2.5, result=denied,
            reason="count 2.5")
    refused(c, mavlink.MAV_CMD_VIDEO_START_CAPTURE, 9, result=denied,
            reason="no video stream 9")
    refused(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 9999, result=mavlink.MAV_RESULT_UNSUPPORTED,
            reason="no message 9999")


def test_a_photo_without_storage_is_refused(sitl_factory, tmp_path):
    state = tmp_path / "state-nostorage"
    state.mkdir()
    (state / "photos").write_text("a file where the photos folder should be")
    sitl = sitl_factory(state_dir=state)
    c = sitl.tcp()
    c.wait_heartbeat()
    refused(c, mavlink.MAV_CMD_IMAGE_START_CAPTURE, 0, 0, 1, result=mavlink.MAV_RESULT_FAILED,
            reason="no storage for photos")
    storage = acked_then(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 261, until="STORAGE_INFORMATION")
    assert storage.status == mavlink.STORAGE_STATUS_NOT_SUPPORTED


# --------------------------------------------------------------------------- MAVSDK

def test_without_live_video_no_stream_is_announced_and_recording_is_refused(sitl):
    c = sitl.tcp()  # the fixture's vehicle runs with --video none
    info = acked_then(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 259, until="CAMERA_INFORMATION")
    assert not info.flags & mavlink.CAMERA_CAP_FLAGS_HAS_VIDEO_STREAM
    assert not info.flags & mavlink.CAMERA_CAP_FLAGS_CAPTURE_VIDEO
    refused(c, mavlink.MAV_CMD_VIDEO_START_CAPTURE, 0, 0, result=mavlink.MAV_RESULT_UNSUPPORTED,
            reason="needs --video")


def test_video_capture_by_command_writes_an_mp4_of_the_stream(sitl_factory):
    import json
    import os
    import shutil
    import subprocess
    if shutil.which("ffprobe") is None and not os.environ.get("CI"):
        pytest.skip("ffprobe (Debian's ffmpeg) is not installed")
    sitl, _ = with_video(sitl_factory)
    c = sitl.tcp()
    acked_then(c, mavlink.MAV_CMD_VIDEO_START_CAPTURE, 0, 0, until="COMMAND_ACK")
    # A second start while recording is refused, saying why
    refused(c, mavlink.MAV_CMD_VIDEO_START_CAPTURE, 0, 0,
            result=mavlink.MAV_RESULT_TEMPORARILY_REJECTED, reason="already recording")
    time.sleep(3.0)
    status = acked_then(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 262, until="CAMERA_CAPTURE_STATUS")
    assert status.video_status == 1, status
    acked_then(c, mavlink.MAV_CMD_VIDEO_STOP_CAPTURE, 0, until="COMMAND_ACK")
    video = sitl.state_dir / "photos" / "video-0001.mp4"
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and not video.exists():
        time.sleep(0.1)
    probe = json.loads(subprocess.run(
        ["ffprobe", "-v", "error", "-print_format", "json", "-show_streams", "-show_format",
         str(video)], capture_output=True, text=True, check=True, timeout=30).stdout)
    [stream] = probe["streams"]
    assert stream["codec_name"] == "h264"
    assert (stream["width"], stream["height"]) == (WIDTH, HEIGHT)
    # Recorded for about the 3 s between start and stop (the first key frame within 1 s)
    assert 1.5 < float(probe["format"]["duration"]) < 4.5, probe["format"]


def test_mavsdk_camera_plugin_sees_the_camera_its_stream_and_takes_a_photo(sitl_factory):
    from mavsdk.asyncio.plugins.camera import CameraAsync
    from test_mavsdk import bounded, connect, run, wait_stream

    sitl, port = with_video(sitl_factory)

    async def body():
        mavsdk, system = await connect(sitl.tcp_port)
        try:
            camera = CameraAsync(system)
            cameras = await wait_stream(
                camera.subscribe_camera_list(),
                lambda cl: any(i.component_id == CAMERA for i in cl.cameras),
                15, "camera 100 in the camera list")
            info = next(i for i in cameras.cameras if i.component_id == CAMERA)
            assert info.vendor_name == "Firedrone"
            assert (info.horizontal_resolution_px, info.vertical_resolution_px) == (WIDTH, HEIGHT)
            update = await wait_stream(
                camera.subscribe_video_stream_info(),
                lambda u: u.component_id == CAMERA and u.video_stream_info.settings.uri,
                30, "the camera's video stream information (MAVSDK asks every 20 s)")
            settings = update.video_stream_info.settings
            assert settings.uri == f"udp://0.0.0.0:{port}"
            assert (settings.horizontal_resolution_pix, settings.vertical_resolution_pix) == (
                WIDTH, HEIGHT)
            captures = camera.subscribe_capture_info()
            first = asyncio.ensure_future(captures.__anext__())
            await asyncio.sleep(0.2)
            await bounded(camera.take_photo(CAMERA), 10, "take_photo")
            capture = await bounded(first, 10, "the photo's capture info")
            await bounded(captures.aclose(), 5, "closing the capture info")
            assert capture.is_success, vars(capture)
            path = photo_path(type("C", (), {"file_url": capture.file_url}))
            assert png_size(path) == (WIDTH, HEIGHT)
        finally:
            mavsdk.destroy()

    run(body(), 90)
