#!/usr/bin/env python3
"""Measure the MAVLink vehicle's speed with a real client attached (pymavlink).

1. Sustained speedup: the vehicle hovers at --speedup max with one pymavlink client on TCP
   receiving every default stream; simulated time (SYSTEM_TIME.time_boot_ms) over wall time.
2. Acknowledgement latency at --speedup 1: wall time from sending a COMMAND_LONG
   (REQUEST_MESSAGE) to receiving its COMMAND_ACK, as the client sees it (so it includes
   pymavlink's own parsing; the vehicle's part is smaller).

With --record the vehicle records both runs (`run --record DIR`: tlog, flight.csv, journal),
so that the recorder's cost is the difference between a run with and one without it.
With --video the vehicle streams its live video (`--video udp:127.0.0.1:PORT`, nobody
listening; the rendering and encoding are the same) in both runs; without it, `--video none`.

Usage: tools/bench_link.py [--bin target/release/firedrone-sitl] [--seconds 10] [--record] [--video]
Needs pymavlink (tools/requirements-interop.txt).
"""
import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time

from pymavlink import mavutil


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


VIDEO = ["--video", "none"]


def start(binary, speedup, state, record=None):
    port = free_port()
    extra = (["--record", record] if record else []) + VIDEO
    proc = subprocess.Popen(
        [binary, "run", "--listen", f"tcp:127.0.0.1:{port}", "--out", "none",
         "--speedup", speedup, "--state-dir", state, "--wipe"] + extra,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 15
    while True:
        try:
            m = mavutil.mavlink_connection(f"tcp:127.0.0.1:{port}", source_system=255)
            if m.wait_heartbeat(timeout=5):
                return proc, m
        except OSError:
            pass
        if time.time() > deadline:
            proc.kill()
            sys.exit("the vehicle did not start")
        time.sleep(0.2)


def takeoff(m, alt):
    m.set_mode("GUIDED")
    m.arducopter_arm()
    m.motors_armed_wait()
    m.mav.command_long_send(m.target_system, m.target_component,
                            mavutil.mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 0, alt)


def sim_time_s(m, timeout=5):
    msg = m.recv_match(type="SYSTEM_TIME", blocking=True, timeout=timeout)
    return msg.time_boot_ms / 1000.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=os.path.join(os.path.dirname(__file__), "..", "target", "release", "firedrone-sitl"))
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--record", action="store_true", help="record both runs (--record DIR)")
    ap.add_argument("--video", action="store_true", help="stream live video in both runs")
    args = ap.parse_args()
    if args.video:
        VIDEO[:] = ["--video", f"udp:127.0.0.1:{free_port()}"]
    with tempfile.TemporaryDirectory() as state:
        record = (lambda name: os.path.join(state, name)) if args.record else (lambda name: None)
        proc, m = start(args.bin, "max", state, record("max"))
        try:
            takeoff(m, 10)
            sim_time_s(m)
            t0, s0 = time.time(), sim_time_s(m)
            frames = 0
            while time.time() - t0 < args.seconds:
                if m.recv_match(blocking=True, timeout=1) is not None:
                    frames += 1
            s1, t1 = sim_time_s(m), time.time()
            speedup = (s1 - s0) / (t1 - t0)
            what = "recording" if args.record else "not recording"
            print(f"sustained speedup (hover, 1 pymavlink client on TCP, default streams, {what}): {speedup:.0f}x "
                  f"({s1 - s0:.0f} s simulated in {t1 - t0:.1f} s wall; client read {frames / (t1 - t0):.0f} msgs/s)")
        finally:
            proc.kill()
            proc.wait()
        proc, m = start(args.bin, "1", state, record("one"))
        try:
            lat = []
            for _ in range(200):
                t = time.perf_counter()
                m.mav.command_long_send(m.target_system, m.target_component,
                                        mavutil.mavlink.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0)
                ack = m.recv_match(type="COMMAND_ACK", blocking=True, timeout=2)
                if ack is None:
                    sys.exit("no COMMAND_ACK within 2 s")
                lat.append((time.perf_counter() - t) * 1e3)
                time.sleep(0.01)
            lat.sort()
            print(f"COMMAND_LONG -> COMMAND_ACK at speedup 1 (client-side, 200 samples): "
                  f"median {statistics.median(lat):.3f} ms, p95 {lat[int(0.95 * len(lat))]:.3f} ms, max {lat[-1]:.3f} ms")
        finally:
            proc.kill()
            proc.wait()


if __name__ == "__main__":
    main()
