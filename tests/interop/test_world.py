"""ArduPilot SITL's world, seen through real clients: wind leans the hover (MAVProxy sets the
SIM_WIND_* parameters at its command line), and losing the GPS in flight triggers ArduCopter's
EKF failsafe to LAND and a disarm on the ground (pymavlink with SIM_GPS1_ENABLE, MAVSDK with its
Failure plugin, i.e. MAV_CMD_INJECT_FAILURE).

Times in the assertions are simulated seconds, read from the vehicle's time_boot_ms, so they
hold at any speed-up; the wall-clock budgets are derived from them (`wall_s`).
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import time

import pytest
from pymavlink import mavutil

from test_mavproxy import start_mavproxy
from test_mavsdk import bounded, connect, run, wait_connected, wait_stream

mavlink = mavutil.mavlink

ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
EKF_POS_HORIZ_ABS = 0x10  # EKF_STATUS_FLAGS
EKF_CONST_POS_MODE = 0x80
LAND = 9
GUIDED = 4
SEVERITY_CRITICAL = 2
MSG_EKF_STATUS_REPORT = 193
MSG_WIND = 168


def wall_s(sitl, simulated_s: float, slack_s: float = 20.0) -> float:
    """Wall-clock budget for `simulated_s` of flight at this simulator's speed-up."""
    speedup = 100.0 if sitl.speedup == "max" else float(sitl.speedup)
    return slack_s + simulated_s / speedup


def lean_deg(roll: float, pitch: float) -> float:
    """Angle of the body z axis from the vertical."""
    return math.degrees(math.acos(max(-1.0, min(1.0, math.cos(roll) * math.cos(pitch)))))


def thrust_bearing_deg(roll: float, pitch: float, yaw: float) -> float:
    """Compass bearing (0 north, 90 east) towards which the thrust (body -z) is tilted."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    # Body z axis in NED is R(yaw, pitch, roll) * (0, 0, 1); thrust is its opposite.
    north = -(cy * sp * cr + sy * sr)
    east = -(sy * sp * cr - cy * sr)
    return math.degrees(math.atan2(east, north)) % 360.0


def angle_diff_deg(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


class Watch:
    """Drains a MavClient, remembering the last message of each type, every STATUSTEXT with the
    simulated time it arrived at, and the vehicle's clock (time_boot_ms)."""

    CLOCKS = ("ATTITUDE", "GLOBAL_POSITION_INT", "SYSTEM_TIME", "LOCAL_POSITION_NED")

    def __init__(self, c):
        self.c = c
        self.last: dict[str, object] = {}
        self.when: dict[str, float] = {}  # sim s at which last[type] arrived
        self.params: dict[str, object] = {}  # last PARAM_VALUE by name
        self.attitudes: list = []  # every ATTITUDE
        self.texts: list[tuple[float, int, str]] = []  # (sim s, severity, text)
        self.modes: list[tuple[float, int, bool]] = []  # HEARTBEAT changes: (sim s, mode, armed)
        self.sim_s = 0.0

    def _take(self, m):
        t = m.get_type()
        if t == "BAD_DATA":
            return
        self.c._count(m)
        if t in self.CLOCKS and getattr(m, "time_boot_ms", 0):
            self.sim_s = max(self.sim_s, m.time_boot_ms / 1000.0)
        if t == "HEARTBEAT":
            if m.get_srcComponent() != 1 or m.type == mavlink.MAV_TYPE_GCS:
                return
            state = (m.custom_mode, bool(m.base_mode & ARMED))
            if not self.modes or self.modes[-1][1:] != state:
                self.modes.append((self.sim_s, *state))
        if t == "STATUSTEXT":
            self.texts.append((self.sim_s, m.severity, m.text))
        if t == "PARAM_VALUE":
            self.params[m.param_id] = m
        if t == "ATTITUDE":
            self.attitudes.append(m)
        self.last[t] = m
        self.when[t] = self.sim_s

    def _pump(self):
        self.c.gcs_heartbeat()
        m = self.c.conn.recv_match(blocking=True, timeout=0.1)
        while m is not None:
            self._take(m)
            m = self.c.conn.recv_match(blocking=False)

    def until(self, pred, sim_timeout: float, wall_timeout: float, what: str):
        """Pumps messages until pred(self) is truthy; fails after sim_timeout simulated seconds
        (or wall_timeout wall seconds, if the simulator stalls). Returns pred's value."""
        wall_deadline = time.monotonic() + wall_timeout
        while self.sim_s == 0.0 and time.monotonic() < wall_deadline:  # no clock yet
            self._pump()
        sim_deadline = self.sim_s + sim_timeout
        while True:
            try:
                v = pred(self)
            except (KeyError, IndexError):  # not received yet
                v = None
            if v:
                return v
            if self.sim_s > sim_deadline or time.monotonic() > wall_deadline:
                break
            self._pump()
        pytest.fail(
            f"[{self.c.name}] {what}: not within {sim_timeout:.0f} s simulated / {wall_timeout:.0f} s "
            f"wall (sim clock {self.sim_s:.1f} s); texts {self.text_list()}; modes {self.modes}; "
            f"last EKF_STATUS_REPORT "
            f"{self.last['EKF_STATUS_REPORT'].to_dict() if 'EKF_STATUS_REPORT' in self.last else None}; "
            f"received {self.c.seen_summary()}",
            pytrace=False,
        )

    def run_for(self, sim_s: float, wall_timeout: float):
        end = self.sim_s + sim_s
        self.until(lambda w: w.sim_s >= end, sim_s + 1, wall_timeout, f"{sim_s} s of telemetry")

    def param(self, name: str, value: float | None = None, timeout: float = 10.0):
        """PARAM_REQUEST_READ `name` (every 0.1 s) until its PARAM_VALUE comes back, with `value`
        if given (a GCS's PARAM_SET may take a moment to reach the vehicle)."""
        asked = [0.0]
        self.params.pop(name, None)

        def pred(w):
            pv = w.params.get(name)
            if pv is not None and (
                    value is None or abs(pv.param_value - value) < 1e-3):
                return pv
            if time.monotonic() - asked[0] > 0.1:
                asked[0] = time.monotonic()
                w.c.mav.param_request_read_send(w.c.ts, w.c.tc, name.encode(), -1)
            return None

        want = f"PARAM_VALUE {name}" + ("" if value is None else f" = {value:g}")
        return self.until(pred, 1e9, timeout, want)

    def text_list(self) -> list[str]:
        return [f"{t:.1f}s sev{s}: {x}" for t, s, x in self.texts]

    def text_at(self, text: str, since: float = 0.0):
        for t, sev, x in self.texts:
            if t >= since and x == text:
                return t, sev
        return None


# --------------------------------------------------------------------------- 1. MAVProxy: wind


@pytest.mark.sitl_speedup(5)
def test_mavproxy_wind_leans_the_hover(sitl, tmp_path):
    obs = sitl.udpout(source_system=254)
    obs.wait_heartbeat(timeout=10)
    for mid in (mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, mavlink.MAVLINK_MSG_ID_ATTITUDE,
                mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED):
        obs.set_message_interval(mid, 10)
    obs.set_message_interval(MSG_WIND, 2)

    mp, _ = start_mavproxy(sitl, tmp_path)
    try:
        _wind(sitl, mp, obs)
    finally:
        mp.stop()
        print(f"--- MAVProxy output ---\n{mp.text[-6000:]}")


def _attitude_window(w: Watch, sim_s: float, wall: float) -> list:
    """Every ATTITUDE of the next `sim_s` simulated seconds."""
    first = len(w.attitudes)
    w.run_for(sim_s, wall)
    return w.attitudes[first:]


def _wind(sitl, mp, obs):
    t_start = time.monotonic()
    mp.expect(r"Detected vehicle \d+:1 on link 0", 20)
    mp.expect(r"Received (\d+) parameters", 90)
    t_params = time.monotonic()

    mp.send("mode guided")
    obs.recv("HEARTBEAT", 5, cond=lambda h: h.get_srcComponent() == 1 and h.custom_mode == GUIDED,
             what="HEARTBEAT in GUIDED after `mode guided`")
    mark = mp.mark()
    mp.send("arm throttle")
    obs.recv("HEARTBEAT", 10, cond=lambda h: h.get_srcComponent() == 1 and h.base_mode & ARMED,
             what="armed HEARTBEAT after `arm throttle`")
    mp.expect(r"ARMED", 5, since=mark)
    mark = mp.mark()
    mp.send("takeoff 20")
    result = mp.expect(r"NAV_TAKEOFF: (\w+)", 10, since=mark).group(1)
    assert result == "ACCEPTED", f"`takeoff 20` {result}:\n{mp.text[mark:]}"

    w = Watch(obs)
    # 20 m at ArduCopter's 2.5 m/s climb is ~8 s; then it must be still at 20 m.
    w.until(lambda w: w.last["GLOBAL_POSITION_INT"].relative_alt >= 19000,
            40, wall_s(sitl, 40), "relative_alt >= 19 m after `takeoff 20`")
    w.until(lambda w: abs(w.last["LOCAL_POSITION_NED"].vz) < 0.1
            and abs(w.last["LOCAL_POSITION_NED"].z + 20.0) < 0.5,
            20, wall_s(sitl, 20), "settled at 20 m (|vz| < 0.1 m/s, within 0.5 m)")
    w.run_for(3.0, wall_s(sitl, 3))
    calm = _attitude_window(w, 3.0, wall_s(sitl, 3))
    calm_lean = max(lean_deg(a.roll, a.pitch) for a in calm)
    hold = w.last["LOCAL_POSITION_NED"]
    print(f"calm hover at 20 m: max lean {calm_lean:.3f} deg over {len(calm)} ATTITUDE")
    assert len(calm) >= 10, f"only {len(calm)} ATTITUDE in 3 s simulated (asked 10 Hz)"
    assert calm_lean < 1.0, f"lean {calm_lean:.2f} deg in the calm default world"

    # The wind, through MAVProxy's command line; each value checked on the vehicle.
    tc = w.param("SIM_WIND_TC").param_value
    dir0 = w.param("SIM_WIND_DIR").param_value
    t_set = {}
    for name, value in (("SIM_WIND_T", 1.0), ("SIM_WIND_DIR", 270.0), ("SIM_WIND_SPD", 8.0)):
        mark = mp.mark()
        mp.send(f"param set {name} {value:g}")
        got = w.param(name, value)  # read back by the observer
        out = mp.text[mark:]
        assert "Unable to find parameter" not in out and "Failed to set" not in out, out
        assert abs(got.param_value - value) < 1e-3
        t_set[name] = w.sim_s
    t_wind = w.sim_s

    # 20 s simulated in 8 m/s: leaning into the wind, still holding.
    w.run_for(17.0, wall_s(sitl, 17))
    windy = _attitude_window(w, 3.0, wall_s(sitl, 3))
    assert len(windy) >= 10, f"only {len(windy)} ATTITUDE in 3 s simulated (asked 10 Hz)"
    leans = [lean_deg(a.roll, a.pitch) for a in windy]
    lean = sum(leans) / len(leans)
    bearings = [thrust_bearing_deg(a.roll, a.pitch, a.yaw) for a in windy]
    bearing = math.degrees(math.atan2(sum(math.sin(math.radians(b)) for b in bearings),
                                      sum(math.cos(math.radians(b)) for b in bearings))) % 360
    lp = w.last["LOCAL_POSITION_NED"]
    drift = math.hypot(lp.x - hold.x, lp.y - hold.y)
    wind = w.last.get("WIND")
    print(f"{w.sim_s - t_wind:.1f} s after SIM_WIND_SPD 8: lean {lean:.2f} deg "
          f"(min {min(leans):.2f}, max {max(leans):.2f}), thrust towards {bearing:.0f} deg, "
          f"{drift:.2f} m from the calm hold, alt {-lp.z:.2f} m; WIND {wind.to_dict() if wind else None}; "
          f"wall: params after {t_params - t_start:.1f} s, total {time.monotonic() - t_start:.1f} s")
    assert 5.0 <= lean <= 15.0, f"lean {lean:.2f} deg in 8 m/s uniform wind (expected 5-15)"
    # From the west (270): the thrust tilts west, into it.
    assert angle_diff_deg(bearing, 270.0) < 30.0, f"thrust tilted towards {bearing:.0f} deg, wind from 270"
    assert abs(-lp.z - 20.0) < 1.0, f"altitude {-lp.z:.2f} m in the wind"
    assert drift < 3.0, f"{drift:.2f} m from the calm hold after 20 s of wind"
    # WIND is the simulated air, which follows SIM_WIND_SPD/DIR with ArduPilot's first-order lag
    # SIM_WIND_TC (the speed from 0, the direction from its old value).
    assert wind is not None, f"no WIND message; received {obs.seen_summary()}"
    t_w = w.when["WIND"]
    lagged = 1.0 - math.exp(-(t_w - t_set["SIM_WIND_SPD"]) / tc) if tc > 0 else 1.0
    want_speed = 8.0 * lagged
    want_dir = 270.0 - (270.0 - dir0) * (math.exp(-(t_w - t_set["SIM_WIND_DIR"]) / tc) if tc > 0 else 0.0)
    print(f"WIND {t_w - t_set['SIM_WIND_SPD']:.1f} s after the set (SIM_WIND_TC {tc:g} s): "
          f"{wind.speed:.3f} m/s from {wind.direction:.2f} deg; lag model {want_speed:.3f} m/s from "
          f"{want_dir:.2f} deg")
    assert abs(wind.speed - want_speed) < 0.15, (wind.to_dict(), want_speed)
    assert angle_diff_deg(wind.direction, want_dir) < 1.5, (wind.to_dict(), want_dir)
    assert 7.5 < wind.speed <= 8.0 and 265.0 < wind.direction <= 270.0, wind.to_dict()


# --------------------------------------------------------------------------- 2. pymavlink: GPS loss


@pytest.mark.sitl_speedup(10)
def test_pymavlink_gps_loss_ekf_failsafe_lands_and_disarms(sitl):
    """SIM_GPS1_ENABLE 0 (ArduPilot 4.6's name) in GUIDED at 15 m; the pre-4.6 SIM_GPS_DISABLE
    is its linked inverse and must read 1 (tests/world.rs flies both names)."""
    t_wall = time.monotonic()
    c = sitl.tcp()
    c.wait_heartbeat()
    c.request_streams(10)
    c.set_message_interval(MSG_EKF_STATUS_REPORT, 5)
    w = Watch(c)

    w.until(lambda w: w.last["GPS_RAW_INT"].fix_type >= 3
            and w.last["EKF_STATUS_REPORT"].flags & EKF_POS_HORIZ_ABS,
            30, wall_s(sitl, 30), "3-D fix and EKF_STATUS_REPORT with POS_HORIZ_ABS before arming")
    ekf0 = w.last["EKF_STATUS_REPORT"].flags
    assert not ekf0 & EKF_CONST_POS_MODE, f"EKF flags {ekf0:#x} before the loss"

    c.conn.set_mode("GUIDED")
    w.until(lambda w: w.modes and w.modes[-1][1] == GUIDED, 5, 10, "GUIDED")
    c.conn.arducopter_arm()
    w.until(lambda w: w.last["COMMAND_ACK"].command == mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 5, 10,
            "COMMAND_ACK for the arm")
    assert w.last["COMMAND_ACK"].result == mavlink.MAV_RESULT_ACCEPTED, w.text_list()
    w.until(lambda w: w.modes[-1][2], 10, 10, "armed HEARTBEAT")
    c.command_long(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 15)
    w.until(lambda w: w.last["COMMAND_ACK"].command == mavlink.MAV_CMD_NAV_TAKEOFF, 5, 10,
            "NAV_TAKEOFF ack")
    assert w.last["COMMAND_ACK"].result == mavlink.MAV_RESULT_ACCEPTED, (
        w.last["COMMAND_ACK"].to_dict(), w.text_list())
    w.until(lambda w: w.last["GLOBAL_POSITION_INT"].relative_alt >= 14500, 40, wall_s(sitl, 40),
            "relative_alt >= 14.5 m")
    w.run_for(3.0, wall_s(sitl, 3))
    up = w.last["GLOBAL_POSITION_INT"]
    assert 14.0 <= up.relative_alt / 1000 <= 16.0, up.to_dict()

    c.mav.param_set_send(c.ts, c.tc, b"SIM_GPS1_ENABLE", 0.0, mavlink.MAV_PARAM_TYPE_REAL32)
    w.until(lambda w: w.params["SIM_GPS1_ENABLE"].param_value == 0.0, 5, 10,
            "PARAM_VALUE echo SIM_GPS1_ENABLE = 0")
    t_loss = w.sim_s
    n_texts = len(w.texts)

    w.until(lambda w: w.modes[-1][1] == LAND, 20, wall_s(sitl, 20), "HEARTBEAT in LAND (9)")
    t_land = next(t for t, mode, _ in w.modes if t >= t_loss and mode == LAND)
    w.run_for(1.0, wall_s(sitl, 1))  # the EKF_STATUS_REPORT / GPS_RAW_INT of the new state
    variance = w.text_at("EKF variance", t_loss)
    failsafe = w.text_at("EKF Failsafe: changed to LAND Mode", t_loss)
    ekf = w.last["EKF_STATUS_REPORT"]
    raw = w.last["GPS_RAW_INT"]
    print(f"GPS off at {t_loss:.1f} s: LAND after {t_land - t_loss:.1f} s simulated; "
          f"texts {w.text_list()[n_texts:]}; EKF flags {ekf0:#x} -> {ekf.flags:#x}; "
          f"GPS_RAW_INT fix_type {raw.fix_type}")
    assert variance is not None, f"no 'EKF variance' STATUSTEXT: {w.text_list()}"
    assert failsafe is not None, f"no 'EKF Failsafe: changed to LAND Mode': {w.text_list()}"
    assert failsafe[1] == SEVERITY_CRITICAL, f"failsafe text severity {failsafe[1]}, want 2 (CRITICAL)"
    assert 3.0 <= failsafe[0] - t_loss <= 8.0, f"failsafe {failsafe[0] - t_loss:.1f} s after the loss"
    assert variance[0] <= failsafe[0]
    assert 3.0 <= t_land - t_loss <= 8.5, f"LAND {t_land - t_loss:.1f} s after the loss"
    assert not ekf.flags & EKF_POS_HORIZ_ABS, f"EKF flags {ekf.flags:#x} still have POS_HORIZ_ABS"
    assert ekf.flags & EKF_CONST_POS_MODE, f"EKF flags {ekf.flags:#x} lack CONST_POS_MODE"
    assert raw.fix_type == mavlink.GPS_FIX_TYPE_NO_FIX, f"GPS_RAW_INT fix_type {raw.fix_type}"
    assert w.modes[-1][2], "disarmed in the air"

    # The other name follows.
    pv = w.param("SIM_GPS_DISABLE")
    assert pv.param_value == 1.0, f"SIM_GPS_DISABLE = {pv.param_value} with SIM_GPS1_ENABLE 0"

    # Down and disarmed within 60 s of the loss (5 m at 1.5 m/s, then 10 m at LAND_SPEED 0.5 m/s).
    w.until(lambda w: not w.modes[-1][2], 60 - (w.sim_s - t_loss), wall_s(sitl, 60),
            "disarmed HEARTBEAT after the EKF failsafe LAND")
    t_disarm = w.modes[-1][0]
    w.run_for(0.5, wall_s(sitl, 1))
    gp = w.last["GLOBAL_POSITION_INT"]
    disarm_text = [x for t, _, x in w.texts if t >= t_land and "isarm" in x]
    print(f"disarmed {t_disarm - t_loss:.1f} s after the loss at relative_alt {gp.relative_alt} mm; "
          f"{disarm_text}; wall {time.monotonic() - t_wall:.1f} s")
    assert t_disarm - t_loss <= 60.0
    assert abs(gp.relative_alt) < 500, f"disarmed at relative_alt {gp.relative_alt} mm"
    assert w.modes[-1][1] == LAND, w.modes
    ekf = w.last["EKF_STATUS_REPORT"]
    assert not ekf.flags & EKF_POS_HORIZ_ABS, f"EKF flags {ekf.flags:#x} on the ground, GPS still off"


# --------------------------------------------------------------------------- 3. MAVSDK: Failure plugin


@pytest.mark.sitl_speedup(5)
def test_mavsdk_failure_gps_off_lands_and_ok_restores(sitl):
    """MAVSDK's Failure plugin sends MAV_CMD_INJECT_FAILURE (420) itself. Against PX4 it first
    reads SYS_FAILURE_EN and refuses (DISABLED) when it is 0; for any other autopilot (ArduPilot
    included) it skips that check and sends the command, so no vehicle-side parameter is needed."""
    from mavsdk.asyncio.plugins.action import ActionAsync, ActionError
    from mavsdk.asyncio.plugins.failure import FailureAsync, FailureType, FailureUnit
    from mavsdk.asyncio.plugins.telemetry import FixType, FlightMode, TelemetryAsync

    async def body():
        t_wall = time.monotonic()
        mavsdk, system = await connect(sitl.tcp_port)
        texts: list[tuple[float, str, str]] = []
        collector = None
        try:
            telemetry = TelemetryAsync(system)
            action = ActionAsync(system)
            failure = FailureAsync(system)
            await wait_connected(system)

            async def collect():
                async for st in telemetry.subscribe_status_text():
                    texts.append((time.monotonic() - t_wall, st.type.name, st.text))

            collector = asyncio.ensure_future(collect())
            await wait_stream(telemetry.subscribe_health(),
                              lambda h: h.is_global_position_ok and h.is_home_position_ok,
                              30, "health with global position and home")
            await wait_stream(telemetry.subscribe_gps_info(), lambda g: g.fix_type == FixType.FIX_3D,
                              10, "gps_info fix_type FIX_3D before the failure")

            await wait_stream(telemetry.subscribe_position(),
                              lambda p: math.isfinite(p.latitude_deg), 10, "position")
            await bounded(action.set_takeoff_altitude(10.0), 5, "set_takeoff_altitude(10)")
            await bounded(action.arm(), 15, "action.arm()")
            await wait_stream(telemetry.subscribe_armed(), lambda a: a, 5, "armed == True")
            try:
                await bounded(action.takeoff(), 15, "action.takeoff()")
            except ActionError as e:
                pytest.fail(f"action.takeoff() refused: {e.result.name}; status texts {texts}",
                            pytrace=False)
            await wait_stream(telemetry.subscribe_position(), lambda p: p.relative_altitude_m >= 9.5,
                              wall_s(sitl, 40), "relative_altitude_m >= 9.5")
            mode = await bounded(telemetry.flight_mode(), 5, "telemetry.flight_mode()")
            assert mode != FlightMode.LAND, mode

            t0 = time.monotonic()
            await bounded(failure.inject(FailureUnit.SENSOR_GPS, FailureType.OFF, 0), 20,
                          "failure.inject(SENSOR_GPS, OFF, 0)")
            t_inject = time.monotonic() - t0
            await wait_stream(telemetry.subscribe_gps_info(),
                              lambda g: g.fix_type in (FixType.NO_GPS, FixType.NO_FIX),
                              wall_s(sitl, 5), "gps_info fix_type NO_FIX after GPS OFF")
            await wait_stream(telemetry.subscribe_flight_mode(), lambda m: m == FlightMode.LAND,
                              wall_s(sitl, 20), "flight_mode LAND (EKF failsafe)")
            await wait_stream(telemetry.subscribe_armed(), lambda a: not a, wall_s(sitl, 60),
                              "armed == False after the EKF failsafe LAND")
            down = await bounded(telemetry.position(), 5, "telemetry.position()")
            assert abs(down.relative_altitude_m) < 0.5, f"disarmed at {down.relative_altitude_m} m"

            await bounded(failure.inject(FailureUnit.SENSOR_GPS, FailureType.OK, 0), 20,
                          "failure.inject(SENSOR_GPS, OK, 0)")
            back = await wait_stream(telemetry.subscribe_gps_info(),
                                     lambda g: g.fix_type == FixType.FIX_3D, wall_s(sitl, 10),
                                     "gps_info fix_type FIX_3D after GPS OK")
            await asyncio.sleep(0.5)
            print(f"inject() returned in {t_inject:.2f} s wall; back to {back.fix_type!r} with "
                  f"{back.num_satellites} satellites; status texts {texts}; "
                  f"wall {time.monotonic() - t_wall:.1f} s")
            seen = [x for _, _, x in texts]
            assert "Failure injected: GPS OFF" in seen, texts
            assert ("CRITICAL", "EKF Failsafe: changed to LAND Mode") in [(s, x) for _, s, x in texts], texts
        finally:
            if collector is not None:
                collector.cancel()
                with contextlib.suppress(BaseException):
                    await asyncio.wait_for(collector, 5)
            mavsdk.destroy()

    run(body(), 150)

