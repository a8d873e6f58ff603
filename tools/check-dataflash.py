#!/usr/bin/env python3
"""Reads a DataFlash log with pymavlink's DFReader and mavlogdump.py and checks it against what
the simulation said (tests/dataflash.rs writes both files).

Usage: check-dataflash.py LOG.bin EXPECT.json

EXPECT.json: {"counts": {TYPE: rows}, TYPE: [{field: value, ...}, ...], ...}. Each listed row
must be in the log with the same TimeUS and values (to float32 precision). Exit status 0 when
every check passes; the first failure is printed.
"""

import json
import math
import os
import subprocess
import sys

from pymavlink import DFReader

TOLERANCE = {"Lat": 1.5e-7, "Lng": 1.5e-7, "Alt": 0.006, "Miss": 1e-5}
DEFAULT_TOLERANCE = 1e-3


def fail(text):
    print("check-dataflash: " + text)
    sys.exit(1)


def read(path):
    """Every message by type, through DFReader (which stops at a type it has no FMT for)."""
    log = DFReader.DFReader_binary(path, zero_time_base=True)
    rows = {}
    while True:
        m = log.recv_msg()
        if m is None:
            break
        if m.get_type() == "BAD_DATA":
            fail("bad data: %s" % m)
        rows.setdefault(m.get_type(), []).append(m.to_dict())
    return log, rows


def close(a, b, field):
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    if field == "Yaw":
        return abs((a - b + 180.0) % 360.0 - 180.0) < DEFAULT_TOLERANCE
    return abs(a - b) <= TOLERANCE.get(field, DEFAULT_TOLERANCE * max(1.0, abs(b)))


def check_rows(rows, expect):
    for name, wanted in expect.items():
        if name == "counts":
            continue
        by_time = {}
        for r in rows.get(name, []):
            by_time.setdefault(r["TimeUS"], []).append(r)
        for w in wanted:
            found = by_time.get(w["TimeUS"], [])
            if not any(all(close(r[k], v, k) for k, v in w.items()) for r in found):
                fail("%s: no row like %s (at that time: %s)" % (name, w, found))


def check_mavlogdump(path, expect):
    """mavlogdump.py reads the whole log, and its JSON of the event rows agrees."""
    tool = os.path.join(os.path.dirname(sys.executable), "mavlogdump.py")
    out = subprocess.run([sys.executable, tool, "-q", path], capture_output=True, text=True)
    if out.returncode != 0 or "bad header" in out.stderr or "unknown msg" in out.stderr:
        fail("mavlogdump.py: %s %s" % (out.returncode, out.stderr[-2000:]))
    out = subprocess.run(
        [sys.executable, tool, "--format", "json", "--types", "MODE,LNCH", path],
        capture_output=True, text=True)
    if out.returncode != 0:
        fail("mavlogdump.py --format json: %s" % out.stderr[-2000:])
    dumped = {}
    for line in out.stdout.splitlines():
        line = line.strip()
        if line.startswith("{"):
            m = json.loads(line)
            dumped.setdefault(m["meta"]["type"], []).append(m["data"])
    for name in ("MODE", "LNCH"):
        if len(dumped.get(name, [])) != expect["counts"].get(name, 0):
            fail("mavlogdump %s rows: %s" % (name, dumped.get(name)))
    check_rows(dumped, {k: expect[k] for k in ("MODE", "LNCH") if k in expect})


def main():
    if len(sys.argv) != 3:
        fail(__doc__)
    path, expect_path = sys.argv[1], sys.argv[2]
    with open(expect_path) as f:
        expect = json.load(f)
    log, rows = read(path)
    counts = {k: len(v) for k, v in rows.items()}
    if counts != expect["counts"]:
        fail("row counts differ:\n DFReader %s\n expected %s" % (counts, expect["counts"]))
    # Every type written has a FMT row and units from its FMTU row.
    for name in counts:
        if name not in log.name_to_id:
            fail("%s has no FMT row" % name)
        fmt = log.formats[log.name_to_id[name]]
        if fmt.units is None:
            fail("%s has no FMTU units" % name)
    if log.formats[log.name_to_id["ATT"]].get_unit("Roll") != "deg":
        fail("ATT.Roll's unit is not deg")
    check_rows(rows, expect)
    check_mavlogdump(path, expect)
    for r in rows.get("GPS", []):
        if not (math.isfinite(r["Lat"]) and r["GWk"] > 2000):
            fail("GPS row without a position or GPS time: %s" % r)
    print("check-dataflash: %d rows of %d types read by DFReader and mavlogdump.py"
          % (sum(counts.values()), len(counts)))


if __name__ == "__main__":
    main()
