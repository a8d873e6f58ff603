"""A DataFlash log read by pymavlink's DFReader and mavlogdump.py.

The flight is flown through the library by tests/dataflash.rs (`cargo test`): it writes the log
and what the simulation said (expect.json) and runs tools/check-dataflash.py on them with this
Python; here the same log is read again and its launch and modes checked against the JSON.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from pymavlink import DFReader

from conftest import REPO_ROOT

RUST_TEST = "a_flight_with_a_shot_logs_what_the_simulation_did"


def test_dataflash_log_reads_back_in_pymavlink(tmp_path):
    env = dict(os.environ,
               FIREDRONE_DATAFLASH_ARTEFACT_DIR=str(tmp_path),
               FIREDRONE_INTEROP_PYTHON=sys.executable)
    run = subprocess.run(
        ["cargo", "test", "--locked", "--quiet", "--test", "dataflash", RUST_TEST, "--", "--exact"],
        cwd=REPO_ROOT, env=env, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-4000:]
    log, expect = tmp_path / "flight.bin", json.loads((tmp_path / "expect.json").read_text())

    reader = DFReader.DFReader_binary(str(log), zero_time_base=True)
    launches = []
    modes = []
    while True:
        m = reader.recv_match(type=["LNCH", "MODE"])
        if m is None:
            break
        (launches if m.get_type() == "LNCH" else modes).append(m)
    assert [(m.TimeUS, m.Mode) for m in modes] == [(r["TimeUS"], r["Mode"]) for r in expect["MODE"]]
    assert len(launches) == 1
    shot, want = launches[0], expect["LNCH"][0]
    assert (shot.TimeUS, shot.Rnd, shot.Out) == (want["TimeUS"], want["Rnd"], want["Out"])
    assert abs(shot.Miss - want["Miss"]) < 1e-5
    assert abs(shot.M0 - shot.M1 - 1.4) < 1e-5
    # Units from FMTU, as log viewers show them.
    assert reader.formats[reader.name_to_id["LNCH"]].get_unit("M0") == "kg"
    assert reader.formats[reader.name_to_id["GPS"]].get_unit("Alt") == "m"

    dump = subprocess.run([sys.executable, os.path.join(os.path.dirname(sys.executable), "mavlogdump.py"),
                           "--types", "LNCH", str(log)], capture_output=True, text=True, timeout=120)
    assert dump.returncode == 0, dump.stderr
    assert "LNCH {TimeUS : %d, Rnd : 1," % want["TimeUS"] in dump.stdout, dump.stdout
