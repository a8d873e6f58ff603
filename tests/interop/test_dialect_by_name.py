"""The launcher from pymavlink by name: tools/pymavlink-dialect generates the firedrone dialect
with pymavlink's own mavgen, mavutil loads it with dialect="firedrone", and the test arms the
launcher and fires with MAV_CMD_DO_ARM_LAUNCHER / MAV_CMD_DO_FIRE_ROCKET and reads
LAUNCHER_STATUS decoded by name (which also checks that the vehicle's CRC extra for message
50100 matches pymavlink's)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import pymavlink.dialects.v20 as v20
from pymavlink import mavutil

from test_launcher import command  # COMMAND_LONG → (ACK result, STATUSTEXTs)

REPO = Path(__file__).resolve().parents[2]
TOOL = REPO / "tools" / "pymavlink-dialect"

pytestmark = pytest.mark.sitl_speedup(4)


@pytest.fixture
def firedrone_dialect(tmp_path):
    """Generates the dialect into tmp_path with the tool and makes it mavutil's dialect;
    restores mavutil's dialect, MAVLINK20 and the package path afterwards (the other tests
    share this process and mavutil's global dialect)."""
    out = tmp_path / "pymavlink-dialect"
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, str(TOOL), "--out", str(out), "--quiet"],
                       capture_output=True, text=True, timeout=60, cwd=str(REPO))
    assert r.returncode == 0, f"tools/pymavlink-dialect failed:\n{r.stdout}\n{r.stderr}"
    assert time.monotonic() - t0 < 30
    assert (out / "firedrone.py").is_file()
    assert 'dialect="firedrone"' in r.stdout, r.stdout
    # Nothing was written into the installed pymavlink.
    assert not (Path(v20.__file__).parent / "firedrone.py").exists()

    saved = (mavutil.mavlink, mavutil.current_dialect, os.environ.get("MAVLINK20"),
             list(v20.__path__))
    os.environ["MAVLINK20"] = "1"
    v20.__path__.append(str(out))
    try:
        yield out
    finally:
        mavutil.mavlink, mavutil.current_dialect, mav20, path = saved
        if mav20 is None:
            os.environ.pop("MAVLINK20", None)
        else:
            os.environ["MAVLINK20"] = mav20
        v20.__path__[:] = path
        sys.modules.pop("pymavlink.dialects.v20.firedrone", None)


def status(c, timeout=5.0, cond=None, what="LAUNCHER_STATUS"):
    return c.recv("LAUNCHER_STATUS", timeout, cond=cond, what=what)


def test_pymavlink_fires_by_name(sitl, firedrone_dialect):
    c = sitl._client(f"tcp:127.0.0.1:{sitl.tcp_port}", "tcp/firedrone", 255,
                     dialect="firedrone")
    mavlink = mavutil.mavlink
    assert Path(mavlink.__file__).parent == firedrone_dialect
    assert mavlink.WIRE_PROTOCOL_VERSION == "2.0"
    assert mavlink.MAV_CMD_DO_FIRE_ROCKET == 50000
    assert mavlink.MAV_CMD_DO_ARM_LAUNCHER == 50001
    assert mavlink.MAVLINK_MSG_ID_LAUNCHER_STATUS == 50100
    assert mavlink.enums["MAV_CMD"][50000].name == "MAV_CMD_DO_FIRE_ROCKET"

    c.wait_heartbeat()
    s0 = status(c, 5, what="LAUNCHER_STATUS (streamed at 1 Hz)")
    assert s0.get_msgId() == 50100
    assert (s0.rounds_loaded, s0.armed, s0.through_window, s0.last_launch_usec) == (1, 0, 0, 0), s0
    assert math.isnan(s0.miss_distance) and math.isnan(s0.impact_x), s0

    # On the ground the launcher refuses to arm.
    result, texts = command(c, mavlink.MAV_CMD_DO_ARM_LAUNCHER, 1)
    assert result == mavlink.MAV_RESULT_DENIED, (result, texts)

    c.conn.set_mode("GUIDED")
    c.conn.arducopter_arm()
    c.recv("HEARTBEAT", 10, cond=lambda m: m.get_srcComponent() == 1
           and m.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED and m.custom_mode == 4,
           what="armed in GUIDED")
    c.command_long(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 5)
    assert c.wait_ack(mavlink.MAV_CMD_NAV_TAKEOFF).result == mavlink.MAV_RESULT_ACCEPTED
    c.recv("LOCAL_POSITION_NED", 40, cond=lambda m: abs(m.vz) < 0.05 and abs(m.z + 5) < 0.1,
           what="settled at 5 m")

    result, texts = command(c, mavlink.MAV_CMD_DO_ARM_LAUNCHER, 1)
    assert result == mavlink.MAV_RESULT_ACCEPTED, (result, texts)
    s1 = status(c, 3, cond=lambda m: m.armed == 1, what="LAUNCHER_STATUS armed == 1")
    assert s1.rounds_loaded == 1 and s1.last_launch_usec == 0, s1

    before = c.recv("SYSTEM_TIME", 3, what="SYSTEM_TIME").time_boot_ms
    result, texts = command(c, mavlink.MAV_CMD_DO_FIRE_ROCKET, 0)
    assert result == mavlink.MAV_RESULT_ACCEPTED, (result, texts)
    s2 = status(c, 3, cond=lambda m: m.rounds_loaded == 0, what="LAUNCHER_STATUS rounds 0")
    assert s2.armed == 0, f"launcher not safe after the last round: {s2}"
    assert s2.last_launch_usec > 0, s2
    # last_launch_usec is simulated time since boot: after the fire command was sent.
    assert before * 1000 - 1e6 <= s2.last_launch_usec <= before * 1000 + 5e6, (before, s2)
    # No --scenario: a plain run is at the paper's site, so the shot is scored; from 5 m
    # above home, facing north, it meets the facade far from the window (38 m here).
    assert s2.through_window == 0 and 10.0 < s2.miss_distance < 100.0, s2

    # Empty magazine: the next fire is refused by name too.
    result, texts = command(c, mavlink.MAV_CMD_DO_FIRE_ROCKET, 0)
    assert result == mavlink.MAV_RESULT_DENIED, (result, texts)
