"""Missions flown by the two ground-station stacks a user would reach for, end to end.

* MAVProxy 1.8.75: a QGC WPL 110 file (home, take-off, a triangle of three waypoints, a DO_JUMP
  back over the triangle once, RTL) loaded with `wp load`, read back with `wp list`, flown with
  `arm throttle` in GUIDED and `mode auto`, while pymavlink watches on the UDP port: it downloads
  the mission itself and records MISSION_ITEM_REACHED against GLOBAL_POSITION_INT.
* MAVSDK-Python 4.1.0 mission_raw: upload (verbatim, so a home item at seq 0), download and
  compare field by field, arm, start_mission, follow mission_progress to the end.

Both run at a speedup: at 10x the simulator streams at 10x the rate, so the observer still
sees GLOBAL_POSITION_INT every 0.1 s of simulated time. The waypoints hold 1 s, so the vehicle
is at rest on the waypoint when MISSION_ITEM_REACHED goes out.
"""

from __future__ import annotations

import asyncio
import json
import math
import re
import struct
import time
from pathlib import Path

import pytest
from pymavlink import mavutil

from test_mavproxy import start_mavproxy

mavlink = mavutil.mavlink

SPEEDUP = 10
NAV_COMMANDS = {
    mavlink.MAV_CMD_NAV_WAYPOINT,
    mavlink.MAV_CMD_NAV_TAKEOFF,
    mavlink.MAV_CMD_NAV_LAND,
    mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH,
    mavlink.MAV_CMD_NAV_LOITER_TIME,
    mavlink.MAV_CMD_NAV_LOITER_UNLIM,
}
# MISSION_CURRENT.mission_state
MISSION_STATE_COMPLETE = 5


def wall_s(sitl, simulated_s: float, slack_s: float = 30.0) -> float:
    """A wall-clock budget for `simulated_s` of flight at this simulator's speedup (the suite
    may be run at any FIREDRONE_SITL_SPEEDUP, 1 included)."""
    speedup = 100.0 if sitl.speedup == "max" else float(sitl.speedup)
    return slack_s + simulated_s / speedup


def f32(x: float) -> float:
    """x as the float32 a MAVLink param field carries."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def same_f32(a: float, b: float) -> bool:
    a, b = f32(a), f32(b)
    return (math.isnan(a) and math.isnan(b)) or a == b


def wait_home(obs, timeout: float = 10.0):
    obs.command_long(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_HOME_POSITION)
    return obs.recv("HOME_POSITION", timeout, what="HOME_POSITION")


def pymavlink_download(obs, timeout: float = 10.0) -> list:
    """MISSION_REQUEST_LIST, then MISSION_REQUEST_INT for each item, then MISSION_ACK."""
    obs.mav.mission_request_list_send(obs.ts, obs.tc, mavlink.MAV_MISSION_TYPE_MISSION)
    count = obs.recv("MISSION_COUNT", timeout,
                     cond=lambda m: m.mission_type == mavlink.MAV_MISSION_TYPE_MISSION,
                     what="MISSION_COUNT after MISSION_REQUEST_LIST").count
    items = []
    for seq in range(count):
        obs.mav.mission_request_int_send(obs.ts, obs.tc, seq, mavlink.MAV_MISSION_TYPE_MISSION)
        items.append(obs.recv("MISSION_ITEM_INT", timeout, cond=lambda m, s=seq: m.seq == s,
                              what=f"MISSION_ITEM_INT seq {seq}"))
    obs.mav.mission_ack_send(obs.ts, obs.tc, mavlink.MAV_MISSION_ACCEPTED,
                             mavlink.MAV_MISSION_TYPE_MISSION)
    return items


def is_vehicle(m) -> bool:
    return m.get_srcComponent() == mavlink.MAV_COMP_ID_AUTOPILOT1


def armed(hb) -> bool:
    return bool(hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)


def record_flight(obs, timeout: float):
    """Everything the observer sees from now until the vehicle has flown and disarmed.

    Returns (reached, positions, currents, texts, last_hb): reached = [(seq, gpi before,
    gpi after)], positions = every GLOBAL_POSITION_INT, currents = distinct (seq, state) of
    MISSION_CURRENT in order, texts = STATUSTEXT texts.
    """
    deadline = time.monotonic() + timeout
    reached, positions, currents, texts = [], [], [], []
    pending = []  # REACHED still waiting for the next position
    flew = False
    last_hb = None
    disarmed_at = None
    while time.monotonic() < deadline:
        obs.gcs_heartbeat()
        m = obs.conn.recv_match(blocking=True, timeout=0.2)
        if m is None:
            continue
        obs._count(m)
        if not is_vehicle(m):
            continue
        t = m.get_type()
        if t == "GLOBAL_POSITION_INT":
            positions.append(m)
            flew = flew or m.relative_alt > 2000
            for p in pending:
                reached.append((p[0], p[1], m))
            pending = []
        elif t == "MISSION_ITEM_REACHED":
            pending.append((m.seq, positions[-1] if positions else None))
        elif t == "MISSION_CURRENT":
            key = (m.seq, getattr(m, "mission_state", None))
            if not currents or currents[-1] != key:
                currents.append(key)
        elif t == "STATUSTEXT":
            texts.append(m.text)
        elif t == "HEARTBEAT":
            last_hb = m
            if flew and not armed(m) and disarmed_at is None:
                disarmed_at = time.monotonic()
        # After the disarm: a little more, for the last REACHED and MISSION_CURRENT.
        if disarmed_at is not None and time.monotonic() - disarmed_at > 0.5 and not pending:
            return reached, positions, currents, texts, last_hb
    pytest.fail(
        f"the vehicle did not fly the mission and disarm within {timeout:.0f} s: flew={flew}, "
        f"last HEARTBEAT {last_hb.to_dict() if last_hb else None}, reached "
        f"{[r[0] for r in reached]}, MISSION_CURRENT {currents}, texts {texts[-10:]}, "
        f"last position {positions[-1].to_dict() if positions else None}",
        pytrace=False,
    )


def miss_3d(geo, gpi, lat_deg, lon_deg, rel_alt_m) -> float:
    horizontal = geo.distance(gpi.lat * 1e-7, gpi.lon * 1e-7, lat_deg, lon_deg)
    return math.hypot(horizontal, gpi.relative_alt * 1e-3 - rel_alt_m)


# --------------------------------------------------------------------------- MAVProxy


def triangle_plan(geo, home_lat, home_lon, home_alt):
    """The mission as QGC WPL 110 rows: (current, frame, command, p1..p4, lat, lon, alt, autocontinue).

    Home; take-off to 10 m; waypoints A (20 m N), B (20 m N 20 m E, 12 m, face east), C
    (4 m N 10 m E), each holding 1 s within 2 m; DO_JUMP to A repeated once; RTL.
    """
    nan = float("nan")
    rel = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
    a = geo.offset(home_lat, home_lon, 20.0, 0.0)
    b = geo.offset(home_lat, home_lon, 20.0, 20.0)
    c = geo.offset(home_lat, home_lon, 4.0, 10.0)
    return [
        (1, mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, 0,
         home_lat, home_lon, home_alt, 1),
        (0, rel, mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10.0, 1),
        (0, rel, mavlink.MAV_CMD_NAV_WAYPOINT, 1, 2, 0, nan, a[0], a[1], 10.0, 1),
        (0, rel, mavlink.MAV_CMD_NAV_WAYPOINT, 1, 2, 0, 90, b[0], b[1], 12.0, 1),
        (0, rel, mavlink.MAV_CMD_NAV_WAYPOINT, 1, 2, 0, nan, c[0], c[1], 10.0, 1),
        (0, mavlink.MAV_FRAME_MISSION, mavlink.MAV_CMD_DO_JUMP, 2, 1, 0, 0, 0, 0, 0, 1),
        (0, rel, mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, 0, 0, 0, 0, 0, 0, 0, 1),
    ]


def write_wpl(path: Path, rows) -> list[list[str]]:
    """Writes QGC WPL 110 (tab-separated, as QGroundControl and Mission Planner do); returns
    each item's fields as the text written, which is what MAVProxy parses."""
    lines = ["QGC WPL 110"]
    fields = []
    for seq, r in enumerate(rows):
        cur, frame, cmd, p1, p2, p3, p4, lat, lon, alt, auto = r
        f = [str(seq), str(cur), str(frame), str(cmd)] + [f"{v:.8f}" for v in (p1, p2, p3, p4)]
        f += [f"{lat:.8f}", f"{lon:.8f}", f"{alt:.6f}", str(auto)]
        fields.append(f)
        lines.append("\t".join(f))
    path.write_text("\n".join(lines) + "\n")
    return fields


def has_location(command: int) -> bool:
    """pymavlink's view, which MAVProxy uses to decide whether x/y are degrees."""
    entry = mavlink.enums["MAV_CMD"].get(command)
    return entry is not None and getattr(entry, "has_location", True)


def mavproxy_int_xy(command: int, text: str) -> int:
    """MAVProxy's MISSION_ITEM -> MISSION_ITEM_INT conversion (mission_item_protocol.py
    wp_to_mission_item_int): int(deg * 1e7), truncating, for commands with a location; int(x)
    for the rest."""
    v = float(text)
    return int(v * 1.0e7) if has_location(command) else int(v)


WP_LIST_LINE = (
    r"(?m)^(\d+) (\d+) (-?[0-9.]+) (-?[0-9.]+) (-?[0-9.]+|nan) p1=(\S+) p2=(\S+) p3=(\S+) "
    r"p4=(\S+) cur=(\d+) auto=(\d+)\s*$"
)


@pytest.mark.sitl_speedup(SPEEDUP)
def test_mavproxy_wp_load_auto_triangle_jump_rtl(sitl, tmp_path, geo):
    t0 = time.monotonic()
    obs = sitl.udpout(source_system=254)
    obs.wait_heartbeat(timeout=10)
    obs.set_message_interval(mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 10)
    home = wait_home(obs)
    home_lat, home_lon, home_alt = home.latitude * 1e-7, home.longitude * 1e-7, home.altitude * 1e-3

    rows = triangle_plan(geo, home_lat, home_lon, home_alt)
    wpl = tmp_path / "triangle.waypoints"
    fields = write_wpl(wpl, rows)

    mp, _ = start_mavproxy(sitl, tmp_path)
    try:
        _mavproxy_mission(mp, obs, sitl, geo, wpl, rows, fields, (home_lat, home_lon, home_alt), home)
    finally:
        mp.stop()
        print(f"--- MAVProxy output ---\n{mp.text[-8000:]}")
        print(f"wall time {time.monotonic() - t0:.1f} s at speedup {sitl.speedup}")


def _mavproxy_mission(mp, obs, sitl, geo, wpl, rows, fields, home_geo, home_msg):
    n = len(rows)
    mp.expect(r"Detected vehicle \d+:1 on link 0", 20)

    # wp load: MAVProxy sends MISSION_COUNT n and answers each MISSION_REQUEST(_INT).
    mark = mp.mark()
    mp.send(f"wp load {wpl}")
    mp.expect(rf"Loaded {n} waypoints from ", 10, since=mark)
    mp.expect(rf"Sent all {n} waypoints", 15, since=mark)
    mp.expect(r"Got MISSION_ACK: (TYPE_)?MISSION: ACCEPTED", 10, since=mark)
    mp.expect(r"Flight plan received", 5, since=mark)
    out = mp.text[mark:]
    assert "Request for bad" not in out and "Unable to load" not in out, out

    # wp list: MAVProxy downloads and prints every item ("%u %u %.10f %.10f %f p1=.. cur auto").
    mark = mp.mark()
    mp.send("wp list")
    mp.expect(rf"Requesting {n} waypoints", 10, since=mark)
    mp.expect(r"Saved waypoints to ", 15, since=mark)
    listed = re.findall(WP_LIST_LINE, mp.text[mark:])
    assert len(listed) == n, f"`wp list` printed {len(listed)} items:\n{mp.text[mark:]}"
    for seq, (row, got) in enumerate(zip(rows, listed)):
        cur, frame, cmd, p1, p2, p3, p4, lat, lon, alt, auto = row
        g_cmd, g_frame = int(got[0]), int(got[1])
        g_lat, g_lon, g_alt = float(got[2]), float(got[3]), float(got[4])
        g_p = [float(v) for v in got[5:9]]
        where = f"`wp list` item {seq}: {' '.join(got)} vs file {fields[seq]}"
        assert (g_cmd, g_frame, int(got[10])) == (cmd, frame, auto), where
        for want, have in zip((p1, p2, p3, p4), g_p):
            assert (math.isnan(want) and math.isnan(have)) or abs(want - have) <= 0.05, where
        if not has_location(cmd):
            assert (g_lat, g_lon) == (lat, lon), where
        else:
            assert abs(g_lat - lat) <= 1.5e-7 and abs(g_lon - lon) <= 1.5e-7, where
        assert abs(g_alt - alt) <= 1e-3, where

    # An independent pymavlink download on the other link: exactly what MAVProxy sent.
    items = pymavlink_download(obs)
    assert len(items) == n, f"{len(items)} items downloaded, file has {n}"
    for seq, (row, f, it) in enumerate(zip(rows, fields, items)):
        cur, frame, cmd, p1, p2, p3, p4, lat, lon, alt, auto = row
        where = f"downloaded item {seq}: {it.to_dict()} vs file {f}"
        assert (it.seq, it.command, it.frame, it.autocontinue, it.mission_type) == (
            seq, cmd, frame, auto, mavlink.MAV_MISSION_TYPE_MISSION), where
        if seq == 0:
            # ArduPilot convention: item 0 reads back as the vehicle's home.
            assert (it.x, it.y) == (home_msg.latitude, home_msg.longitude), where
            assert abs(it.z - home_msg.altitude * 1e-3) < 1e-3, where
            continue
        for want, have in zip(f[4:8], (it.param1, it.param2, it.param3, it.param4)):
            assert same_f32(float(want), have), where
        assert it.x == mavproxy_int_xy(cmd, f[8]) and it.y == mavproxy_int_xy(cmd, f[9]), where
        assert same_f32(float(f[10]), it.z), where

    # arm throttle in GUIDED, then mode auto: the take-off item starts the mission.
    mark = mp.mark()
    mp.send("mode guided")
    obs.recv("HEARTBEAT", 5, cond=lambda h: is_vehicle(h) and h.custom_mode == 4,
             what="HEARTBEAT in GUIDED (4) after `mode guided`")
    mp.send("arm throttle")
    obs.recv("HEARTBEAT", 5, cond=lambda h: is_vehicle(h) and armed(h),
             what="armed HEARTBEAT after `arm throttle`")
    # (DISARM_DELAY is 10 s simulated, 1 s wall at 10x: switch straight away.)
    mp.send("mode auto")
    obs.recv("HEARTBEAT", 5, cond=lambda h: is_vehicle(h) and h.custom_mode == 3,
             what="HEARTBEAT in AUTO (3) after `mode auto`")
    mp.expect(r"AUTO>", 5, since=mark)

    reached, positions, currents, texts, last_hb = record_flight(obs, wall_s(sitl, 240))
    mp.expect(r"DISARMED", 5, since=mark)

    # The sequence: take-off, A B C, the jump back once, A B C, RTL. Only navigation items
    # count here (ArduPilot itself never reports the DO_JUMP, which AP_Mission consumes).
    seqs = [r[0] for r in reached]
    nav = [s for s in seqs if rows[s][2] in NAV_COMMANDS]
    assert nav == [1, 2, 3, 4, 2, 3, 4, 6], f"MISSION_ITEM_REACHED seqs {seqs}"
    for s in (2, 3, 4):
        assert nav.count(s) == 2, f"waypoint {s} reached {nav.count(s)} times: {seqs}"

    # Each waypoint: the vehicle within the item's acceptance radius (param2) in 3-D, in the
    # GLOBAL_POSITION_INT just before and just after MISSION_ITEM_REACHED.
    misses = []
    for seq, before, after in reached:
        cur, frame, cmd, p1, p2, p3, p4, lat, lon, alt, auto = rows[seq]
        assert before is not None, f"no position before REACHED {seq}"
        if cmd == mavlink.MAV_CMD_NAV_WAYPOINT:
            for label, g in (("before", before), ("after", after)):
                miss = miss_3d(geo, g, lat, lon, alt)
                misses.append(round(miss, 2))
                assert miss <= p2, (
                    f"waypoint {seq}: {miss:.2f} m from it {label} MISSION_ITEM_REACHED "
                    f"(radius {p2} m): {g.to_dict()}"
                )
        elif cmd == mavlink.MAV_CMD_NAV_TAKEOFF:
            assert abs(before.relative_alt * 1e-3 - alt) < 0.5, f"take-off reached at {before.to_dict()}"

    # MISSION_CURRENT followed the jump, and the mission ends COMPLETE.
    cur_seqs = [c[0] for c in currents]
    compact = [s for i, s in enumerate(cur_seqs) if i == 0 or s != cur_seqs[i - 1]]
    assert _is_subsequence([1, 2, 3, 4, 2, 3, 4, 6], compact), f"MISSION_CURRENT seqs {compact}"
    assert currents[-1][1] == MISSION_STATE_COMPLETE, f"last MISSION_CURRENT {currents[-1]}"

    # RTL: landed at home, on the ground, disarmed, still in AUTO.
    assert not armed(last_hb) and last_hb.custom_mode == 3, last_hb.to_dict()
    ground = obs.recv("GLOBAL_POSITION_INT", 5, cond=is_vehicle)
    home_lat, home_lon, _ = home_geo
    d = geo.distance(ground.lat * 1e-7, ground.lon * 1e-7, home_lat, home_lon)
    assert d < 1.0 and abs(ground.relative_alt) < 300, f"landed {d:.2f} m from home: {ground.to_dict()}"
    obs.set_message_interval(mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE, 5)
    ess = obs.recv("EXTENDED_SYS_STATE", 5, cond=is_vehicle)
    assert ess.landed_state == mavlink.MAV_LANDED_STATE_ON_GROUND, ess.to_dict()

    # The vehicle's words, as both clients saw them.
    for s in sorted(set(nav)):
        assert f"Reached command #{s}" in texts, f"no 'Reached command #{s}' in {texts}"
        assert f"Reached command #{s}" in mp.text, f"MAVProxy did not show 'Reached command #{s}'"
    print(f"reached {seqs}; misses at waypoints (m) {misses}; MISSION_CURRENT {compact}; "
          f"{len(positions)} positions; texts {texts}")


def _is_subsequence(needle, hay) -> bool:
    it = iter(hay)
    return all(any(x == y for y in it) for x in needle)


# --------------------------------------------------------------------------- MAVSDK


def mavsdk_plan(geo, home_lat, home_lon, home_alt):
    """MissionItem fields (seq, frame, command, current, autocontinue, p1..p4, x, y, z).

    Seq 0 a home item (MAVSDK uploads verbatim; ArduPilot keeps slot 0 for home; MAVSDK wants
    exactly one item with current = 1); take-off to 10 m; P 25 m N at 10 m, Q 15 m N 20 m E at
    12 m above home given as AMSL (GLOBAL_INT), R 15 m E at 8 m, each holding 1 s within 2 m;
    land 3 m N 3 m E.
    """
    from mavsdk.plugins.mission_raw import MissionItem

    nan = float("nan")
    rel = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    e7 = lambda deg: int(round(deg * 1e7))  # noqa: E731
    p = geo.offset(home_lat, home_lon, 25.0, 0.0)
    q = geo.offset(home_lat, home_lon, 15.0, 20.0)
    r = geo.offset(home_lat, home_lon, 0.0, 15.0)
    land = geo.offset(home_lat, home_lon, 3.0, 3.0)
    rows = [
        (0, mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_CMD_NAV_WAYPOINT, 1, 1, 0, 0, 0, 0,
         e7(home_lat), e7(home_lon), home_alt),
        (1, rel, mavlink.MAV_CMD_NAV_TAKEOFF, 0, 1, 0, 0, 0, 0, 0, 0, 10.0),
        (2, rel, mavlink.MAV_CMD_NAV_WAYPOINT, 0, 1, 1, 2, 0, nan, e7(p[0]), e7(p[1]), 10.0),
        (3, mavlink.MAV_FRAME_GLOBAL_INT, mavlink.MAV_CMD_NAV_WAYPOINT, 0, 1, 1, 2, 0, nan,
         e7(q[0]), e7(q[1]), home_alt + 12.0),
        (4, rel, mavlink.MAV_CMD_NAV_WAYPOINT, 0, 1, 1, 2, 0, nan, e7(r[0]), e7(r[1]), 8.0),
        (5, rel, mavlink.MAV_CMD_NAV_LAND, 0, 1, 0, 0, 0, nan, e7(land[0]), e7(land[1]), 0.0),
    ]
    items = [
        MissionItem(seq, frame, cmd, cur, auto, p1, p2, p3, p4, x, y, z,
                    mavlink.MAV_MISSION_TYPE_MISSION)
        for seq, frame, cmd, cur, auto, p1, p2, p3, p4, x, y, z in rows
    ]
    return items


MISSION_ITEM_FIELDS = ("seq", "frame", "command", "current", "autocontinue", "param1", "param2",
                       "param3", "param4", "x", "y", "z", "mission_type")


def _item_str(it) -> str:
    return "(" + ", ".join(f"{k}={getattr(it, k)}" for k in MISSION_ITEM_FIELDS) + ")"


def item_target(home_alt, it):
    """(lat deg, lon deg, m above home) of a navigation item."""
    rel = it.z - home_alt if it.frame in (mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_FRAME_GLOBAL_INT) else it.z
    return it.x * 1e-7, it.y * 1e-7, rel


@pytest.mark.sitl_speedup(SPEEDUP)
def test_mavsdk_mission_raw_upload_download_fly_land(sitl, geo):
    from test_mavsdk import bounded, connect, run, wait_connected, wait_stream
    from mavsdk.asyncio.plugins.action import ActionAsync
    from mavsdk.asyncio.plugins.mavlink_direct import MavlinkDirectAsync, MavlinkMessage
    from mavsdk.asyncio.plugins.mission_raw import MissionRawAsync
    from mavsdk.asyncio.plugins.telemetry import TelemetryAsync
    from mavsdk.plugins.telemetry import FlightMode

    t0 = time.monotonic()

    async def body():
        mavsdk, system = await connect(sitl.tcp_port)
        tasks = []
        try:
            telemetry = TelemetryAsync(system)
            action = ActionAsync(system)
            mission = MissionRawAsync(system)
            direct = MavlinkDirectAsync(system)
            await wait_connected(system)
            await wait_stream(telemetry.subscribe_health(),
                              lambda h: h.is_global_position_ok and h.is_home_position_ok,
                              30, "health with global position and home ok")
            home = await wait_stream(telemetry.subscribe_home(),
                                     lambda p: math.isfinite(p.latitude_deg), 10, "home position")
            home_alt = home.absolute_altitude_m
            items = mavsdk_plan(geo, home.latitude_deg, home.longitude_deg, home_alt)

            # Upload, then download and compare every field.
            await bounded(mission.upload_mission(items), 20, "mission_raw.upload_mission")
            back = await bounded(mission.download_mission(), 20, "mission_raw.download_mission")
            assert len(back) == len(items), (
                f"{len(back)} items downloaded, {len(items)} uploaded: {[_item_str(b) for b in back]}")
            h0 = back[0]
            assert (h0.seq, h0.frame, h0.command, h0.mission_type) == (
                0, mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_CMD_NAV_WAYPOINT, 0), _item_str(h0)
            assert (h0.x, h0.y) == (items[0].x, items[0].y), f"{_item_str(h0)} vs home {home}"
            assert abs(h0.z - home_alt) < 0.01, f"{_item_str(h0)} vs home {home}"
            for sent, got in zip(items[1:], back[1:]):
                for k in MISSION_ITEM_FIELDS:
                    a, b = getattr(sent, k), getattr(got, k)
                    same = same_f32(a, b) if isinstance(a, float) else a == b
                    assert same, f"field {k}: sent {_item_str(sent)}\n got {_item_str(got)}"

            # Telemetry and progress recorders, in arrival order.
            events = []  # (order, kind, value)

            async def record(kind, gen):
                async for v in gen:
                    events.append((len(events), kind, v))

            for kind, gen in (("position", telemetry.subscribe_position()),
                              ("progress", mission.subscribe_mission_progress()),
                              ("armed", telemetry.subscribe_armed()),
                              ("in_air", telemetry.subscribe_in_air()),
                              ("mode", telemetry.subscribe_flight_mode())):
                tasks.append(asyncio.ensure_future(record(kind, gen)))

            # GUIDED (custom mode 4) by a plain DO_SET_MODE: MAVSDK has no call for it.
            ack = await bounded(direct.send_command(MavlinkMessage(
                message_name="COMMAND_LONG", system_id=0, component_id=0, target_system_id=1,
                target_component_id=1, fields_json=(
                    '{"target_system":1,"target_component":1,"command":176,"confirmation":0,'
                    '"param1":1,"param2":4,"param3":0,"param4":0,"param5":0,"param6":0,"param7":0}'),
            )), 10, "DO_SET_MODE GUIDED")
            assert json.loads(ack.fields_json).get("result") == mavlink.MAV_RESULT_ACCEPTED, (
                f"DO_SET_MODE GUIDED: {ack.fields_json}")
            await wait_stream(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.OFFBOARD,
                              5, "flight mode OFFBOARD (ArduCopter GUIDED)")

            await bounded(action.arm(), 10, "action.arm()")
            await bounded(mission.start_mission(), 10, "mission_raw.start_mission()")
            await wait_stream(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.MISSION,
                              5, "flight mode MISSION (ArduCopter AUTO)")

            total = len(items)
            deadline = time.monotonic() + wall_s(sitl, 180)
            while time.monotonic() < deadline:
                done = [e for e in events if e[1] == "progress" and e[2].current == total]
                disarmed = [e for e in events if e[1] == "armed" and not e[2]
                            and done and e[0] > done[0][0]]
                if done and disarmed:
                    break
                await asyncio.sleep(0.05)
            else:
                pytest.fail(
                    "MAVSDK: mission progress never reached the end followed by a disarm; "
                    f"progress {[(e[2].current, e[2].total) for e in events if e[1] == 'progress']}, "
                    f"armed {[e[2] for e in events if e[1] == 'armed'][-3:]}",
                    pytrace=False)
            await wait_stream(telemetry.subscribe_in_air(), lambda a: not a, 10, "in_air == False")
            await asyncio.sleep(0.3)
            final_armed = await bounded(telemetry.armed(), 5, "telemetry.armed()")
            final_in_air = await bounded(telemetry.in_air(), 5, "telemetry.in_air()")
            final_pos = await bounded(telemetry.position(), 5, "telemetry.position()")
            progress = [(e[0], e[2].current, e[2].total) for e in events if e[1] == "progress"]
            modes = [e[2] for e in events if e[1] == "mode"]
            summary = (f"progress {[(c, t) for _, c, t in progress]}; modes "
                       f"{sorted(set(m.name for m in modes))}; final armed={final_armed} "
                       f"in_air={final_in_air} position {final_pos}")
            print(summary)
            assert progress and progress[-1][1:] == (total, total), summary
            assert not final_armed and not final_in_air, summary

            # Each waypoint: the vehicle within its radius (param2) in the last position before
            # and the first after the progress update that says it was reached.
            currents = [c for _, c, _ in progress]
            checked = []
            for k, (order, cur, _) in enumerate(progress):
                seq = cur - 1
                if k == 0 or progress[k - 1][1] != seq or not 1 <= seq < total:
                    continue
                it = items[seq]
                before = [e[2] for e in events if e[1] == "position" and e[0] < order][-1:]
                after = [e[2] for e in events if e[1] == "position" and e[0] > order][:1]
                assert before and after, f"no positions around the reach of {seq}"
                if it.command == mavlink.MAV_CMD_NAV_WAYPOINT:
                    checked.append(seq)
                    lat, lon, rel = item_target(home_alt, it)
                    for label, pos in (("before", before[0]), ("after", after[0])):
                        miss = math.hypot(
                            geo.distance(pos.latitude_deg, pos.longitude_deg, lat, lon),
                            pos.relative_altitude_m - rel)
                        assert miss <= it.param2, (
                            f"waypoint {seq}: {miss:.2f} m from it {label} progress {cur}/{total} "
                            f"(radius {it.param2} m): {pos}")
                elif it.command == mavlink.MAV_CMD_NAV_TAKEOFF:
                    assert abs(before[0].relative_altitude_m - it.z) < 0.5, before[0]
            assert checked == [2, 3, 4], f"waypoints checked at their reach: {checked}; {summary}"
            # Every item reached, in order (progress goes 1, 2, ... total).
            steps = [c for i, c in enumerate(currents) if i == 0 or c != currents[i - 1]]
            assert _is_subsequence(list(range(2, total + 1)), steps), summary

            # Landed and disarmed at the LAND item's place.
            lat, lon, _ = item_target(home_alt, items[-1])
            d = geo.distance(final_pos.latitude_deg, final_pos.longitude_deg, lat, lon)
            assert d < 1.0 and abs(final_pos.relative_altitude_m) < 0.3, (
                f"landed {d:.2f} m from the LAND point: {final_pos}")
        finally:
            for t in tasks:
                t.cancel()
            for t in tasks:
                try:
                    await asyncio.wait_for(t, 2)
                except (asyncio.CancelledError, asyncio.TimeoutError, Exception):  # noqa: BLE001
                    pass
            mavsdk.destroy()
            print(f"wall time {time.monotonic() - t0:.1f} s at speedup {sitl.speedup}")

    run(body(), wall_s(sitl, 180, slack_s=90))
