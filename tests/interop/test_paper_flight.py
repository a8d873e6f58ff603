"""tools/fly-paper-scenario end to end: it starts its own simulator with the paper scenario's
building (--scenario params/scenarios/paper.toml) at speedup 20, flies the whole scenario over
MAVLink with pymavlink, and must report the rocket through the window."""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path

from conftest import sitl_binary

REPO = Path(__file__).resolve().parents[2]
TOOL = REPO / "tools" / "fly-paper-scenario"
STEPS = [
    "heartbeat", "GUIDED", "arm", "take off to 32 m", "fly to the launch point",
    "face the target (270 deg)", "arm the launcher", "fire", "rocket through the window",
    "hold 5 s", "RTL", "landed and disarmed",
]


def test_fly_paper_scenario_through_the_window():
    t0 = time.monotonic()
    r = subprocess.run(
        [sys.executable, str(TOOL), "--speedup", "20", "--bin", str(sitl_binary())],
        capture_output=True, text=True, timeout=120, cwd=str(REPO),
    )
    wall = time.monotonic() - t0
    out = r.stdout
    assert r.returncode == 0, f"exit {r.returncode}\n{out}\n{r.stderr}"
    assert wall < 60, f"took {wall:.1f} s wall at speedup 20\n{out}"

    # Every step, in order, each ok, with its simulated time increasing.
    times = []
    for step in STEPS:
        m = re.search(r"^\[t=\s*([\d.]+) s\] ok   " + re.escape(step) + r"(?: |$)", out, re.M)
        assert m, f"step {step!r} not reported ok:\n{out}"
        times.append((m.start(), float(m.group(1))))
    assert times == sorted(times), f"steps out of order:\n{out}"
    assert " FAIL " not in out, out

    # The rocket: through the window, from both STATUSTEXT and LAUNCHER_STATUS.
    m = re.search(r"^  rocket +through the window, ([\d.]+) m from the window centre "
                  r"\(LAUNCHER_STATUS through_window=1, 0 left\)", out, re.M)
    assert m, out
    miss = float(m.group(1))
    # The paper scenario's window is 1.2 m x 1.0 m: through it means within 0.5 m vertically.
    assert 0.0 <= miss < 0.5, miss
    assert re.search(r'^  vehicle said +"Rocket 1: through the window, \d+\.\d+ m', out, re.M), out
    assert re.search(r"^result: PASS$", out, re.M), out

    # Simulated times that make sense for the paper's flight: the launch after the 90° turn
    # (about 20 s), the whole flight with the landing within 240 s.
    launch = float(re.search(r"^  launch at +t=([\d.]+) s", out, re.M).group(1))
    total = float(re.search(r"^  flight +([\d.]+) s simulated", out, re.M).group(1))
    assert 30.0 < launch < 120.0, launch
    assert launch + 5.0 + 20.0 < total < 240.0, (launch, total)
    hold = float(re.search(r"^  hold error \(max\) +([\d.]+) m", out, re.M).group(1))
    assert hold < 0.3, f"drifted {hold} m from the launch point while holding"
