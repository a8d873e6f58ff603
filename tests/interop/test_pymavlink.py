"""pymavlink (the library under MAVProxy, dronekit and most scripts) against firedrone-sitl."""

from __future__ import annotations

import math
import signal
import time
from contextlib import contextmanager

import pytest
from pymavlink import mavutil

mavlink = mavutil.mavlink

ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED


@contextmanager
def time_limit(seconds: float, what: str):
    """Bound a blocking pymavlink call (e.g. motors_armed_wait) with SIGALRM.

    Nests inside the per-test watchdog (conftest) and gives it back its remaining time.
    """

    def on_alarm(_sig, _frame):
        raise TimeoutError(f"{what} did not finish within {seconds:.0f} s")

    t0 = time.monotonic()
    old = signal.signal(signal.SIGALRM, on_alarm)
    outer_left, _ = signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        if outer_left > 0:
            signal.setitimer(signal.ITIMER_REAL, max(0.001, outer_left - (time.monotonic() - t0)))


def connect(sitl, transport: str):
    if transport == "tcp":
        return sitl.tcp()
    if transport == "udpout":
        return sitl.udpout()
    if transport == "udpin":
        return sitl.udpin()
    raise ValueError(transport)


def check_heartbeat(hb):
    assert hb.type == mavlink.MAV_TYPE_QUADROTOR, f"HEARTBEAT.type {hb.type}, want 2 (QUADROTOR)"
    assert hb.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, (
        f"HEARTBEAT.autopilot {hb.autopilot}, want 3 (ARDUPILOTMEGA)"
    )
    assert hb.base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, (
        f"HEARTBEAT.base_mode {hb.base_mode:#x} lacks CUSTOM_MODE_ENABLED (1)"
    )
    assert hb.mavlink_version == 3, f"HEARTBEAT.mavlink_version {hb.mavlink_version}, want 3"
    assert hb.get_srcComponent() == mavlink.MAV_COMP_ID_AUTOPILOT1, (
        f"HEARTBEAT from component {hb.get_srcComponent()}, want 1"
    )
    assert 1 <= hb.get_srcSystem() <= 254, f"system id {hb.get_srcSystem()}"


def set_mode_and_check(c, name: str, number: int, within_s: float = 1.5):
    """set_mode(name) and require a HEARTBEAT with custom_mode == number within `within_s`."""
    c.conn.set_mode(name)
    t0 = time.monotonic()
    hb = c.recv(
        "HEARTBEAT",
        within_s,
        cond=lambda m: m.get_srcComponent() == 1 and m.custom_mode == number,
        what=f"HEARTBEAT with custom_mode {number} ({name}) after set_mode",
    )
    return hb, time.monotonic() - t0


# ----------------------------------------------------------------------------- basics


@pytest.mark.parametrize("transport", ["tcp", "udpout", "udpin"])
def test_heartbeat_modes_and_commands(sitl, transport, copter_modes):
    c = connect(sitl, transport)
    hb = c.wait_heartbeat(timeout=10)
    check_heartbeat(hb)

    # Only one vehicle; pymavlink picks its ids from the first heartbeat.
    assert c.ts == hb.get_srcSystem() and c.tc == 1

    mapping = c.conn.mode_mapping()
    assert mapping is not None, "pymavlink found no mode mapping for this HEARTBEAT"
    for name, number in copter_modes.items():
        assert mapping.get(name) == number, f"mode_mapping()[{name}] = {mapping.get(name)}"

    # The vehicle must report a mode pymavlink can name.
    assert c.conn.flightmode in mapping, f"flightmode {c.conn.flightmode!r} for custom_mode {hb.custom_mode}"

    _, dt = set_mode_and_check(c, "GUIDED", 4)
    assert dt <= 1.5
    assert c.conn.flightmode == "GUIDED"

    # MAV_CMD_DO_SET_MODE must be acknowledged too (pymavlink does not wait for it).
    c.conn.set_mode("LOITER")
    ack = c.wait_ack(mavlink.MAV_CMD_DO_SET_MODE, timeout=3)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED, f"DO_SET_MODE LOITER ack result {ack.result}"
    c.recv("HEARTBEAT", 1.5, cond=lambda m: m.custom_mode == 5, what="HEARTBEAT in LOITER (5)")

    # Unknown command id → UNSUPPORTED.
    c.mav.command_long_send(c.ts, c.tc, 31999, 0, 0, 0, 0, 0, 0, 0, 0)
    ack = c.wait_ack(31999, timeout=3)
    assert ack.result == mavlink.MAV_RESULT_UNSUPPORTED, (
        f"COMMAND_ACK for unknown command 31999: result {ack.result}, want 3 (UNSUPPORTED)"
    )

    # Read one parameter by name.
    pv = c.read_param("WPNAV_SPEED")
    assert math.isfinite(pv.param_value) and pv.param_value > 0, pv.to_dict()


def test_udpin_vehicle_sends_first(sitl):
    """The --out link is pushed by the vehicle without any client traffic first."""
    c = sitl.udpin()
    deadline = time.monotonic() + 5
    hb = None
    while time.monotonic() < deadline and hb is None:
        m = c.conn.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
        if m is not None and m.get_srcComponent() == 1:  # not the camera's (100)
            hb = m
    assert hb is not None, "no HEARTBEAT on the --out port within 5 s (client had sent nothing)"
    check_heartbeat(hb)


# ----------------------------------------------------------------------------- params


def test_param_list_complete_and_set(sitl):
    c = sitl.tcp()
    c.wait_heartbeat()

    c.mav.param_request_list_send(c.ts, c.tc)
    params: dict[int, object] = {}
    counts: set[int] = set()
    names: dict[str, int] = {}
    deadline = time.monotonic() + 30
    first = c.recv("PARAM_VALUE", 5, what="first PARAM_VALUE after PARAM_REQUEST_LIST")
    todo = [first]
    while True:
        for m in todo:
            counts.add(m.param_count)
            params[m.param_index] = m
            names[m.param_id] = m.param_index
        todo = []
        if len(counts) == 1 and len(params) >= next(iter(counts)):
            break
        if time.monotonic() > deadline:
            break
        m = c.recv("PARAM_VALUE", 3, fail=False)
        if m is None:
            break
        todo = [m]

    assert len(counts) == 1, f"PARAM_VALUE.param_count not consistent: {sorted(counts)}"
    count = counts.pop()
    assert count > 0
    missing = sorted(set(range(count)) - set(params))
    assert not missing, f"{len(missing)} of {count} indices never sent, e.g. {missing[:10]}"
    extra = sorted(i for i in params if i >= count)
    assert not extra, f"indices beyond param_count {count}: {extra[:10]}"
    assert len(names) == count, f"{count} indices but {len(names)} distinct names"
    for i, m in params.items():
        assert 0 < len(m.param_id) <= 16, f"index {i}: bad name {m.param_id!r}"
        assert m.param_id.isascii() and m.param_id.isprintable(), f"index {i}: {m.param_id!r}"
        assert 1 <= m.param_type <= 10, f"{m.param_id}: param_type {m.param_type}"
        assert math.isfinite(m.param_value), f"{m.param_id} = {m.param_value}"
    assert "WPNAV_SPEED" in names, "WPNAV_SPEED not in the parameter list"

    # PARAM_SET is echoed by PARAM_VALUE with the new value.
    ptype = params[names["WPNAV_SPEED"]].param_type
    c.mav.param_set_send(c.ts, c.tc, b"WPNAV_SPEED", 800.0, ptype)
    pv = c.recv(
        "PARAM_VALUE", 5, cond=lambda m: m.param_id == "WPNAV_SPEED",
        what="PARAM_VALUE echo of PARAM_SET WPNAV_SPEED=800",
    )
    assert abs(pv.param_value - 800.0) < 1e-3, f"echo has WPNAV_SPEED = {pv.param_value}"
    assert pv.param_count == count and pv.param_index == names["WPNAV_SPEED"], pv.to_dict()
    pv = c.read_param("WPNAV_SPEED")
    assert abs(pv.param_value - 800.0) < 1e-3, f"read back WPNAV_SPEED = {pv.param_value}"

    # By index as well.
    c.mav.param_request_read_send(c.ts, c.tc, b"", names["WPNAV_SPEED"])
    pv = c.recv("PARAM_VALUE", 5, cond=lambda m: m.param_index == names["WPNAV_SPEED"],
                what="PARAM_VALUE for read by index")
    assert pv.param_id == "WPNAV_SPEED" and abs(pv.param_value - 800.0) < 1e-3, pv.to_dict()


def test_params_persist_in_state_dir(sitl_factory, tmp_path):
    state = tmp_path / "persist-state"
    s1 = sitl_factory(state_dir=state, wipe=True, label="first")
    c = s1.tcp()
    c.wait_heartbeat()
    default = c.read_param("WPNAV_SPEED").param_value
    new = 650.0 if abs(default - 650.0) > 1 else 700.0
    c.mav.param_set_send(c.ts, c.tc, b"WPNAV_SPEED", new, mavlink.MAV_PARAM_TYPE_REAL32)
    c.recv("PARAM_VALUE", 5, cond=lambda m: m.param_id == "WPNAV_SPEED" and abs(m.param_value - new) < 1e-3,
           what=f"PARAM_VALUE WPNAV_SPEED={new}")
    s1.stop()

    s2 = sitl_factory(state_dir=state, wipe=False, label="kept")
    c = s2.tcp()
    c.wait_heartbeat()
    kept = c.read_param("WPNAV_SPEED").param_value
    assert abs(kept - new) < 1e-3, f"after restart without --wipe WPNAV_SPEED = {kept}, set {new}"
    s2.stop()

    s3 = sitl_factory(state_dir=state, wipe=True, label="wiped")
    c = s3.tcp()
    c.wait_heartbeat()
    wiped = c.read_param("WPNAV_SPEED").param_value
    assert abs(wiped - default) < 1e-3, f"after --wipe WPNAV_SPEED = {wiped}, default {default}"


# ----------------------------------------------------------------------------- flight


def test_guided_flight_tcp(sitl):
    c = sitl.tcp()
    hb = c.wait_heartbeat()
    check_heartbeat(hb)
    assert not hb.base_mode & ARMED, "vehicle armed at start"
    c.request_streams(10)

    # Wait for a position before flying (GCSs wait for GPS / home too).
    c.recv("GLOBAL_POSITION_INT", 10, what="GLOBAL_POSITION_INT (requested at 10 Hz)")

    set_mode_and_check(c, "GUIDED", 4)

    c.conn.arducopter_arm()
    with time_limit(10, "motors_armed_wait()"):
        c.conn.motors_armed_wait()
    assert c.conn.motors_armed()

    c.command_long(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 10)
    ack = c.wait_ack(mavlink.MAV_CMD_NAV_TAKEOFF, timeout=3)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED, f"NAV_TAKEOFF ack result {ack.result}"

    # 10 m at 2.5 m/s is ~5 s; allow for acceleration and slow speed-ups.
    gp = c.recv("GLOBAL_POSITION_INT", 40, cond=lambda m: m.relative_alt >= 9500,
                what="GLOBAL_POSITION_INT with relative_alt >= 9500 mm")
    assert gp.relative_alt < 12000, f"overshoot: relative_alt {gp.relative_alt} mm"
    hb = c.recv("HEARTBEAT", 3, cond=lambda m: m.get_srcComponent() == 1)
    assert hb.base_mode & ARMED and hb.custom_mode == 4, hb.to_dict()

    # Position target in LOCAL_NED, position bits only.
    target = (10.0, 5.0, -10.0)

    def send_target():
        c.mav.set_position_target_local_ned_send(
            0, c.ts, c.tc, mavlink.MAV_FRAME_LOCAL_NED, 0x0DF8,
            target[0], target[1], target[2], 0, 0, 0, 0, 0, 0, 0, 0,
        )

    send_target()
    deadline = time.monotonic() + 45
    last = None
    last_send = time.monotonic()
    while time.monotonic() < deadline:
        m = c.recv("LOCAL_POSITION_NED", 2, fail=False)
        if m is not None:
            last = m
            err = math.dist((m.x, m.y, m.z), target)
            if err <= 0.5:
                break
        if time.monotonic() - last_send > 1.0:  # GCSs repeat guided targets
            send_target()
            last_send = time.monotonic()
    else:
        pytest.fail(
            f"LOCAL_POSITION_NED never within 0.5 m of {target} in 45 s; last "
            f"{last.to_dict() if last else 'never received'}; seen {c.seen_summary()}",
            pytrace=False,
        )

    set_mode_and_check(c, "LAND", 9)

    # Landing from 10 m (ArduCopter LAND_SPEED 0.5 m/s below 10 m): allow 90 s.
    hb = c.recv("HEARTBEAT", 90, cond=lambda m: m.get_srcComponent() == 1 and not m.base_mode & ARMED,
                what="HEARTBEAT without SAFETY_ARMED after LAND")
    gp = c.recv("GLOBAL_POSITION_INT", 3, what="GLOBAL_POSITION_INT after landing")
    assert gp.relative_alt < 300, f"disarmed at relative_alt {gp.relative_alt} mm"
    lp = c.recv("LOCAL_POSITION_NED", 3, what="LOCAL_POSITION_NED after landing")
    assert math.hypot(lp.x - target[0], lp.y - target[1]) < 2.0, (
        f"landed at ({lp.x:.2f}, {lp.y:.2f}), target was ({target[0]}, {target[1]})"
    )
