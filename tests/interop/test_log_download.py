"""DataFlash logs of the running vehicle, listed, downloaded and erased by MAVProxy's `log` module.

The vehicle (with `--record`) is flown by pymavlink: GUIDED, arm, take off to 3 m, LAND, and it
disarms on touchdown. Then, as an operator would:
- before the flight, `log list` hears "No logs" (LOG_ENTRY with num_logs 0);
- while armed, a LOG_REQUEST_LIST is refused with "Disarm for log download";
- after it, `log list` shows log 1, `log download 1` fetches it byte-identical to
  logs/00000001.BIN in the state folder (and the session folder's copy), and pymavlink's
  DFReader reads it: every message has its FMT, ATT, GPS and MODE are there and agree with
  the flight (GUIDED, then LAND; the top of the climb);
- `log erase`, then `log list` hears "No logs" again, and the files are gone.
"""

from __future__ import annotations

import time

import pytest
from pymavlink import DFReader, mavutil

from test_mavproxy import start_mavproxy

mavlink = mavutil.mavlink
ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED


def _set_mode(c, number: int):
    c.mav.set_mode_send(c.ts, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, number)
    c.recv("HEARTBEAT", 5, cond=lambda h: h.get_srcComponent() == 1 and h.custom_mode == number,
           what=f"HEARTBEAT in mode {number}")


def _fly_and_land(c) -> float:
    """GUIDED, arm, take off to 3 m, LAND until disarmed. Returns the highest altitude, m."""
    c.request_streams(10)
    c.recv("GLOBAL_POSITION_INT", 10, what="GLOBAL_POSITION_INT (requested at 10 Hz)")
    _set_mode(c, 4)
    c.command_long(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
    assert c.wait_ack(mavlink.MAV_CMD_COMPONENT_ARM_DISARM).result == mavlink.MAV_RESULT_ACCEPTED
    c.recv("HEARTBEAT", 5, cond=lambda h: h.get_srcComponent() == 1 and h.base_mode & ARMED,
           what="armed HEARTBEAT")
    # While armed the vehicle will not list its logs.
    c.mav.log_request_list_send(c.ts, c.tc, 0, 0xFFFF)
    refusal = c.recv("STATUSTEXT", 5, cond=lambda t: "log" in t.text.lower(), what="log refusal")
    assert refusal.text == "Disarm for log download"
    assert refusal.severity == mavlink.MAV_SEVERITY_ERROR
    c.command_long(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 3)
    assert c.wait_ack(mavlink.MAV_CMD_NAV_TAKEOFF).result == mavlink.MAV_RESULT_ACCEPTED
    top = c.recv("GLOBAL_POSITION_INT", 30, cond=lambda g: g.relative_alt >= 2500,
                 what="relative_alt >= 2.5 m after takeoff")
    highest = top.relative_alt / 1000
    _set_mode(c, 9)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        m = c.recv(("HEARTBEAT", "GLOBAL_POSITION_INT"), 5)
        if m.get_type() == "GLOBAL_POSITION_INT":
            highest = max(highest, m.relative_alt / 1000)
        elif m.get_srcComponent() == 1 and not m.base_mode & ARMED:
            return highest
    pytest.fail("not disarmed within 60 s of LAND", pytrace=False)


def _read_log(path):
    """Every message of the log, by type; and the formats it declares."""
    reader = DFReader.DFReader_binary(str(path), zero_time_base=True)
    seen: dict[str, list] = {}
    while True:
        m = reader.recv_match()
        if m is None:
            break
        seen.setdefault(m.get_type(), []).append(m)
    return seen, reader


@pytest.mark.sitl_speedup(3)
def test_mavproxy_lists_downloads_and_erases_the_flight_log(sitl_factory, tmp_path):
    session = tmp_path / "session"
    sitl = sitl_factory(extra_args=("--record", str(session)))
    logs = sitl.state_dir / "logs"
    c = sitl.udpout(source_system=254)
    c.wait_heartbeat(timeout=10)

    mp, _ = start_mavproxy(sitl, tmp_path)
    try:
        mp.expect(r"Detected vehicle \d+:1 on link 0", 20)
        mark = mp.mark()
        mp.send("log list")
        mp.expect(r"No logs", 10, since=mark)
        assert not logs.exists() or not any(logs.iterdir())

        highest = _fly_and_land(c)
        on_disk = logs / "00000001.BIN"
        assert on_disk.exists(), list(logs.iterdir()) if logs.exists() else "no logs folder"
        assert (logs / "LASTLOG.TXT").read_bytes() == b"1\r\n"

        mark = mp.mark()
        mp.send("log list")
        listed = mp.expect(r"Log 1  numLogs 1 lastLog 1 size (\d+)", 10, since=mark)
        assert int(listed.group(1)) > 10_000, listed.group(0)

        fetched = tmp_path / "fetched.bin"
        mark = mp.mark()
        mp.send(f"log download 1 {fetched}")
        done = mp.expect(r"Finished downloading \S+ \((\d+) bytes", 120, since=mark)
        # The download closed the log: the file no longer grows.
        assert fetched.read_bytes() == on_disk.read_bytes()
        assert int(done.group(1)) == on_disk.stat().st_size >= int(listed.group(1))
        assert (session / "logs" / "00000001.BIN").read_bytes() == on_disk.read_bytes()

        seen, reader = _read_log(fetched)
        declared = {f.name for f in reader.formats.values()}
        assert set(seen) <= declared | {"FMT"}, set(seen) - declared
        for kind in ("PARM", "ATT", "GPS", "IMU", "BARO", "CTUN", "MODE", "RCOU", "XKF1", "SIM"):
            assert seen.get(kind), f"no {kind} in the log; it has {sorted(seen)}"
        modes = [m.Mode for m in seen["MODE"]]
        assert modes[0] == 4 and modes[-1] == 9, modes
        assert len(seen["ATT"]) > 50
        gps_top = max(g.Alt for g in seen["GPS"]) - seen["GPS"][0].Alt
        assert abs(gps_top - highest) < 1.0, (gps_top, highest)

        mark = mp.mark()
        mp.send("log erase")
        time.sleep(1)
        mp.send("log list")
        mp.expect(r"No logs", 10, since=mark)
        assert not on_disk.exists()
        assert not (logs / "LASTLOG.TXT").exists()
    finally:
        mp.stop()
        print(f"--- MAVProxy output ---\n{mp.text[-6000:]}")


QGC_BIN = 90
QGC_CHUNK_BINS = 512


def _qgc_download(c, log_id: int, size: int) -> bytes:
    """QGroundControl's LogDownloadController: chunks of 512 × 90 bytes, each asked with
    LOG_REQUEST_DATA(ofs = chunk start, count = its bins × 90), a gap re-asked after 500 ms."""
    data = bytearray(size)
    chunk_len = QGC_CHUNK_BINS * QGC_BIN
    for start in range(0, size, chunk_len):
        end = min(start + chunk_len, size)
        bins = -(-(end - start) // QGC_BIN)
        got: set[int] = set()
        asked = 0
        while len(got) < bins:
            missing = min(set(range(bins)) - got)
            c.mav.log_request_data_send(c.ts, c.tc, log_id, start + missing * QGC_BIN,
                                        (bins - missing) * QGC_BIN)
            asked += 1
            assert asked < 20, f"chunk at {start}: {len(got)} of {bins} bins after {asked} requests"
            while len(got) < bins:
                m = c.recv("LOG_DATA", 0.5, fail=False)
                if m is None:
                    break
                assert m.id == log_id and m.ofs % QGC_BIN == 0, m
                if start <= m.ofs < end and m.count:
                    data[m.ofs:m.ofs + m.count] = bytes(m.data[:m.count])
                    got.add((m.ofs - start) // QGC_BIN)
    return bytes(data)


def _list(c) -> list:
    c.mav.log_request_list_send(c.ts, c.tc, 0, 0xFFFF)
    first = c.recv("LOG_ENTRY", 5, what="LOG_ENTRY")
    entries = [first]
    while len(entries) < first.num_logs:
        entries.append(c.recv("LOG_ENTRY", 2, what=f"LOG_ENTRY {len(entries) + 1}"))
    return entries


def test_qgc_style_download_of_two_logs_then_erase(sitl):
    logs = sitl.state_dir / "logs"
    c = sitl.tcp()
    c.wait_heartbeat(timeout=10)
    c.recv("GLOBAL_POSITION_INT", 10, what="GLOBAL_POSITION_INT")
    empty = _list(c)
    assert [(e.id, e.num_logs, e.last_log_num, e.size) for e in empty] == [(0, 0, 0, 0)]
    _set_mode(c, 4)
    # Two boots' worth of logs: arm, wait, disarm, then reboot and again.
    for _ in range(2):
        c.command_long(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        assert c.wait_ack(mavlink.MAV_CMD_COMPONENT_ARM_DISARM).result == mavlink.MAV_RESULT_ACCEPTED
        time.sleep(2)
        c.command_long(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0)
        assert c.wait_ack(mavlink.MAV_CMD_COMPONENT_ARM_DISARM).result == mavlink.MAV_RESULT_ACCEPTED
        c.command_long(mavlink.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 1)
        assert c.wait_ack(mavlink.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN).result == mavlink.MAV_RESULT_ACCEPTED
        c.recv("HEARTBEAT", 10, cond=lambda h: h.get_srcComponent() == 1)
        time.sleep(1)
        _set_mode(c, 4)
    entries = _list(c)
    assert [(e.id, e.num_logs, e.last_log_num) for e in entries] == [(1, 2, 2), (2, 2, 2)]
    for e in entries:
        on_disk = (logs / f"{e.id:08d}.BIN").read_bytes()
        assert e.size == len(on_disk) > 10_000
        assert e.time_utc > 1_700_000_000
        assert _qgc_download(c, e.id, e.size) == on_disk
    # LOG_ERASE is not acknowledged; QGC lists again at once.
    c.mav.log_erase_send(c.ts, c.tc)
    assert [(e.id, e.num_logs) for e in _list(c)] == [(0, 0)]
    assert sorted(p.name for p in logs.iterdir()) == []
