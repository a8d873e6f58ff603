"""MAVSDK-Python 4.1.0 (the native binding, mavsdk.asyncio) against firedrone-sitl.

MAVSDK 4 no longer runs a separate mavsdk_server over gRPC: the wheel ships
libcmavsdk.so and each `Mavsdk` object is its own in-process MAVSDK instance, so
every test has its own. A TCP client connection is `tcpout://HOST:PORT`
(`tcp://` still parses but is deprecated). Every await is bounded by
asyncio.wait_for.
"""

from __future__ import annotations

import asyncio
import json
import math
import time
from pathlib import Path

import pytest

from mavsdk.asyncio import Autopilot, ComponentType, Configuration, Mavsdk
from mavsdk.asyncio.plugins.action import ActionAsync
from mavsdk.asyncio.plugins.mavlink_direct import MavlinkDirectAsync, MavlinkMessage
from mavsdk.asyncio.plugins.offboard import OffboardAsync, PositionNedYaw
from mavsdk.asyncio.plugins.param import ParamAsync
from mavsdk.asyncio.plugins.telemetry import TelemetryAsync


async def bounded(aw, timeout: float, what: str):
    try:
        return await asyncio.wait_for(aw, timeout)
    except asyncio.TimeoutError:
        pytest.fail(f"MAVSDK: {what} did not finish within {timeout:.0f} s", pytrace=False)


async def wait_stream(gen, pred, timeout: float, what: str):
    """First item of async generator `gen` satisfying `pred`, within `timeout` s."""
    deadline = time.monotonic() + timeout
    last = None
    try:
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            try:
                item = await asyncio.wait_for(gen.__anext__(), remaining)
            except asyncio.TimeoutError:
                break
            last = item
            if pred(item):
                return item
    finally:
        await asyncio.wait_for(gen.aclose(), 5)
    pytest.fail(f"MAVSDK: {what} not seen within {timeout:.0f} s; last update: {_fmt(last)}",
                pytrace=False)


def _fmt(obj) -> str:
    if obj is None:
        return "none received"
    if hasattr(obj, "__dict__"):
        return repr({k: v for k, v in vars(obj).items() if not k.startswith("_")})
    return repr(obj)


def run(coro, timeout: float):
    async def main():
        return await bounded(coro, timeout, "the whole test")
    return asyncio.run(main())


async def connect(port: int):
    cfg = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
    mavsdk = Mavsdk(cfg)
    await bounded(mavsdk.add_any_connection(f"tcpout://127.0.0.1:{port}"), 5, "add_any_connection")
    system = await bounded(mavsdk.first_autopilot(timeout_s=15.0), 20, "first_autopilot")
    if system is None:
        mavsdk.destroy()
        pytest.fail("MAVSDK found no autopilot within 15 s", pytrace=False)
    return mavsdk, system


async def wait_connected(system):
    if not await bounded(system.is_connected(), 5, "is_connected()"):
        await wait_stream(system.is_connected_state(), lambda c: c, 10, "connection state connected")
    assert await bounded(system.is_connected(), 5, "is_connected()")


def test_mavsdk_connect_and_param(sitl):
    async def body():
        mavsdk, system = await connect(sitl.tcp_port)
        try:
            await wait_connected(system)
            assert await bounded(system.has_autopilot(), 5, "has_autopilot")
            ap = await bounded(system.autopilot_type(), 5, "autopilot_type")
            assert ap == Autopilot.ARDUPILOT, f"MAVSDK sees autopilot {ap!r}"
            param = ParamAsync(system)
            v = await bounded(param.get_param_float("WPNAV_SPEED"), 15, "get_param_float(WPNAV_SPEED)")
            assert math.isfinite(v) and v > 0, f"WPNAV_SPEED = {v}"
            await bounded(param.set_param_float("WPNAV_SPEED", 900.0), 15, "set_param_float")
            v2 = await bounded(param.get_param_float("WPNAV_SPEED"), 15, "get_param_float again")
            assert abs(v2 - 900.0) < 1e-3, f"WPNAV_SPEED = {v2} after set 900"
        finally:
            mavsdk.destroy()

    run(body(), 90)


def test_mavsdk_takeoff_goto_offboard_land(sitl, geo):
    async def body():
        mavsdk, system = await connect(sitl.tcp_port)
        try:
            telemetry = TelemetryAsync(system)
            action = ActionAsync(system)
            param = ParamAsync(system)
            offboard = OffboardAsync(system)

            await wait_connected(system)

            await wait_stream(
                telemetry.subscribe_health(),
                lambda h: h.is_global_position_ok and h.is_home_position_ok,
                30, "health with is_global_position_ok and is_home_position_ok",
            )
            wpnav = await bounded(param.get_param_float("WPNAV_SPEED"), 15, "get_param_float")
            assert math.isfinite(wpnav) and wpnav > 0, f"WPNAV_SPEED {wpnav}"

            home = await wait_stream(telemetry.subscribe_home(),
                                     lambda p: math.isfinite(p.latitude_deg), 10, "home position")
            start = await wait_stream(telemetry.subscribe_position(),
                                      lambda p: math.isfinite(p.latitude_deg), 10, "position")
            assert geo.distance(home.latitude_deg, home.longitude_deg,
                                start.latitude_deg, start.longitude_deg) < 1.0
            assert abs(start.relative_altitude_m) < 0.5, f"on the ground at {start.relative_altitude_m} m"

            await bounded(action.arm(), 15, "action.arm()")
            await wait_stream(telemetry.subscribe_armed(), lambda a: a, 5, "armed == True")
            await bounded(action.set_takeoff_altitude(10.0), 5, "set_takeoff_altitude(10)")
            await bounded(action.takeoff(), 15, "action.takeoff()")
            up = await wait_stream(telemetry.subscribe_position(),
                                   lambda p: p.relative_altitude_m >= 9.0, 45,
                                   "relative_altitude_m >= 9")
            assert up.relative_altitude_m < 12.0

            # goto_location ~20 m north of home, same absolute altitude.
            tlat, tlon = geo.offset(home.latitude_deg, home.longitude_deg, 20.0, 0.0)
            await bounded(action.goto_location(tlat, tlon, up.absolute_altitude_m, 0.0), 15,
                          "action.goto_location")
            there = await wait_stream(
                telemetry.subscribe_position(),
                lambda p: geo.distance(p.latitude_deg, p.longitude_deg, tlat, tlon) <= 1.0,
                60, "position within 1 m of the goto target 20 m north",
            )
            assert abs(there.absolute_altitude_m - up.absolute_altitude_m) < 2.0

            # Offboard (GUIDED on ArduPilot) back to above home.
            await bounded(offboard.set_position_ned(PositionNedYaw(0.0, 0.0, -10.0, 0.0)), 5,
                          "offboard.set_position_ned")
            await bounded(offboard.start(), 15, "offboard.start()")
            back = await wait_stream(
                telemetry.subscribe_position(),
                lambda p: geo.distance(p.latitude_deg, p.longitude_deg,
                                       home.latitude_deg, home.longitude_deg) <= 1.0,
                60, "position within 1 m of home horizontally (offboard)",
            )
            assert 8.0 <= back.relative_altitude_m <= 12.0, f"{back.relative_altitude_m} m"
            await bounded(offboard.stop(), 15, "offboard.stop()")

            await bounded(action.land(), 15, "action.land()")
            await wait_stream(telemetry.subscribe_armed(), lambda a: not a, 120,
                              "armed == False after land")
            down = await bounded(telemetry.position(), 5, "telemetry.position()")
            assert abs(down.relative_altitude_m) < 0.5, f"disarmed at {down.relative_altitude_m} m"
        finally:
            mavsdk.destroy()

    run(body(), 280)


# --------------------------------------------------------------------------- the launcher

FIRE = 50000
ARM_LAUNCHER = 50001
DIALECT_XML = Path(__file__).resolve().parents[2] / "mavlink" / "firedrone.xml"
MAV_RESULT_ACCEPTED = 0
MAV_RESULT_DENIED = 2


def command_long(command: int, *params: float) -> "MavlinkMessage":
    p = list(params) + [0.0] * (7 - len(params))
    fields = {"target_system": 1, "target_component": 1, "command": command, "confirmation": 0}
    fields.update({f"param{i + 1}": float(v) for i, v in enumerate(p)})
    return MavlinkMessage(message_name="COMMAND_LONG", system_id=0, component_id=0,
                          target_system_id=1, target_component_id=1,
                          fields_json=json.dumps(fields))


async def raw_command(direct, command: int, *params: float) -> dict:
    """Sends a raw COMMAND_LONG through MavlinkDirect; returns the final COMMAND_ACK's fields."""
    ack = await bounded(direct.send_command(command_long(command, *params)), 15,
                        f"MavlinkDirect.send_command({command})")
    assert ack.message_name == "COMMAND_ACK", f"no COMMAND_ACK for {command}: {ack}"
    fields = json.loads(ack.fields_json)
    assert fields["command"] == command, fields
    return fields


async def named_value_int(direct, name: str, pred, timeout: float):
    """The first NAMED_VALUE_INT `name` whose value satisfies `pred` (MavlinkDirect)."""
    def match(m):
        f = json.loads(m.fields_json)
        return f.get("name", "").rstrip("\x00") == name and pred(f["value"])
    m = await wait_stream(direct.subscribe_message("NAMED_VALUE_INT"), match, timeout,
                          f"NAMED_VALUE_INT {name}")
    return json.loads(m.fields_json)["value"]


@pytest.mark.sitl_speedup(4)
def test_mavsdk_fires_through_raw_command_long(sitl):
    """Action takes off; the launcher commands (no MAVSDK plugin knows them) go out as raw
    COMMAND_LONG through MavlinkDirect, which waits for their COMMAND_ACK; the magazine is
    read from NAMED_VALUE_INT and, after load_custom_xml(firedrone.xml), LAUNCHER_STATUS."""
    async def body():
        mavsdk, system = await connect(sitl.tcp_port)
        try:
            telemetry = TelemetryAsync(system)
            action = ActionAsync(system)
            direct = MavlinkDirectAsync(system)
            await wait_connected(system)
            await wait_stream(telemetry.subscribe_health(),
                              lambda h: h.is_global_position_ok and h.is_home_position_ok,
                              30, "health ok")
            assert await named_value_int(direct, "ROCKETS", lambda v: True, 5) == 1

            # On the ground the launcher refuses: DENIED comes back through MavlinkDirect too.
            ack = await raw_command(direct, ARM_LAUNCHER, 1)
            assert ack["result"] == MAV_RESULT_DENIED, ack

            await bounded(action.set_takeoff_altitude(5.0), 5, "set_takeoff_altitude(5)")
            await bounded(action.arm(), 15, "action.arm()")
            await bounded(action.takeoff(), 15, "action.takeoff()")
            await wait_stream(telemetry.subscribe_position(),
                              lambda p: p.relative_altitude_m >= 4.8, 40, "5 m reached")
            await wait_stream(telemetry.subscribe_position_velocity_ned(),
                              lambda pv: abs(pv.velocity.down_m_s) < 0.05
                              and abs(pv.position.down_m + 5.0) < 0.1,
                              30, "settled at 5 m")

            ack = await raw_command(direct, ARM_LAUNCHER, 1)
            assert ack["result"] == MAV_RESULT_ACCEPTED, ack
            assert await named_value_int(direct, "LNCH_ARM", lambda v: v == 1, 5) == 1

            ack = await raw_command(direct, FIRE, 0)
            assert ack["result"] == MAV_RESULT_ACCEPTED, ack
            assert await named_value_int(direct, "ROCKETS", lambda v: v == 0, 5) == 0
            assert await named_value_int(direct, "LNCH_ARM", lambda v: v == 0, 5) == 0

            # With the dialect loaded, MavlinkDirect decodes LAUNCHER_STATUS by name as well
            # (a plain run is at the paper's site: from 5 m above home, facing north, the shot
            # meets the facade far from the window).
            await bounded(direct.load_custom_xml(DIALECT_XML.read_text()), 5, "load_custom_xml")
            st = await wait_stream(direct.subscribe_message("LAUNCHER_STATUS"),
                                   lambda m: True, 5, "LAUNCHER_STATUS")
            st = json.loads(st.fields_json)
            assert (st["rounds_loaded"], st["armed"], st["through_window"]) == (0, 0, 0), st
            assert st["last_launch_usec"] > 0 and 10.0 < st["miss_distance"] < 100.0, st

            ack = await raw_command(direct, FIRE, 0)
            assert ack["result"] == MAV_RESULT_DENIED, f"fired from an empty magazine: {ack}"
        finally:
            mavsdk.destroy()

    run(body(), 90)
