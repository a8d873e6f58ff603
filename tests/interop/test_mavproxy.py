"""MAVProxy, driven as a person would drive it, while pymavlink watches on the UDP port.

MAVProxy runs in its normal interactive mode with stdin as a pipe: its input loop is a
plain `input()` when stdin is not a terminal, so each line we write is one command, and
it exits on `exit` or EOF. stdout is unbuffered (PYTHONUNBUFFERED) and read by a thread.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from pymavlink import mavutil

mavlink = mavutil.mavlink


def mavproxy_command() -> list[str]:
    exe = Path(sys.executable).with_name("mavproxy.py")
    if exe.exists():
        return [sys.executable, str(exe)]
    found = shutil.which("mavproxy.py")
    if found:
        return [sys.executable, found]
    pytest.fail("mavproxy.py not found next to the Python interpreter or on PATH", pytrace=False)


class MavProxy:
    def __init__(self, argv, cwd, log_path: Path):
        env = dict(os.environ, PYTHONUNBUFFERED="1", HOME=str(cwd))
        env.pop("DISPLAY", None)
        self.log_path = log_path
        self.proc = subprocess.Popen(
            argv, cwd=cwd, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, text=True, bufsize=1,
        )
        self._lock = threading.Lock()
        self._text = ""
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        with open(self.log_path, "w") as log:
            for chunk in iter(lambda: self.proc.stdout.readline(), ""):
                log.write(chunk)
                log.flush()
                with self._lock:
                    self._text += chunk

    @property
    def text(self) -> str:
        with self._lock:
            return self._text

    def mark(self) -> int:
        return len(self.text)

    def send(self, line: str):
        assert self.proc.poll() is None, f"MAVProxy exited ({self.proc.returncode}):\n{self.text[-3000:]}"
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()

    def expect(self, pattern: str, timeout: float, since: int = 0) -> re.Match:
        deadline = time.monotonic() + timeout
        rx = re.compile(pattern)
        while time.monotonic() < deadline:
            m = rx.search(self.text, since)
            if m:
                return m
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        pytest.fail(
            f"MAVProxy output never matched /{pattern}/ within {timeout:.0f} s "
            f"(exit code {self.proc.poll()}); output since mark:\n{self.text[since:][-4000:]}",
            pytrace=False,
        )

    def stop(self):
        if self.proc.poll() is None:
            try:
                self.send("exit")
                self.proc.stdin.close()
            except Exception:  # noqa: BLE001
                pass
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.terminate()
                try:
                    self.proc.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait(timeout=5)
        self._reader.join(timeout=5)


def start_mavproxy(sitl, tmp_path: Path) -> tuple[MavProxy, Path]:
    """MAVProxy as the operator's GCS (system 255) on the vehicle's TCP port, its state and
    log under tmp_path."""
    mp_dir = tmp_path / "mavproxy"
    mp_dir.mkdir(exist_ok=True)
    argv = mavproxy_command() + [
        f"--master=tcp:127.0.0.1:{sitl.tcp_port}",
        f"--state-basedir={mp_dir}",
        "--aircraft=firedrone",
        "--source-system=255",
    ]
    return MavProxy(argv, cwd=mp_dir, log_path=tmp_path / "mavproxy.out.log"), mp_dir


def test_mavproxy_guided_takeoff_and_params(sitl, tmp_path):
    # Observer: a second client on the UDP listen port, at the same time as MAVProxy.
    obs = sitl.udpout(source_system=254)
    obs.wait_heartbeat(timeout=10)
    obs.set_message_interval(mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 10)

    mp, mp_dir = start_mavproxy(sitl, tmp_path)
    try:
        _fly(mp, obs, mp_dir)
    finally:
        mp.stop()
        print(f"--- MAVProxy output ---\n{mp.text[-6000:]}")


def _fly(mp: MavProxy, obs, mp_dir: Path):
    # MAVProxy names the vehicle once it has its HEARTBEAT, then downloads all params.
    mp.expect(r"Detected vehicle \d+:1 on link 0", 20)
    m = mp.expect(r"Received (\d+) parameters", 90)
    n_params = int(m.group(1))
    assert n_params > 0

    # mode guided
    mark = mp.mark()
    mp.send("mode guided")
    obs.recv("HEARTBEAT", 5, cond=lambda h: h.get_srcComponent() == 1 and h.custom_mode == 4,
             what="HEARTBEAT in GUIDED (4) after MAVProxy `mode guided`")
    mp.expect(r"GUIDED>", 5, since=mark)

    # arm throttle
    mark = mp.mark()
    mp.send("arm throttle")
    obs.recv("HEARTBEAT", 10,
             cond=lambda h: h.get_srcComponent() == 1 and h.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED,
             what="armed HEARTBEAT after MAVProxy `arm throttle`")
    mp.expect(r"ARMED", 5, since=mark)

    # takeoff 10
    mark = mp.mark()
    mp.send("takeoff 10")
    gp = obs.recv("GLOBAL_POSITION_INT", 45, cond=lambda g: g.relative_alt >= 9000,
                  what="GLOBAL_POSITION_INT relative_alt >= 9000 mm after MAVProxy `takeoff 10`")
    assert gp.relative_alt < 12000, f"relative_alt {gp.relative_alt} mm"
    out = mp.text[mark:]
    assert not re.search(r"TAKEOFF: (FAILED|DENIED|UNSUPPORTED)", out), out

    # param show WPNAV_SPEED (from MAVProxy's downloaded table) agrees with the vehicle.
    vehicle_default = obs.read_param("WPNAV_SPEED").param_value
    mark = mp.mark()
    mp.send("param show WPNAV_SPEED")
    m = mp.expect(r"WPNAV_SPEED\s+(-?[0-9.]+)", 5, since=mark)
    assert abs(float(m.group(1)) - vehicle_default) < 1e-3, (
        f"MAVProxy shows WPNAV_SPEED {m.group(1)}, vehicle says {vehicle_default}"
    )

    # param set WPNAV_SPEED 700 → the vehicle (seen by the other client) has 700.
    mark = mp.mark()
    mp.send("param set WPNAV_SPEED 700")
    deadline = time.monotonic() + 10
    value = None
    while time.monotonic() < deadline:
        value = obs.read_param("WPNAV_SPEED").param_value
        if abs(value - 700.0) < 1e-3:
            break
        time.sleep(0.3)
    assert value is not None and abs(value - 700.0) < 1e-3, f"vehicle WPNAV_SPEED = {value} after MAVProxy set"
    assert "Unable to find parameter" not in mp.text[mark:], mp.text[mark:]
    assert "Failed to set" not in mp.text[mark:], mp.text[mark:]
    mark = mp.mark()
    mp.send("param show WPNAV_SPEED")
    m = mp.expect(r"WPNAV_SPEED\s+(-?[0-9.]+)", 5, since=mark)
    assert abs(float(m.group(1)) - 700.0) < 1e-3, f"MAVProxy table shows {m.group(1)} after set"

    # Still flying at ~10 m in GUIDED.
    gp = obs.recv("GLOBAL_POSITION_INT", 3)
    assert gp.relative_alt >= 9000, f"relative_alt {gp.relative_alt} mm"

    # MAVProxy kept its telemetry log under --state-basedir/--aircraft.
    tlogs = list(mp_dir.glob("firedrone/logs/**/flight.tlog")) + list(mp_dir.glob("**/*.tlog"))
    assert tlogs, f"no tlog under {mp_dir}: {[str(p) for p in mp_dir.rglob('*')][:20]}"
    assert max(p.stat().st_size for p in tlogs) > 1000
