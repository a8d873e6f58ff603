#!/usr/bin/env python3
"""Measure the live video's cost and latency with QGroundControl's receiving elements.

- CPU: the video thread's CPU time (/proc, % of one core) over `--seconds` (no decoder
  running yet, so that it does not compete for the two cores), on the ground at home and hovering 32 m over it facing north (the lower half of the picture open ground,
  the building beside: the costliest view in flight);
- bitrate: what arrived on the stream's port over the same windows;
- end-to-end latency, state to decoded frame: the flight mode is switched back and forth
  (STABILIZE / ALT_HOLD, which the HUD writes in its top-left corner) and each switch timed
  from the command's send to the first decoded frame whose corner changed. GStreamer decodes
  (udpsrc → rtph264depay → h264parse → avdec_h264 → raw RGB frames on a pipe, the elements
  of tests/interop/test_video.py); a frame's time is when its last byte was read here (a
  file's mtime would do no better than the kernel's 4 ms tick).

Run (release build): target/venv-interop/bin/python tools/bench_video.py [--thermal]
"""

from __future__ import annotations

import argparse
import os
import random
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time

import numpy as np
from pymavlink import mavutil

sys.path.insert(0, os.path.dirname(__file__))
import bench_link  # noqa: E402

WIDTH, HEIGHT = 640, 360
CAPS = "application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,payload=96"
# The HUD's flight mode: top-left corner (rows, columns) of the 640×360 picture.
MODE_ROWS, MODE_COLS = slice(4, 24), slice(4, 130)
STABILIZE, ALT_HOLD = 0, 2


class Counter(threading.Thread):
    """Counts the bytes of the datagrams arriving on `listen` and passes them on to `to`."""

    def __init__(self, listen: int, to: int):
        super().__init__(daemon=True)
        self.rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.rx.bind(("127.0.0.1", listen))
        self.rx.settimeout(0.2)
        self.tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.to = ("127.0.0.1", to)
        self.bytes = 0
        self.running = True

    def run(self):
        while self.running:
            try:
                data = self.rx.recv(65536)
            except socket.timeout:
                continue
            self.bytes += len(data)
            self.tx.sendto(data, self.to)


def thread_ticks(pid: int, name: str) -> int:
    total = 0
    for tid in os.listdir(f"/proc/{pid}/task"):
        if open(f"/proc/{pid}/task/{tid}/comm").read().strip() == name:
            fields = open(f"/proc/{pid}/task/{tid}/stat").read().rsplit(")", 1)[1].split()
            total += int(fields[11]) + int(fields[12])
    return total


def cost(pid: int, counter: Counter, seconds: float) -> tuple[float, float, float | None]:
    """The aiming stream's thread's % of a core, its Mbit/s and the thermal stream's thread's
    % (None without one) over `seconds`."""
    names = ("video-aiming", "video-thermal")
    t0, b0, w0 = [thread_ticks(pid, n) for n in names], counter.bytes, time.time()
    time.sleep(seconds)
    t1, b1, w1 = [thread_ticks(pid, n) for n in names], counter.bytes, time.time()
    cpu = [(b - a) / os.sysconf("SC_CLK_TCK") / (w1 - w0) * 100 for a, b in zip(t0, t1)]
    return cpu[0], (b1 - b0) * 8 / (w1 - w0) / 1e6, cpu[1] if t1[1] else None


def say(where: str, pid: int, counter: Counter, seconds: float):
    cpu, mbit, thermal = cost(pid, counter, seconds)
    also = f"; the thermal stream's thread {thermal:.1f} %" if thermal is not None else ""
    print(f"video thread {where}: {cpu:.1f} % of a core, {mbit:.2f} Mbit/s{also}")


def corner(frame: bytes) -> np.ndarray:
    img = np.frombuffer(frame, dtype=np.uint8).reshape(HEIGHT, WIDTH, 3)
    return img[MODE_ROWS, MODE_COLS].astype(int)


class Frames(threading.Thread):
    """Reads the decoder's raw frames from its stdout; keeps each one's arrival time (wall
    clock, s) and its HUD corner."""

    def __init__(self, pipe):
        super().__init__(daemon=True)
        self.pipe = pipe
        self.seen: list[tuple[float, np.ndarray]] = []

    def run(self):
        size = WIDTH * HEIGHT * 3
        while True:
            frame = bytearray()
            while len(frame) < size:
                chunk = self.pipe.read(size - len(frame))
                if not chunk:
                    return
                frame += chunk
            self.seen.append((time.time(), corner(bytes(frame))))


def text_changed(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the HUD's text differs: many pixels changed a lot. A switch between the two
    modes' names changes 260–320 pixels of the corner by more than 64 levels; the encoder's
    refinement of a still picture (and a key frame's new quantisation) changes far fewer."""
    return int((np.abs(a - b).max(axis=2) > 64).sum()) > 150


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=os.path.join(os.path.dirname(__file__), "..", "target",
                                                  "release", "firedrone-sitl"))
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--switches", type=int, default=30)
    ap.add_argument("--thermal", action="store_true",
                    help="run the thermal stream too (to a port nobody reads) and measure it")
    args = ap.parse_args()
    if shutil.which("gst-launch-1.0") is None:
        sys.exit("needs GStreamer: gstreamer1.0-tools, -plugins-good, -plugins-bad, -libav")
    stream_port, decoder_port = bench_link.free_port(), bench_link.free_port()
    bench_link.VIDEO[:] = ["--video", f"udp:127.0.0.1:{stream_port}"]
    if args.thermal:
        bench_link.VIDEO += ["--thermal", f"udp:127.0.0.1:{bench_link.free_port()}"]
    with tempfile.TemporaryDirectory() as state:
        frames = None
        counter = Counter(stream_port, decoder_port)
        counter.start()
        decoder = None
        proc, m = bench_link.start(args.bin, "1", state)
        try:
            time.sleep(2)
            say("on the ground at home", proc.pid, counter, args.seconds)
            bench_link.takeoff(m, 32)
            deadline = time.time() + 60
            while time.time() < deadline:
                msg = m.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=2)
                if msg is not None and msg.relative_alt > 31_500:
                    break
            time.sleep(3)
            say("hovering 32 m over home facing north", proc.pid, counter, args.seconds)
            # Latency: land first so that STABILIZE / ALT_HOLD do not move the picture. The
            # decoder starts only now, so that it does not compete for the cores above (it
            # joins late: a key frame comes within a second).
            m.set_mode("LAND")
            m.motors_disarmed_wait()
            decoder = subprocess.Popen(
                ["gst-launch-1.0", "-q", "udpsrc", f"port={decoder_port}", f"caps={CAPS}",
                 "buffer-size=4194304", "!", "rtph264depay", "!", "h264parse", "!", "avdec_h264",
                 "!", "videoconvert", "!", "video/x-raw,format=RGB", "!", "fdsink", "fd=1"],
                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
            frames = Frames(decoder.stdout)
            frames.start()
            time.sleep(3)
            sent = []
            for i in range(args.switches):
                mode = ALT_HOLD if i % 2 == 0 else STABILIZE
                sent.append(time.time())
                if os.environ.get("BENCH_VIDEO_DEBUG"):
                    print(f"sent {sent[-1]:.3f}")
                m.mav.command_long_send(m.target_system, m.target_component,
                                        mavutil.mavlink.MAV_CMD_DO_SET_MODE, 0,
                                        mavutil.mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                                        mode, 0, 0, 0, 0, 0)
                # A random pause: a fixed one (a whole number of frame periods) would keep
                # every switch at the same phase of the frame clock.
                time.sleep(random.uniform(0.4, 0.5))
            time.sleep(0.5)
        finally:
            proc.kill()
            proc.wait()
            if decoder is not None:
                decoder.send_signal(signal.SIGINT)
                try:
                    decoder.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    decoder.kill()
            counter.running = False
        if frames is None:
            sys.exit("the decoder did not start")
        frames.join(timeout=5)
        changes, last = [], None
        for at, c in frames.seen:
            if last is not None:
                if os.environ.get("BENCH_VIDEO_DEBUG"):
                    print(f"{at:.3f} {int((np.abs(c - last).max(axis=2) > 64).sum())}")
                if text_changed(c, last):
                    changes.append(at)
            last = c
        latency = []
        for t in sent:
            after = [c for c in changes if c > t]
            if after and after[0] - t < 0.4:
                latency.append((after[0] - t) * 1e3)
        if len(latency) < args.switches * 0.8:
            sys.exit(f"only {len(latency)} of {args.switches} mode switches were seen in the "
                     f"{len(frames.seen)} decoded frames")
        latency.sort()
        print(f"end-to-end latency, mode switch sent -> first decoded frame showing it "
              f"({len(latency)} switches, speedup 1, 30 fps): median {statistics.median(latency):.1f} ms, "
              f"p95 {latency[int(0.95 * len(latency))]:.1f} ms, min {latency[0]:.1f} ms, "
              f"max {latency[-1]:.1f} ms")


if __name__ == "__main__":
    main()
