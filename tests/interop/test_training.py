"""Recorded training sessions with real clients: a pymavlink operator flies the shipped paper
task (--training paper --record DIR) at --speedup 1 while an instructor's ground station sets a
SIM_* parameter live; the tlog is read back with pymavlink (both directions, non-decreasing
wall-clock stamps), and the debrief lists the shot, the instructor's scheduled wind event and
the live one. A killed simulator leaves a tlog pymavlink reads to the end.

The debrief page of the flown session is copied to $FIREDRONE_DEBRIEF_ARTEFACT_DIR (tools/test
sets it) for the headless Chromium check."""

from __future__ import annotations

import json
import math
import os
import shutil
import struct
import subprocess
import time
from pathlib import Path

from pymavlink import mavutil

from conftest import REPO_ROOT, sitl_binary

mavlink = mavutil.mavlink
FIRE = 50000
ARM_LAUNCHER = 50001
# SET_POSITION_TARGET_LOCAL_NED: position and yaw only.
POSITION_AND_YAW = 0x09F8


def ack(c, cmd, *params):
    c.command_long(cmd, *params)
    return c.wait_ack(cmd, timeout=5).result


def tlog_records(path: Path):
    """(stamp_us, frame bytes) for each record, walking the format itself: 8-byte big-endian
    stamp, then a MAVLink 1 or 2 frame whose length its header gives. Returns the records and
    how many bytes a partial last record left over."""
    data = path.read_bytes()
    out, at = [], 0
    while at + 8 + 2 <= len(data):
        (stamp,) = struct.unpack(">Q", data[at:at + 8])
        magic, n = data[at + 8], data[at + 9]
        if magic == 0xFD:
            length = 12 + n + (13 if data[at + 10] & 1 else 0)
        elif magic == 0xFE:
            length = 8 + n
        else:
            raise AssertionError(f"no frame at byte {at + 8}: 0x{magic:02x}")
        if at + 8 + length > len(data):
            break
        out.append((stamp, data[at + 8:at + 8 + length]))
        at += 8 + length
    return out, len(data) - at


def read_tlog(path: Path):
    """Every message pymavlink reads from the tlog, with its stamp (s) and source system."""
    log = mavutil.mavlink_connection(str(path), dialect="ardupilotmega")
    msgs = []
    while True:
        m = log.recv_match()
        if m is None:
            break
        if m.get_type() == "BAD_DATA":
            continue
        msgs.append((m._timestamp, m.get_srcSystem(), m))
    return msgs


def test_a_pymavlink_operator_flies_the_paper_task_and_gets_a_debrief(sitl_factory, tmp_path):
    session = tmp_path / "session"
    started = time.time()
    s = sitl_factory(speedup=1, extra_args=["--training", "paper", "--record", str(session)])
    c = s.tcp()
    c.wait_heartbeat()
    c.request_streams(10)
    # The pre-arm checks want a 3-D fix and a settled estimate.
    c.recv("GPS_RAW_INT", 20, cond=lambda m: m.fix_type >= 3, what="a 3-D GPS fix")
    c.conn.set_mode("GUIDED")
    deadline = time.monotonic() + 20
    while ack(c, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) != mavlink.MAV_RESULT_ACCEPTED:
        assert time.monotonic() < deadline, "never armable"
        time.sleep(0.5)
    assert ack(c, mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 32) == mavlink.MAV_RESULT_ACCEPTED
    c.recv("GLOBAL_POSITION_INT", 40, cond=lambda m: m.relative_alt > 25_000, what="25 m")
    # To the launch point, facing the window 3 m west.
    c.mav.set_position_target_local_ned_send(
        0, c.ts, c.tc, mavlink.MAV_FRAME_LOCAL_NED, POSITION_AND_YAW,
        0, 0, -32, 0, 0, 0, 0, 0, 0, -math.pi / 2, 0)
    c.recv("LOCAL_POSITION_NED", 60,
           cond=lambda m: math.dist((m.x, m.y, m.z), (0, 0, -32)) < 0.3
           and math.dist((m.vx, m.vy, m.vz), (0, 0, 0)) < 0.2,
           what="steady at the launch point")
    # The instructor's crosswind rises 5 s after arrival; hold through it.
    c.recv("STATUSTEXT", 12, cond=lambda m: False, fail=False)
    assert ack(c, ARM_LAUNCHER, 1) == mavlink.MAV_RESULT_ACCEPTED
    c.recv("STATUSTEXT", 1, cond=lambda m: False, fail=False)
    assert ack(c, FIRE, 0) == mavlink.MAV_RESULT_ACCEPTED
    hit = c.recv("STATUSTEXT", 5, cond=lambda m: "Rocket 1:" in m.text, what="the shot's result")
    assert "through the window" in hit.text, hit.text
    c.conn.set_mode("LAND")
    # The instructor, live, from a second ground station (as MAVProxy's `param set` sends it).
    instructor = s.udpout(source_system=254)
    instructor.wait_heartbeat()
    instructor.mav.param_set_send(instructor.ts, instructor.tc, b"SIM_WIND_TURB", 0.5,
                                  mavlink.MAV_PARAM_TYPE_REAL32)
    instructor.recv("PARAM_VALUE", 5, cond=lambda m: m.param_id == "SIM_WIND_TURB"
                    and abs(m.param_value - 0.5) < 1e-6, what="SIM_WIND_TURB 0.5 echoed")
    # Landed and disarmed: the session is over and the debrief written; the vehicle runs on
    # (the GCS keeps its link) until it is stopped.
    over = c.recv("STATUSTEXT", 90, cond=lambda m: "Training session over" in m.text,
                  what="the end of the session")
    ended = time.time()
    assert over.text.startswith("Training session over: debrief in "), over.text
    assert (session / "debrief.json").exists()
    c.recv("HEARTBEAT", 5, cond=lambda m: m.get_srcSystem() == 1, what="a heartbeat after the end")
    time.sleep(2)
    assert s.proc.poll() is None, "the vehicle exited at the session's end"
    s.proc.terminate()
    assert s.proc.wait(timeout=30) == 0

    d = json.loads((session / "debrief.json").read_text())
    assert d["schema"] == "firedrone-sitl/debrief/1"
    assert d["session"]["end"] == "session_over"
    assert d["session"]["task"]["name"] == "paper"
    assert [x["result"] for x in d["shots"]] == ["through_window"]
    assert d["score"]["points"] == 100, d["score"]
    wind = [e for e in d["events"] if e["kind"] == "instructor"]
    assert len(wind) == 1 and wind[0]["set"]["SIM_WIND_SPD"] == 3, d["events"]
    assert wind[0]["t_s"] < d["shots"][0]["t_s"]
    live = [e for e in d["events"] if e["kind"] == "instructor_live"]
    assert [e["text"] for e in live] == ["SIM_WIND_TURB = 0.5"], d["events"]
    assert live[0]["t_s"] > d["shots"][0]["t_s"]
    modes = [e["text"] for e in d["timeline"] if e["kind"] == "mode"]
    assert modes[:2] == ["STABILIZE", "GUIDED"] and "LAND" in modes, modes

    # The tlog, read back with pymavlink: both directions, stamps never going back, wall clock.
    msgs = read_tlog(session / "flight.tlog")
    stamps = [t for t, _, _ in msgs]
    assert all(a <= b for a, b in zip(stamps, stamps[1:])), "stamps go back"
    assert started - 5 < stamps[0] and stamps[-1] < ended + 5, (started, stamps[0], stamps[-1], ended)
    sources = {src for _, src, _ in msgs}
    assert {1, 255} <= sources, sources
    sent = [m for _, src, m in msgs if src == 255 and m.get_type() == "COMMAND_LONG"]
    assert FIRE in [m.command for m in sent], "the operator's fire command is in the log"
    assert any(m.get_type() == "STATUSTEXT" and "through the window" in m.text
               for _, src, m in msgs if src == 1)
    records, left = tlog_records(session / "flight.tlog")
    assert left == 0 and len(records) >= len(msgs)

    # `firedrone-sitl debrief DIR` rebuilds the same debrief from the files.
    before = (session / "debrief.json").read_text()
    out = subprocess.run([str(sitl_binary()), "debrief", str(session)], capture_output=True,
                         text=True, timeout=60, cwd=REPO_ROOT)
    assert out.returncode == 0, out.stderr
    assert "100 / 100" in out.stdout and "through_window" in out.stdout, out.stdout
    assert (session / "debrief.json").read_text() == before

    artefacts = os.environ.get("FIREDRONE_DEBRIEF_ARTEFACT_DIR")
    if artefacts:
        Path(artefacts).mkdir(parents=True, exist_ok=True)
        for name in ("debrief.html", "debrief.json"):
            shutil.copy(session / name, Path(artefacts) / name)


def test_a_killed_simulator_leaves_a_tlog_pymavlink_reads_to_the_last_frame(sitl_factory, tmp_path):
    session = tmp_path / "session"
    s = sitl_factory(speedup=1, extra_args=["--record", str(session)])
    c = s.tcp()
    c.wait_heartbeat()
    c.request_streams(20)
    for _ in range(5):
        c.read_param("SIM_WIND_SPD")
    c.recv("ATTITUDE", 2, cond=lambda m: False, fail=False)
    s.proc.kill()  # SIGKILL: no clean end, no debrief
    s.proc.wait(timeout=10)
    assert not (session / "debrief.json").exists()

    records, left = tlog_records(session / "flight.tlog")
    assert len(records) > 50, len(records)
    assert left < 280, "at most one partial frame at the end"
    msgs = read_tlog(session / "flight.tlog")
    assert len(msgs) >= len(records) - 1, (len(msgs), len(records))
    assert {1, 255} <= {src for _, src, _ in msgs}
    assert sum(m.get_type() == "PARAM_REQUEST_READ" for _, _, m in msgs) == 5
    # The last whole record is the last message pymavlink reads.
    assert abs(msgs[-1][0] - records[-1][0] / 1e6) < 1e-5 or len(msgs) == len(records) - 1

    # What the killed session left is enough for a debrief.
    out = subprocess.run([str(sitl_binary()), "debrief", str(session)], capture_output=True,
                         text=True, timeout=60, cwd=REPO_ROOT)
    assert out.returncode == 0, out.stderr
    d = json.loads((session / "debrief.json").read_text())
    assert d["session"]["end"] == "incomplete"
    assert d["session"]["duration_s"] > 1.0
