"""Fixtures for the MAVLink interoperability suite (tests/interop).

Every test gets its own simulator process (`sitl` fixture, or `sitl_factory`
for several / special options), started with the command-line contract

    firedrone-sitl run --listen tcp:127.0.0.1:PORT_TCP --listen udp:127.0.0.1:PORT_UDP
                       --out udp:127.0.0.1:PORT_OUT --speedup S --state-dir DIR --wipe

Environment:
  FIREDRONE_SITL_BIN      simulator binary (default target/release/firedrone-sitl,
                          relative paths are taken from the repository root)
  FIREDRONE_SITL_SPEEDUP  speed-up for every test (default: 1, or the test's
                          `@pytest.mark.sitl_speedup(N)`); "max" is accepted
  FIREDRONE_INTEROP_TEST_TIMEOUT  per-test watchdog in seconds (default 300)
  FIREDRONE_INTEROP_WATCHDOG_FILE where a hung test's stack dump goes (tools/interop-test
                          sets it and prints the file if the run was killed)

Only loopback addresses are used.
"""

from __future__ import annotations

import contextlib
import ctypes
import faulthandler
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

# pymavlink and MAVProxy start in MAVLink 1 and switch when they hear MAVLink 2, as against a
# real vehicle: leave MAVLINK20 alone so that MAVLink 1 input is exercised too.

import pytest  # noqa: E402
from pymavlink import mavutil  # noqa: E402

mavlink = mavutil.mavlink

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_BIN = "target/release/firedrone-sitl"
READY_TIMEOUT_S = 15.0
STOP_GRACE_S = 5.0

# ArduCopter custom_mode numbers.
COPTER_MODES = {
    "STABILIZE": 0,
    "ALT_HOLD": 2,
    "AUTO": 3,
    "GUIDED": 4,
    "LOITER": 5,
    "RTL": 6,
    "LAND": 9,
    "BRAKE": 17,
}


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "sitl_speedup(value): default --speedup for this test's simulator"
    )


# --------------------------------------------------------------------------- ports


_handed_out: set[tuple[int, int]] = set()


def free_port(kind: int = socket.SOCK_STREAM) -> int:
    """A port on 127.0.0.1 that is free now (bind to port 0), never handed out twice."""
    for _ in range(50):
        with socket.socket(socket.AF_INET, kind) as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        if (kind, port) not in _handed_out:
            _handed_out.add((kind, port))
            return port
    raise RuntimeError("could not find a free port")


# --------------------------------------------------------------------------- binary


def sitl_binary() -> Path:
    raw = os.environ.get("FIREDRONE_SITL_BIN", DEFAULT_BIN)
    p = Path(raw)
    if not p.is_absolute():
        p = REPO_ROOT / p
    return p


def default_speedup(request) -> str:
    env = os.environ.get("FIREDRONE_SITL_SPEEDUP")
    if env:
        return env
    marker = request.node.get_closest_marker("sitl_speedup")
    if marker is not None and marker.args:
        return str(marker.args[0])
    return "1"


def _die_with_parent():
    """preexec_fn: the simulator gets SIGTERM if pytest dies (Linux only)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except Exception:
        pass


# --------------------------------------------------------------------------- client


class MavClient:
    """A pymavlink connection plus the waits a ground station does, each with a timeout.

    Every wait sends a GCS HEARTBEAT about once a second, as real ground stations do
    (a UDP vehicle only learns of a `udpout` client from what it sends).
    """

    def __init__(self, conn, name: str):
        self.conn = conn
        self.name = name
        self.mav = conn.mav
        self._last_gcs_hb = 0.0
        self.seen: dict[str, int] = {}

    # -- housekeeping
    def close(self):
        with contextlib.suppress(Exception):
            self.conn.close()

    def gcs_heartbeat(self, force: bool = False):
        now = time.monotonic()
        if force or now - self._last_gcs_hb >= 1.0:
            self._last_gcs_hb = now
            self.mav.heartbeat_send(
                mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0
            )

    @property
    def ts(self) -> int:
        return self.conn.target_system

    @property
    def tc(self) -> int:
        return self.conn.target_component

    def poll(self):
        """All messages waiting now (non-blocking)."""
        out = []
        while True:
            m = self.conn.recv_msg()
            if m is None:
                return out
            self._count(m)
            out.append(m)

    def _count(self, m):
        t = m.get_type()
        self.seen[t] = self.seen.get(t, 0) + 1

    def seen_summary(self) -> str:
        if not self.seen:
            return "nothing at all"
        return ", ".join(f"{k}x{v}" for k, v in sorted(self.seen.items()))

    # -- waits
    def recv(self, mtype, timeout: float, cond=None, what: str | None = None, fail=True):
        """Next message of type(s) `mtype` satisfying `cond`, within `timeout` s.

        On timeout: pytest.fail with the last matching-type message and what else came,
        or None when fail=False.
        """
        types = {mtype} if isinstance(mtype, str) else set(mtype)
        deadline = time.monotonic() + timeout
        last = None
        while True:
            self.gcs_heartbeat()
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            m = self.conn.recv_match(blocking=True, timeout=min(remaining, 0.2))
            if m is None:
                continue
            self._count(m)
            if m.get_type() not in types:
                continue
            last = m
            if cond is None or cond(m):
                return m
        if not fail:
            return None
        desc = what or f"{'/'.join(sorted(types))} matching the condition"
        pytest.fail(
            f"[{self.name}] no {desc} within {timeout:.1f} s; last {'/'.join(sorted(types))}: "
            f"{last.to_dict() if last is not None else 'never received'}; "
            f"received so far: {self.seen_summary()}",
            pytrace=False,
        )

    def wait_heartbeat(self, timeout: float = 10.0):
        hb = self.recv(
            "HEARTBEAT",
            timeout,
            cond=lambda m: m.get_srcComponent() == mavlink.MAV_COMP_ID_AUTOPILOT1
            and m.type != mavlink.MAV_TYPE_GCS,
            what="HEARTBEAT from an autopilot (component 1)",
        )
        # Like mavutil.wait_heartbeat: learn the target from it.
        self.conn.target_system = hb.get_srcSystem()
        self.conn.target_component = hb.get_srcComponent()
        return hb

    def command_long(self, command, *params, confirmation=0):
        p = list(params) + [0.0] * (7 - len(params))
        self.mav.command_long_send(self.ts, self.tc, command, confirmation, *p)

    def wait_ack(self, command, timeout: float = 5.0):
        return self.recv(
            "COMMAND_ACK",
            timeout,
            cond=lambda m: m.command == command,
            what=f"COMMAND_ACK for command {command}",
        )

    def set_message_interval(self, msg_id: int, hz: float):
        self.command_long(
            mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id, 1e6 / hz
        )

    def request_streams(self, hz: float = 10.0, ids=(30, 32, 33, 24, 74, 1)):
        """Ask for the usual telemetry, both the modern way and the legacy way."""
        for mid in ids:
            self.set_message_interval(mid, hz)
        self.mav.request_data_stream_send(
            self.ts, self.tc, mavlink.MAV_DATA_STREAM_ALL, int(hz), 1
        )

    def read_param(self, name: str, timeout: float = 5.0):
        self.mav.param_request_read_send(self.ts, self.tc, name.encode(), -1)
        return self.recv(
            "PARAM_VALUE",
            timeout,
            cond=lambda m: m.param_id == name,
            what=f"PARAM_VALUE for {name}",
        )


# --------------------------------------------------------------------------- simulator


class Sitl:
    def __init__(self, request, tmp_dir: Path, speedup: str, state_dir: Path | None,
                 wipe: bool, extra_out: int, label: str, extra_args=()):
        self.request = request
        self.tmp = tmp_dir
        self.speedup = speedup
        self.binary = sitl_binary()
        self.tcp_port = free_port(socket.SOCK_STREAM)
        self.udp_port = free_port(socket.SOCK_DGRAM)
        self.out_ports = [free_port(socket.SOCK_DGRAM) for _ in range(1 + extra_out)]
        self.out_port = self.out_ports[0]
        self.state_dir = state_dir or (tmp_dir / f"state-{label}")
        self.state_dir.mkdir(parents=True, exist_ok=True)
        self.stdout_path = tmp_dir / f"sitl-{label}.stdout.log"
        self.stderr_path = tmp_dir / f"sitl-{label}.stderr.log"
        self.wipe = wipe
        self.label = label
        self.extra_args = list(extra_args)
        self.proc: subprocess.Popen | None = None
        self.clients: list[MavClient] = []

    @property
    def argv(self) -> list[str]:
        argv = [
            str(self.binary), "run",
            "--listen", f"tcp:127.0.0.1:{self.tcp_port}",
            "--listen", f"udp:127.0.0.1:{self.udp_port}",
        ]
        for p in self.out_ports:
            argv += ["--out", f"udp:127.0.0.1:{p}"]
        argv += ["--speedup", str(self.speedup), "--state-dir", str(self.state_dir)]
        # No live video unless a test asks: a `--video udp:...` in extra_args still adds it.
        argv += ["--video", "none"]
        if self.wipe:
            argv.append("--wipe")
        return argv + self.extra_args

    def log_text(self, limit: int = 20000) -> str:
        parts = []
        for title, path in (("stderr", self.stderr_path), ("stdout", self.stdout_path)):
            try:
                data = path.read_text(errors="replace")
            except OSError:
                data = "<no file>"
            if len(data) > limit:
                data = f"... ({len(data) - limit} chars cut) ...\n" + data[-limit:]
            parts.append(f"--- simulator {title} ({path}) ---\n{data}")
        return "\n".join(parts)

    def start(self):
        if not self.binary.exists():
            pytest.fail(
                f"simulator binary {self.binary} does not exist: build it with "
                "`cargo build --release` or set FIREDRONE_SITL_BIN",
                pytrace=False,
            )
        with open(self.stdout_path, "wb") as out, open(self.stderr_path, "wb") as err:
            self.proc = subprocess.Popen(
                self.argv,
                stdin=subprocess.DEVNULL,
                stdout=out,
                stderr=err,
                cwd=str(REPO_ROOT),
                preexec_fn=_die_with_parent,
            )
        self._wait_ready()

    def _wait_ready(self):
        deadline = time.monotonic() + READY_TIMEOUT_S
        why = "no TCP connection"
        conn = None
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                pytest.fail(
                    f"simulator exited with code {self.proc.returncode} before sending a "
                    f"HEARTBEAT\ncommand: {' '.join(self.argv)}\n{self.log_text()}",
                    pytrace=False,
                )
            if conn is None:
                try:
                    with socket.create_connection(("127.0.0.1", self.tcp_port), timeout=0.5):
                        pass
                except OSError as e:
                    why = f"TCP connect to {self.tcp_port}: {e}"
                    time.sleep(0.1)
                    continue
                try:
                    conn = mavutil.mavlink_connection(
                        f"tcp:127.0.0.1:{self.tcp_port}", source_system=250, retries=1
                    )
                except Exception as e:  # noqa: BLE001
                    why = f"pymavlink connect: {e}"
                    conn = None
                    time.sleep(0.1)
                    continue
            m = conn.recv_match(type="HEARTBEAT", blocking=True, timeout=0.25)
            if m is not None:
                conn.close()
                return
            why = "connected over TCP, but no HEARTBEAT"
        if conn is not None:
            conn.close()
        pytest.fail(
            f"simulator not ready within {READY_TIMEOUT_S:.0f} s ({why})\n"
            f"command: {' '.join(self.argv)}\n{self.log_text()}",
            pytrace=False,
        )

    def stop(self):
        for c in self.clients:
            c.close()
        self.clients.clear()
        if self.proc is None or self.proc.poll() is not None:
            return
        self.proc.terminate()
        try:
            self.proc.wait(timeout=STOP_GRACE_S)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=STOP_GRACE_S)

    # -- clients
    def _client(self, url: str, name: str, source_system: int, **kw) -> MavClient:
        conn = mavutil.mavlink_connection(url, source_system=source_system,
                                          source_component=mavlink.MAV_COMP_ID_MISSIONPLANNER,
                                          **kw)
        c = MavClient(conn, name)
        self.clients.append(c)
        return c

    def tcp(self, source_system: int = 255) -> MavClient:
        return self._client(f"tcp:127.0.0.1:{self.tcp_port}", "tcp", source_system)

    def udpout(self, source_system: int = 255) -> MavClient:
        """Client that sends first, to the vehicle's --listen udp port."""
        c = self._client(f"udpout:127.0.0.1:{self.udp_port}", "udpout", source_system)
        c.gcs_heartbeat(force=True)
        return c

    def udpin(self, source_system: int = 255, index: int = 0) -> MavClient:
        """Client listening on an --out port, where the vehicle sends first."""
        return self._client(f"udpin:127.0.0.1:{self.out_ports[index]}", "udpin", source_system)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.failed:
        for s in getattr(item, "_firedrone_sitls", []):
            report.sections.append((f"firedrone-sitl [{s.label}] log", s.log_text()))
            report.sections.append((f"firedrone-sitl [{s.label}] command", " ".join(s.argv)))


class WatchdogTimeout(Exception):
    """A test ran past FIREDRONE_INTEROP_TEST_TIMEOUT."""


@pytest.fixture(autouse=True)
def _watchdog(request, tmp_path):
    """Bound every test: SIGALRM fails it after the limit (teardown still stops the
    simulator); if that cannot get through (stuck in C code), faulthandler dumps all
    stacks to FIREDRONE_INTEROP_WATCHDOG_FILE (default: in the test's tmp dir) and
    exits 60 s later."""
    limit = float(os.environ.get("FIREDRONE_INTEROP_TEST_TIMEOUT", "300"))

    def on_alarm(_sig, _frame):
        raise WatchdogTimeout(
            f"{request.node.nodeid} exceeded the {limit:.0f} s per-test watchdog "
            "(FIREDRONE_INTEROP_TEST_TIMEOUT)"
        )

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, limit)
    dump_path = os.environ.get("FIREDRONE_INTEROP_WATCHDOG_FILE") or str(tmp_path / "watchdog.txt")
    dump = open(dump_path, "a")
    dump.write(f"watchdog: {request.node.nodeid} was killed after {limit + 60:.0f} s\n")
    dump.flush()
    faulthandler.dump_traceback_later(limit + 60, exit=True, file=dump)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        faulthandler.cancel_dump_traceback_later()
        dump.close()
        if os.environ.get("FIREDRONE_INTEROP_WATCHDOG_FILE"):
            # Only a dump that killed the run should remain.
            with contextlib.suppress(OSError):
                os.unlink(dump_path)


@pytest.fixture
def sitl_factory(request, tmp_path):
    """sitl_factory(speedup=None, state_dir=None, wipe=True, extra_out=0, label=None,
    extra_args=())."""
    started: list[Sitl] = []
    request.node._firedrone_sitls = started

    def make(speedup=None, state_dir=None, wipe=True, extra_out=0, label=None, extra_args=()):
        s = Sitl(request, tmp_path, str(speedup or default_speedup(request)), state_dir, wipe,
                 extra_out, label or f"sitl{len(started)}", extra_args)
        started.append(s)
        s.start()
        return s

    yield make
    for s in reversed(started):
        s.stop()


@pytest.fixture
def sitl(sitl_factory) -> Sitl:
    return sitl_factory()


# --------------------------------------------------------------------------- geo helpers

EARTH_R = 6378137.0


def offset_latlon(lat_deg: float, lon_deg: float, north_m: float, east_m: float):
    dlat = math.degrees(north_m / EARTH_R)
    dlon = math.degrees(east_m / (EARTH_R * math.cos(math.radians(lat_deg))))
    return lat_deg + dlat, lon_deg + dlon


def horizontal_distance_m(lat1, lon1, lat2, lon2) -> float:
    n = math.radians(lat2 - lat1) * EARTH_R
    e = math.radians(lon2 - lon1) * EARTH_R * math.cos(math.radians((lat1 + lat2) / 2))
    return math.hypot(n, e)


@pytest.fixture
def geo():
    """offset_latlon / horizontal_distance_m for the tests (no helper module import)."""
    class _Geo:
        offset = staticmethod(offset_latlon)
        distance = staticmethod(horizontal_distance_m)
    return _Geo


@pytest.fixture
def copter_modes():
    return dict(COPTER_MODES)


if sys.platform != "linux":  # pragma: no cover
    pytest.exit("the interop suite runs on Linux only", returncode=2)
