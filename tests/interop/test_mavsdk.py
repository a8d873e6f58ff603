"""MAVSDK-Python 4.1.0 (the native binding, mavsdk.asyncio) against firedrone-sitl.

MAVSDK 4 no longer runs a separate mavsdk_server over gRPC: the wheel ships
libcmavsdk.so and each `Mavsdk` object is its own in-process MAVSDK instance, so
every test has its own. A TCP client connection is `tcpout://HOST:PORT`
(`tcp://` still parses but is deprecated). Every await is bounded by
asyncio.wait_for.
"""

from __future__ import annotations

import asyncio
import math
import time

import pytest

from mavsdk.asyncio import Autopilot, ComponentType, Configuration, Mavsdk
from mavsdk.asyncio.plugins.action import ActionAsync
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
