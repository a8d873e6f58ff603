"""DroneKit-Python (PyPI dronekit2 3.0.0, import name `dronekit`) against firedrone-sitl.

The flight is DroneKit's simple_goto example as a user runs it: connect(wait_ready=True),
wait for is_armable, GUIDED, arm, simple_takeoff, `vehicle.airspeed = 3` and simple_goto,
simple_goto(groundspeed=6), RTL until disarmed; plus the version, parameters and the
mission download that gives home_location. Nothing is adapted to this vehicle beyond the
connection string.

What DroneKit does on the wire (from its source, and seen from a probe vehicle):
* it is GCS (255, component 0); REQUEST_DATA_STREAM(ALL, 4 Hz); PARAM_REQUEST_LIST, then
  PARAM_REQUEST_READ by index for gaps; connect returns when parameters, GPS_RAW_INT,
  HEARTBEAT (armed, mode) and ATTITUDE have arrived;
* REQUEST_AUTOPILOT_CAPABILITIES (520) on every HEARTBEAT until an AUTOPILOT_VERSION with
  non-zero capabilities: that is all `vehicle.version` and `vehicle.capabilities` read;
* is_armable = GPS fix >= 2D and EKF_STATUS_REPORT flag EKF_PRED_POS_HORIZ_ABS; ekf_ok
  (armed) = EKF_POS_HORIZ_ABS and not EKF_CONST_POS_MODE;
* modes by COMMAND_LONG DO_SET_MODE, arming by COMPONENT_ARM_DISARM, take-off by NAV_TAKEOFF,
  simple_goto by a legacy MISSION_ITEM with current = 2 (frame GLOBAL_RELATIVE_ALT), speeds by
  DO_CHANGE_SPEED (param1 0 air / 1 ground); no acknowledgement is waited for;
* commands.download() is the legacy float protocol: MISSION_REQUEST_LIST, MISSION_REQUEST per
  item, no MISSION_ACK at the end; item 0 (or HOME_POSITION) is home_location.

DroneKit runs in a child Python (this file run as a script): in a fresh interpreter
pymavlink starts in MAVLink 1 and, when it switches to MAVLink 2 on hearing the vehicle,
replaces DroneKit's MAVLink object, which drops DroneKit's target-id fix-up, so take-off,
simple_goto, DO_CHANGE_SPEED and the capability request go out with target_system 0. In
this pytest process the conftest clients have already switched pymavlink to MAVLink 2 (and
set MAVLINK20), so DroneKit would fill target_system in instead and the path every real
script takes would go untested. The child reports what it saw as `DK {json}` lines; the
assertions are made here.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys
import time
import traceback

import pytest

AIRSPEED = 3.0  # m/s, as in DroneKit's simple_goto example
GROUNDSPEED = 6.0  # m/s, the example's second leg (it uses 10)
TAKEOFF_ALT = 10.0  # m above home
WPNAV_SPEED_SET = 750.0  # cm/s, faster than both legs: an ignored DO_CHANGE_SPEED shows
SPEEDUP = 5
EARTH_R = 6378137.0


def speedup_factor(speedup: str) -> float:
    return 100.0 if speedup == "max" else float(speedup)


# ============================================================================ the child


class StepTimeout(Exception):
    pass


def _metres(lat1, lon1, lat2, lon2) -> float:
    n = math.radians(lat2 - lat1) * EARTH_R
    e = math.radians(lon2 - lon1) * EARTH_R * math.cos(math.radians((lat1 + lat2) / 2))
    return math.hypot(n, e)


def _child(cfg: dict) -> int:
    """The DroneKit script. Every wait is bounded; any failure is reported as an `error`
    record and a non-zero exit."""
    import logging

    logging.basicConfig(level=logging.INFO, stream=sys.stderr,
                        format="%(asctime)s %(name)s %(levelname)s %(message)s")
    # "Still waiting for data from vehicle: ..." (connect's wait_ready) is logged at DEBUG.
    logging.getLogger("dronekit.vehicle").setLevel(logging.DEBUG)

    from dronekit import LocationGlobalRelative, VehicleMode, connect

    t0 = time.monotonic()
    speedup = speedup_factor(cfg["speedup"])

    def budget(simulated_s: float, slack_s: float = 10.0) -> float:
        return slack_s + simulated_s / speedup

    def emit(step: str, **kw):
        kw["step"] = step
        kw["t"] = round(time.monotonic() - t0, 3)
        print("DK " + json.dumps(kw), flush=True)

    seen: dict[str, int] = {}
    acks: list[list[int]] = []
    mission_acks: list[int] = []
    texts: list[str] = []
    ekf = {"flags": None}
    track = {"max_alt": -1e9, "min_alt": 1e9, "max_gs": 0.0}

    def reset_track():
        track.update(max_alt=-1e9, min_alt=1e9, max_gs=0.0)

    vehicle = None

    def state() -> str:
        if vehicle is None:
            return "no vehicle"
        rel = vehicle.location.global_relative_frame
        return (f"mode {vehicle.mode.name if vehicle.mode else None}, armed {vehicle.armed}, "
                f"gps {vehicle.gps_0}, EKF flags {ekf['flags']}, rel alt {rel.alt}, "
                f"groundspeed {vehicle.groundspeed}; last texts {texts[-5:]}; "
                f"seen {dict(sorted(seen.items()))}")

    def wait_for(cond, timeout: float, what: str):
        deadline = time.monotonic() + timeout
        while True:
            value = cond()
            if value:
                return value
            if time.monotonic() > deadline:
                raise StepTimeout(f"{what}: not within {timeout:.1f} s; {state()}")
            time.sleep(0.05)

    def rel_alt() -> float:
        a = vehicle.location.global_relative_frame.alt
        return a if a is not None else float("nan")

    def leg(point, speed_arg: dict):
        here = vehicle.location.global_relative_frame
        start = _metres(here.lat, here.lon, point.lat, point.lon)
        reset_track()
        t_leg = time.monotonic()
        vehicle.simple_goto(point, **speed_arg)

        def dist():
            p = vehicle.location.global_relative_frame
            return _metres(p.lat, p.lon, point.lat, point.lon)

        wait_for(lambda: dist() <= 1.0, budget(start / 2.0 + 20.0),
                 f"within 1 m of {point} (from {start:.1f} m)")
        return dict(start_m=start, arrive_m=dist(), max_groundspeed=track["max_gs"],
                    min_alt=track["min_alt"], max_alt=track["max_alt"],
                    wall_s=round(time.monotonic() - t_leg, 3))

    try:
        t_connect = time.monotonic()
        vehicle = connect(cfg["connect"], wait_ready=True, timeout=budget(20.0, 20.0))
        connect_s = time.monotonic() - t_connect

        @vehicle.on_message("*")
        def _count(_, name, m):
            seen[name] = seen.get(name, 0) + 1

        @vehicle.on_message("COMMAND_ACK")
        def _ack(_, name, m):
            acks.append([m.command, m.result])

        @vehicle.on_message("MISSION_ACK")
        def _mission_ack(_, name, m):
            mission_acks.append(m.type)

        @vehicle.on_message("STATUSTEXT")
        def _text(_, name, m):
            texts.append(m.text)

        @vehicle.on_message("EKF_STATUS_REPORT")
        def _ekf(_, name, m):
            ekf["flags"] = m.flags

        @vehicle.on_attribute("location.global_relative_frame")
        def _alt(_, name, value):
            if value.alt is not None:
                track["max_alt"] = max(track["max_alt"], value.alt)
                track["min_alt"] = min(track["min_alt"], value.alt)

        @vehicle.on_attribute("groundspeed")
        def _gs(_, name, value):
            if value is not None:
                track["max_gs"] = max(track["max_gs"], value)

        g = vehicle.location.global_frame
        emit("connected", connect_s=connect_s, mode=vehicle.mode.name, armed=vehicle.armed,
             fix_type=vehicle.gps_0.fix_type, satellites=vehicle.gps_0.satellites_visible,
             lat=g.lat, lon=g.lon, alt=g.alt, rel_alt=rel_alt(),
             has_attitude=vehicle.attitude.pitch is not None)

        vehicle.wait_ready("autopilot_version", timeout=budget(5.0))
        v, c = vehicle.version, vehicle.capabilities
        emit("version", text=str(v), major=v.major, minor=v.minor, patch=v.patch,
             release=v.release, release_type=v.release_type(), stable=v.is_stable(),
             autopilot_type=v.autopilot_type, vehicle_type=v.vehicle_type,
             mission_float=c.mission_float, param_float=c.param_float,
             mission_int=c.mission_int, command_int=c.command_int)

        before = vehicle.parameters["WPNAV_SPEED"]
        after = None
        if cfg["mode"] == "flight":
            vehicle.parameters["WPNAV_SPEED"] = WPNAV_SPEED_SET
            after = vehicle.parameters["WPNAV_SPEED"]
        emit("params", count=len(vehicle.parameters), wpnav_speed=before,
             wpnav_speed_after_set=after, rtl_alt=vehicle.parameters.get("RTL_ALT"))

        cmds = vehicle.commands
        cmds.download()
        cmds.wait_ready(timeout=budget(5.0))
        h = vehicle.home_location
        emit("home", count=cmds.count,
             home=None if h is None else [h.lat, h.lon, h.alt])

        t_armable = time.monotonic()
        wait_for(lambda: vehicle.is_armable, budget(10.0), "is_armable")
        emit("armable", after_s=time.monotonic() - t_armable, ekf_ok=vehicle.ekf_ok,
             ekf_flags=ekf["flags"], fix_type=vehicle.gps_0.fix_type)
        if cfg["mode"] != "flight":
            emit("done", acks=acks, texts=texts, seen=seen)
            return 0

        # arm_and_takeoff, as in the example.
        vehicle.mode = VehicleMode("GUIDED")
        wait_for(lambda: vehicle.mode.name == "GUIDED", budget(2.0, 5.0), "mode GUIDED")
        vehicle.armed = True
        wait_for(lambda: vehicle.armed, budget(2.0, 5.0), "armed")
        emit("armed", mode=vehicle.mode.name, armed=vehicle.armed)

        reset_track()
        vehicle.simple_takeoff(TAKEOFF_ALT)
        wait_for(lambda: rel_alt() >= TAKEOFF_ALT * 0.95, budget(TAKEOFF_ALT / 2.5 + 15.0),
                 f"relative altitude >= 95 % of {TAKEOFF_ALT} m")
        reached = rel_alt()
        wait_for(lambda: abs(rel_alt() - TAKEOFF_ALT) <= 0.2
                 and abs(vehicle.velocity[2] or 0.0) <= 0.1,
                 budget(15.0), f"settled at {TAKEOFF_ALT} m")
        time.sleep(2.0 / speedup)  # two simulated seconds more: any overshoot shows in max_alt
        emit("takeoff", reached=reached, settled=rel_alt(), max_alt=track["max_alt"],
             ekf_ok_armed=vehicle.ekf_ok, mode=vehicle.mode.name)

        vehicle.airspeed = AIRSPEED
        p1 = LocationGlobalRelative(cfg["point1"][0], cfg["point1"][1], TAKEOFF_ALT)
        emit("leg1", **leg(p1, {}))

        p2 = LocationGlobalRelative(cfg["point2"][0], cfg["point2"][1], TAKEOFF_ALT)
        emit("leg2", **leg(p2, {"groundspeed": GROUNDSPEED}))

        reset_track()
        vehicle.mode = VehicleMode("RTL")
        wait_for(lambda: vehicle.mode.name == "RTL", budget(2.0, 5.0), "mode RTL")
        t_rtl = time.monotonic()
        wait_for(lambda: not vehicle.armed, budget(120.0, 20.0), "disarmed after RTL")
        here = vehicle.location.global_relative_frame
        emit("rtl", max_alt=track["max_alt"], rel_alt=here.alt, lat=here.lat, lon=here.lon,
             wall_s=round(time.monotonic() - t_rtl, 3), mode=vehicle.mode.name)

        emit("done", acks=acks, mission_acks=mission_acks, texts=texts, seen=seen)
        return 0
    except Exception as e:  # noqa: BLE001 - reported to the parent
        emit("error", error=f"{type(e).__name__}: {e}", traceback=traceback.format_exc(),
             state=state())
        return 1
    finally:
        if vehicle is not None:
            vehicle.close()


# ============================================================================ the test side


def run_dronekit(tmp_path, cfg: dict, timeout: float) -> tuple[dict, str]:
    """Runs the child; returns ({step: record}, stderr). Fails the test if it did not finish."""
    if importlib.util.find_spec("dronekit") is None:
        pytest.fail("dronekit is not installed (PyPI dronekit2==3.0.0, "
                    "tools/requirements-interop.txt); run tools/interop-test", pytrace=False)
    # A user's script starts without MAVLINK20 (see the module docstring).
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env.pop("MAVLINK20", None)
    argv = [sys.executable, os.path.abspath(__file__), json.dumps(cfg)]
    rc = None
    try:
        p = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True,
                           timeout=timeout)
        out, err, rc = p.stdout, p.stderr, p.returncode
    except subprocess.TimeoutExpired as e:
        out, err = e.stdout or "", e.stderr or ""
        out = out.decode(errors="replace") if isinstance(out, bytes) else out
        err = err.decode(errors="replace") if isinstance(err, bytes) else err
    (tmp_path / "dronekit.stdout.log").write_text(out)
    (tmp_path / "dronekit.stderr.log").write_text(err)
    steps = {}
    for line in out.splitlines():
        if line.startswith("DK "):
            rec = json.loads(line[3:])
            steps[rec["step"]] = rec
    if rc != 0 or "done" not in steps:
        last = [s for s in steps if s != "error"]
        why = steps.get("error", {}).get("error") or (
            f"killed after {timeout:.0f} s" if rc is None else f"exit code {rc}")
        pytest.fail(
            f"DroneKit script failed after step {last[-1] if last else '(none)'}: {why}\n"
            f"state: {steps.get('error', {}).get('state')}\n"
            f"{steps.get('error', {}).get('traceback', '')}\n"
            f"--- records ---\n{json.dumps(steps, indent=1)[-4000:]}\n"
            f"--- DroneKit stderr (tail) ---\n{err[-4000:]}",
            pytrace=False,
        )
    return steps, err


def check_version(rec):
    assert rec["autopilot_type"] == 3, f"autopilot type {rec['autopilot_type']}, want 3 (APM)"
    assert rec["vehicle_type"] == 2, f"vehicle type {rec['vehicle_type']}, want 2 (QUADROTOR)"
    assert rec["text"].startswith("APM:Copter-"), rec
    assert rec["major"] is not None and rec["major"] >= 3, rec
    assert rec["release_type"] in ("dev", "alpha", "beta", "rc"), rec
    assert rec["text"].split("-")[1].startswith(f"{rec['major']}.{rec['minor']}.{rec['patch']}")
    # DroneKit's missions are the float protocol (MISSION_ITEM).
    assert rec["mission_float"] and rec["param_float"], rec


@pytest.mark.sitl_speedup(SPEEDUP)
def test_dronekit_simple_goto_example(sitl, tmp_path, geo, copter_modes):
    # What the vehicle says, independently of DroneKit: home and the parameter list.
    obs = sitl.tcp()
    obs.wait_heartbeat()
    hp = obs.recv("HOME_POSITION", 10, what="HOME_POSITION (streamed by default)")
    home = (hp.latitude * 1e-7, hp.longitude * 1e-7, hp.altitude * 1e-3)
    pv = obs.read_param("WPNAV_SPEED")
    obs.close()

    # Two legs at the take-off altitude: 20 m north, then 35 m east; RTL from ~40 m out.
    point1 = geo.offset(home[0], home[1], 20.0, 0.0)
    point2 = geo.offset(home[0], home[1], 20.0, 35.0)
    speedup = speedup_factor(sitl.speedup)
    cfg = {"connect": f"tcp:127.0.0.1:{sitl.tcp_port}", "mode": "flight",
           "speedup": sitl.speedup, "point1": point1, "point2": point2}
    steps, _ = run_dronekit(tmp_path, cfg, timeout=90.0 + 200.0 / speedup)

    c = steps["connected"]
    assert c["mode"] in copter_modes, f"DroneKit mode {c['mode']!r}"
    assert c["armed"] is False and c["has_attitude"], c
    assert c["fix_type"] >= 3 and c["satellites"] > 0, c
    assert geo.distance(c["lat"], c["lon"], home[0], home[1]) < 1.0, (c, home)
    assert abs(c["alt"] - home[2]) < 1.0 and abs(c["rel_alt"]) < 0.5, (c, home)

    check_version(steps["version"])

    p = steps["params"]
    assert p["count"] == pv.param_count, f"DroneKit has {p['count']} of {pv.param_count} params"
    assert p["wpnav_speed"] == pytest.approx(pv.param_value), p
    assert p["wpnav_speed_after_set"] == pytest.approx(WPNAV_SPEED_SET), p
    assert p["rtl_alt"] is not None and p["rtl_alt"] > 0, p

    h = steps["home"]
    assert h["count"] == 0, f"fresh vehicle has {h['count']} mission items (home excluded)"
    assert h["home"] is not None, "home_location is None after commands.download()"
    # Item 0 of the legacy download carries float32 degrees: up to ~0.7 m off in longitude
    # here (HOME_POSITION, which DroneKit also reads, is exact).
    assert geo.distance(h["home"][0], h["home"][1], home[0], home[1]) < 1.0, (h, home)
    assert abs(h["home"][2] - home[2]) < 0.5, (h, home)

    a = steps["armable"]
    assert a["ekf_ok"] is True, a
    assert a["ekf_flags"] is not None and a["ekf_flags"] & 0x200, a  # EKF_PRED_POS_HORIZ_ABS

    assert steps["armed"]["mode"] == "GUIDED" and steps["armed"]["armed"] is True

    t = steps["takeoff"]
    assert t["reached"] >= 0.95 * TAKEOFF_ALT, t
    assert t["max_alt"] <= TAKEOFF_ALT + 1.0, f"take-off overshoot to {t['max_alt']:.2f} m"
    assert abs(t["settled"] - TAKEOFF_ALT) <= 0.2, t
    assert t["ekf_ok_armed"] is True and t["mode"] == "GUIDED", t

    for name, speed in (("leg1", AIRSPEED), ("leg2", GROUNDSPEED)):
        leg = steps[name]
        assert leg["start_m"] > 15.0 and leg["arrive_m"] <= 1.0, (name, leg)
        assert leg["max_groundspeed"] <= speed * 1.15 + 0.2, (
            f"{name}: {leg['max_groundspeed']:.2f} m/s, DO_CHANGE_SPEED asked {speed}")
        assert leg["max_groundspeed"] >= speed * 0.85, (
            f"{name}: only {leg['max_groundspeed']:.2f} m/s, DO_CHANGE_SPEED asked {speed}")
        assert TAKEOFF_ALT - 1.0 <= leg["min_alt"] and leg["max_alt"] <= TAKEOFF_ALT + 1.0, leg

    r = steps["rtl"]
    assert r["max_alt"] >= p["rtl_alt"] / 100.0 - 0.5, (
        f"RTL climbed to {r['max_alt']:.2f} m, RTL_ALT {p['rtl_alt']} cm")
    assert abs(r["rel_alt"]) < 0.3, f"disarmed at {r['rel_alt']} m"
    assert geo.distance(r["lat"], r["lon"], home[0], home[1]) < 1.5, (r, home)

    d = steps["done"]
    by_cmd: dict[int, list[int]] = {}
    for cmd, result in d["acks"]:
        by_cmd.setdefault(cmd, []).append(result)
    # DroneKit ignores them, but each must be ACCEPTED: DO_SET_MODE (GUIDED, RTL), arm,
    # take-off, two DO_CHANGE_SPEED (the capability request, 520, is usually answered during
    # connect, before the script's listener exists).
    for cmd, n in ((176, 2), (400, 1), (22, 1), (178, 2), (520, 0)):
        results = by_cmd.get(cmd, [])
        assert len(results) >= n and set(results) <= {0}, (
            f"COMMAND_ACK results for {cmd}: {results}, want >= {n} x ACCEPTED; all: {by_cmd}")
    assert d["mission_acks"] == [0, 0], (
        f"MISSION_ACK for the two simple_goto MISSION_ITEMs: {d['mission_acks']}")


def test_dronekit_connect_udp_default_form(sitl, tmp_path):
    """DroneKit's documented UDP form "HOST:PORT" (listen) on the vehicle's --out port, where
    the vehicle sends first: connect(wait_ready=True), version, parameters, home, armable."""
    cfg = {"connect": f"127.0.0.1:{sitl.out_port}", "mode": "connect", "speedup": sitl.speedup}
    steps, _ = run_dronekit(tmp_path, cfg, timeout=60.0)
    check_version(steps["version"])
    p = steps["params"]
    assert p["count"] > 0 and p["wpnav_speed"] > 0, p
    assert steps["home"]["home"] is not None, steps["home"]
    assert steps["armable"]["ekf_ok"] is True, steps["armable"]


if __name__ == "__main__":
    sys.exit(_child(json.loads(sys.argv[1])))
