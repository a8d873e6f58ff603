"""The live video with QGroundControl's own receiving elements: GStreamer's udpsrc with RTP
H.264 caps, rtph264depay, h264parse and avdec_h264 (what QGroundControl's pipeline
auto-plugs), decoding to raw RGB frames in a folder. ffprobe reads the recorded flight.mp4.

- frames: the camera's resolution, at least 0.9 × its rate at --speedup 1;
- a late start: a decoder joining 3 s after the stream began shows a picture within 1 s (plus
  0.1 s for the way through the pipeline);
- loss: through a relay that drops 5 % of the packets (in bursts, one burst each 3 s), the
  picture decoded from the lossy copy equals the clean copy's again within 1 s (+ 0.1 s) of
  each burst's last loss;
- aiming: a pymavlink operator flies to the launch point and faces the window: the centre of
  the decoded picture shows the fire's colours; facing away it does not;
- flight.mp4 of a recorded session: H.264, the resolution, the session's duration within 5 %.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import random
import re
import shutil
import signal
import socket
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavutil

from conftest import free_port

mavlink = mavutil.mavlink
# Skipped on a developer's machine without them; in CI (.ci/run installs them) a missing tool
# fails the tests instead.
pytestmark = pytest.mark.skipif(
    (shutil.which("gst-launch-1.0") is None or shutil.which("ffprobe") is None)
    and not os.environ.get("CI"),
    reason="needs GStreamer (gstreamer1.0-tools, -plugins-good, -plugins-bad, -libav) and ffmpeg",
)

WIDTH, HEIGHT, FPS = 640, 360, 30
CAPS = "application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,payload=96"
# The paper's site, facing north at home: the target is 3 m to the west at 32 m (paper frame
# y = 3 m, left of the start's heading), so the window is at a bearing of 270°.
HOME_NORTH = "-35.363261,149.165230,584,0"
LAUNCH_NED = (0.0, 0.0, -32.0)
WINDOW_BEARING = 270.0
# A key frame is never more than 1 s after the last; a picture's way from the frame's time to
# a file (render, encode, send, decode, write) is allowed this much more, s.
PIPELINE_S = 0.1


class Receiver:
    """gst-launch-1.0 decoding RTP H.264 from `port` into DIR/NNNNNN.rgb (raw RGB frames)."""

    def __init__(self, port: int, out: Path):
        self.port = port
        self.out = out
        out.mkdir(parents=True, exist_ok=True)
        self.log = out.with_suffix(".log")
        argv = [
            "gst-launch-1.0", "-v", "udpsrc", f"port={port}", f"caps={CAPS}",
            "buffer-size=4194304",
            "!", "rtph264depay", "!", "h264parse", "!", "avdec_h264",
            "!", "videoconvert", "!", "video/x-raw,format=RGB",
            "!", "multifilesink", f"location={out}/%06d.rgb",
        ]
        with open(self.log, "wb") as log:
            self.proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT,
                                         stdin=subprocess.DEVNULL)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()

    def frames(self) -> list[Path]:
        return sorted(self.out.glob("*.rgb"))

    def size(self) -> tuple[int, int] | None:
        """The decoded frames' size, from the decoder's caps that gst-launch -v prints."""
        text = self.log.read_text(errors="replace")
        m = re.search(r"caps = video/x-raw, format=\(string\)I420, width=\(int\)(\d+), "
                      r"height=\(int\)(\d+)", text)
        return (int(m.group(1)), int(m.group(2))) if m else None


def frame_times(paths: list[Path]) -> list[float]:
    """When each frame was written (wall clock, s)."""
    return [p.stat().st_mtime for p in paths]


def picture(path: Path) -> np.ndarray:
    return np.frombuffer(path.read_bytes(), dtype=np.uint8).reshape(HEIGHT, WIDTH, 3)


def fire_share(img: np.ndarray, half: int = 40) -> float:
    """The share of the picture's central (2·half)² pixels in camera::is_fire_colour's range."""
    c = img[HEIGHT // 2 - half:HEIGHT // 2 + half, WIDTH // 2 - half:WIDTH // 2 + half].astype(int)
    r, g, b = c[..., 0], c[..., 1], c[..., 2]
    fire = (r >= 200) & (g >= 80) & (g <= 220) & (b <= 90)
    return float(fire.mean())


class Relay(threading.Thread):
    """UDP from `listen` to `to`; from `start_at` (monotonic wall time) on, dropping the packets
    `drop(packet_index, now)` picks. Records when it dropped."""

    def __init__(self, listen: int, to: int, start_at: float = 0.0, drop=None):
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", listen))
        self.sock.settimeout(0.1)
        self.to = ("127.0.0.1", to)
        self.start_at = start_at
        self.drop = drop or (lambda i, t: False)
        self.running = True
        self.forwarded = 0
        self.dropped: list[float] = []  # time.time() of each drop
        self.first_forward: float | None = None  # time.time()

    def run(self):
        out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        i = 0
        while self.running:
            try:
                data = self.sock.recv(65536)
            except socket.timeout:
                continue
            if time.monotonic() < self.start_at:
                continue
            i += 1
            if self.drop(i, time.monotonic()):
                self.dropped.append(time.time())
                continue
            if self.first_forward is None:
                self.first_forward = time.time()
            out.sendto(data, self.to)
            self.forwarded += 1

    def stop(self):
        self.running = False
        self.join(timeout=2)


def video_args(*ports: int) -> list[str]:
    args = []
    for p in ports:
        args += ["--video", f"udp:127.0.0.1:{p}"]
    return args


def test_frames_have_the_cameras_size_and_rate_at_speedup_1(sitl_factory, tmp_path):
    port = free_port(socket.SOCK_DGRAM)
    rx = Receiver(port, tmp_path / "frames")
    try:
        time.sleep(1.0)  # the receiver's pipeline is up before the stream starts
        sitl_factory(speedup=1, extra_args=video_args(port))
        time.sleep(7.0)
    finally:
        rx.stop()
    frames = rx.frames()
    assert len(frames) > 60, f"{len(frames)} frames\n{rx.log.read_text()[-2000:]}"
    assert rx.size() == (WIDTH, HEIGHT)
    assert all(p.stat().st_size == WIDTH * HEIGHT * 3 for p in frames)
    # The rate over the last 5 s of frames (after start-up).
    times = frame_times(frames)
    window = [t for t in times if t >= times[-1] - 5.0]
    rate = (len(window) - 1) / (window[-1] - window[0])
    assert rate >= 0.9 * FPS, f"{rate:.1f} frames/s"


def test_a_decoder_joining_3_s_late_shows_a_picture_within_1_s(sitl_factory, tmp_path):
    vehicle_port = free_port(socket.SOCK_DGRAM)
    decoder_port = free_port(socket.SOCK_DGRAM)
    rx = Receiver(decoder_port, tmp_path / "late")
    # The relay passes nothing for the stream's first 3 s: to the decoder it starts mid-stream.
    relay = Relay(vehicle_port, decoder_port)
    try:
        sitl_factory(speedup=1, extra_args=video_args(vehicle_port))
        relay.start_at = time.monotonic() + 3.0
        relay.start()
        time.sleep(3.0 + 2.5)
    finally:
        relay.stop()
        rx.stop()
    frames = rx.frames()
    assert relay.first_forward is not None, "no packet reached the relay"
    assert frames, rx.log.read_text()[-2000:]
    first = min(frame_times(frames))
    delay = first - relay.first_forward
    assert 0.0 <= delay <= 1.0 + PIPELINE_S, f"first picture {delay:.3f} s after joining"


def test_the_picture_recovers_within_1_s_of_each_loss(sitl_factory, tmp_path):
    clean_port, lossy_in, lossy_out = (free_port(socket.SOCK_DGRAM) for _ in range(3))
    clean = Receiver(clean_port, tmp_path / "clean")
    lossy = Receiver(lossy_out, tmp_path / "lossy")
    rng = random.Random(18)
    t0 = time.monotonic() + 2.0
    cycle_s, lossy_s, cycles = 3.0, 1.0, 4

    def drop(_i, now):
        # 15 % of the packets in the first second of each 3 s cycle: 5 % overall.
        phase = (now - t0) % cycle_s
        return t0 <= now < t0 + cycles * cycle_s and phase < lossy_s and rng.random() < 0.15

    relay = Relay(lossy_in, lossy_out, drop=drop)
    relay.start()
    try:
        time.sleep(1.0)
        sitl_factory(speedup=1, extra_args=video_args(clean_port, lossy_in))
        # Every burst has its 2 s without loss before the end.
        time.sleep(max(0.0, t0 + cycles * cycle_s + 0.2 - time.monotonic()))
    finally:
        relay.stop()
        clean.stop()
        lossy.stop()
    total = relay.forwarded + len(relay.dropped)
    share = len(relay.dropped) / max(total, 1)
    assert 0.03 < share < 0.07, f"dropped {share:.1%} of {total} packets"
    digest = lambda p: hashlib.sha1(p.read_bytes()).digest()  # noqa: E731
    clean_pictures = {digest(p) for p in clean.frames()}
    lossy_frames = lossy.frames()
    assert len(clean.frames()) > 100 and len(lossy_frames) > 100
    # Each burst's last drop, then: every picture decoded 1 s after it (until the next burst)
    # is one the clean decoder also showed.
    bursts = []
    for t in relay.dropped:
        if bursts and t - bursts[-1][1] < lossy_s:
            bursts[-1][1] = t
        else:
            bursts.append([t, t])
    assert len(bursts) == cycles, bursts
    # The clean receiver is stopped first: a picture the lossy one decoded after the clean
    # one's last cannot be compared.
    clean_last = max(frame_times(clean.frames()))
    corrupt = 0
    for (start, end), nxt in zip(bursts, [b[0] for b in bursts[1:]] + [clean_last]):
        after = [(t, p) for p, t in zip(lossy_frames, frame_times(lossy_frames)) if end < t <= nxt]
        late = [(t, p) for t, p in after if t > end + 1.0 + PIPELINE_S]
        assert late, f"no picture between 1 s after the burst ending {end:.2f} and the next"
        for t, p in late:
            assert digest(p) in clean_pictures, f"picture {p.name} still damaged {t - end:.2f} s after the loss"
        during = [p for p, t in zip(lossy_frames, frame_times(lossy_frames)) if start <= t <= end + 0.2]
        corrupt += sum(digest(p) not in clean_pictures for p in during)
    # The losses did damage the picture (the test can tell a damaged one).
    assert corrupt > 0


def wrap180(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def fly_and_face(c, bearing_deg: float, timeout_s: float = 120.0):
    """Position and heading targets at the launch point until the vehicle is there, facing
    `bearing_deg`, and steady."""
    mask = 0x09F8  # position + yaw
    deadline = time.monotonic() + timeout_s
    last_sent = 0.0
    steady_since = None
    while time.monotonic() < deadline:
        now = time.monotonic()
        if now - last_sent > 0.5:
            c.conn.mav.set_position_target_local_ned_send(
                0, c.conn.target_system, c.conn.target_component, mavlink.MAV_FRAME_LOCAL_NED,
                mask, *LAUNCH_NED, 0, 0, 0, 0, 0, 0, math.radians(bearing_deg), 0)
            last_sent = now
        pos = c.recv("LOCAL_POSITION_NED", 2)
        att = c.recv("ATTITUDE", 2)
        dist = math.dist((pos.x, pos.y, pos.z), LAUNCH_NED)
        heading = math.degrees(att.yaw) % 360
        ok = dist < 0.3 and abs(wrap180(heading - bearing_deg)) < 2.0 and abs(att.yawspeed) < 0.02
        if ok:
            steady_since = steady_since or now
            if now - steady_since > 1.0:
                return
        else:
            steady_since = None
    pytest.fail(f"not at the launch point facing {bearing_deg}: {dist:.2f} m, heading {heading:.1f}")


def centre_fire(port: int, out: Path, seconds: float = 2.0) -> list[float]:
    rx = Receiver(port, out)
    try:
        time.sleep(seconds)
    finally:
        rx.stop()
    frames = rx.frames()
    assert frames, rx.log.read_text()[-2000:]
    return [fire_share(picture(p)) for p in frames[-10:]]


def test_aiming_the_centre_shows_the_fire_when_facing_the_window(sitl_factory, tmp_path):
    port = free_port(socket.SOCK_DGRAM)
    sitl = sitl_factory(speedup=5, extra_args=video_args(port) + ["--home", HOME_NORTH])
    c = sitl.tcp()
    c.wait_heartbeat()
    c.request_streams(20)
    c.conn.set_mode("GUIDED")
    c.conn.arducopter_arm()
    c.conn.motors_armed_wait()
    c.command_long(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, -LAUNCH_NED[2])
    assert c.wait_ack(mavlink.MAV_CMD_NAV_TAKEOFF).result == mavlink.MAV_RESULT_ACCEPTED
    c.recv("GLOBAL_POSITION_INT", 60, cond=lambda m: m.relative_alt >= 31000, what="32 m reached")

    fly_and_face(c, WINDOW_BEARING)
    facing = centre_fire(port, tmp_path / "facing")
    assert min(facing) > 0.3, f"the window's fire fills little of the centre: {facing}"

    fly_and_face(c, (WINDOW_BEARING + 180.0) % 360.0)
    away = centre_fire(port, tmp_path / "away")
    assert max(away) < 0.01, f"fire's colours facing away: {away}"


def ffprobe(path: Path) -> dict:
    out = subprocess.run(
        ["ffprobe", "-v", "error", "-print_format", "json", "-show_streams", "-show_format",
         str(path)],
        capture_output=True, text=True, timeout=30, check=True)
    return json.loads(out.stdout)


def test_a_recorded_session_has_its_video_in_flight_mp4(sitl_factory, tmp_path):
    port = free_port(socket.SOCK_DGRAM)
    record = tmp_path / "session"
    sitl = sitl_factory(speedup=1, extra_args=video_args(port) + ["--record", str(record)])
    time.sleep(8.0)
    sitl.proc.send_signal(signal.SIGINT)
    assert sitl.proc.wait(timeout=20) == 0, sitl.log_text()
    debrief = json.loads((record / "debrief.json").read_text())
    session_s = debrief["session"]["duration_s"]
    assert "flight.mp4" in debrief["session"]["sources"]
    page = (record / "debrief.html").read_text()
    assert '<a href="flight.mp4">flight.mp4</a>' in page
    probe = ffprobe(record / "flight.mp4")
    (video,) = probe["streams"]
    assert video["codec_name"] == "h264"
    assert video["profile"] == "Constrained Baseline"
    assert (video["width"], video["height"]) == (WIDTH, HEIGHT)
    duration = float(probe["format"]["duration"])
    assert session_s > 6.0
    assert abs(duration - session_s) <= 0.05 * session_s, (duration, session_s)
    frames = int(video["nb_frames"])
    assert frames >= 0.9 * FPS * duration, (frames, duration)
