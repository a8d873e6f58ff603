"""ArduPilot parameter files with the real MAVProxy: `param save` writes a .parm that the
vehicle takes back with `--defaults` (the name ArduPilot's SITL binary uses), to the same
values, and MAVProxy's `param load` of it into another vehicle sets nothing wrong."""

from __future__ import annotations

import re
import time

from test_mavproxy import start_mavproxy

CHANGED = {"RTL_ALT": 2500.0, "FLTMODE3": 5.0, "RC1_MIN": 988.0, "SIM_WIND_SPD": 3.5}


def _saved_table(path):
    table = {}
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, value = re.split(r"[ ,\t]+", line)
            table[name] = float(value)
    return table


def test_param_save_then_defaults_and_param_load_round_trip(sitl_factory, tmp_path):
    first = sitl_factory(label="first")
    mp, _ = start_mavproxy(first, tmp_path)
    saved = tmp_path / "saved.parm"
    try:
        mp.expect(r"Received (\d+) parameters", 90)
        for name, value in CHANGED.items():
            mp.send(f"param set {name} {value:g}")
        obs = first.tcp(source_system=254)
        obs.wait_heartbeat()
        for name, value in CHANGED.items():
            for _ in range(20):
                if abs(obs.read_param(name).param_value - value) < 1e-3:
                    break
                time.sleep(0.25)
            else:
                raise AssertionError(f"{name} never became {value}:\n{mp.text[-3000:]}")
        mark = mp.mark()
        mp.send(f"param save {saved}")
        m = mp.expect(r"Saved (\d+) parameters", 10, since=mark)
        n_saved = int(m.group(1))
    finally:
        mp.stop()
    table = _saved_table(saved)
    assert len(table) == n_saved > 300, (len(table), n_saved)
    print(f"MAVProxy saved {n_saved} parameters")

    # A fresh vehicle started with the file has every value of it.
    second = sitl_factory(label="second", extra_args=["--defaults", str(saved)])
    c = second.tcp()
    c.wait_heartbeat()
    for name in list(CHANGED) + ["FRAME_CLASS", "WPNAV_SPEED", "COMPASS_OFS_X"]:
        got = c.read_param(name).param_value
        assert abs(got - table[name]) <= 1e-6 * max(1.0, abs(table[name])), (name, got, table[name])
    assert "skipped" not in second.log_text(), second.log_text()

    # MAVProxy's `param load` into a vehicle with the defaults: no refusals, same values.
    third = sitl_factory(label="third")
    (tmp_path / "again").mkdir()
    mp, _ = start_mavproxy(third, tmp_path / "again")
    try:
        mp.expect(r"Received (\d+) parameters", 90)
        mark = mp.mark()
        mp.send(f"param load {saved}")
        m = mp.expect(r"Loaded (\d+) parameters from", 30, since=mark)
        assert int(m.group(1)) == n_saved
        c = third.tcp(source_system=254)
        c.wait_heartbeat()
        for name, value in CHANGED.items():
            for _ in range(20):
                got = c.read_param(name).param_value
                if abs(got - value) < 1e-3:
                    break
                time.sleep(0.25)
            else:
                raise AssertionError(f"{name} = {got} after param load, want {value}")
        out = mp.text[mark:]
        assert "Failed to set" not in out and "Unable to find" not in out, out[-3000:]
    finally:
        mp.stop()
