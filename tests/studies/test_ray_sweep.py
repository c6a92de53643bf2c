"""Parameter studies on local Ray (issue #20): a 2 × 2 critical-speed map whose driver is killed
halfway and resumed — every point computed exactly once, the result equal to the serial
computation, a failing point recorded — and ``rail-env sweep`` end to end.

Ray runs only in subprocesses inside a loopback-only network namespace (tests/ray_isolation.py).
"""

from __future__ import annotations

import csv
import json
import os
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tests.ray_isolation import needs_isolation, popen_python, run_python

pytestmark = [needs_isolation, pytest.mark.slow]
SCRIPT = Path(__file__).with_name("sweep_script.py")


def _wait_for_points(out: Path, n: int, proc, timeout: float = 420.0) -> None:
    t0 = time.monotonic()
    while len(list((out / "points").glob("*.json"))) < n:
        if proc.poll() is not None:
            raise AssertionError(f"the driver ended early ({proc.returncode}): {proc.stderr.read()[-3000:]}")
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"no {n} finished points after {timeout} s")
        time.sleep(0.2)


def test_killed_sweep_resumes_each_point_once_and_equals_serial(tmp_path):
    from tests.studies.sweep_script import GRID, RATE

    out, log = tmp_path / "study", tmp_path / "calls"
    log.mkdir()
    env = {"PYTHONPATH": os.pathsep.join(filter(None, [str(Path(__file__).parents[2]), os.environ.get("PYTHONPATH")]))}
    proc = popen_python([str(SCRIPT), str(out), str(log), "fresh"], env={**env, "RAIL_ENV_TEST_BLOCK": "1"})
    try:
        _wait_for_points(out, 2, proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the driver and its Ray die mid-sweep
        proc.wait(timeout=60)
    finished = sorted(p.name for p in (out / "points").glob("*.json"))
    assert len(finished) == 2 and not (out / "table.csv").exists()
    assert not list((out / "points").glob(".*"))  # no stray temporary file

    done = run_python([str(SCRIPT), str(out), str(log), "resume"], env=env, timeout=600)
    records = json.loads(done.stdout.strip().splitlines()[-1])
    calls = sorted(int(p.name.split("-")[0]) for p in log.iterdir())
    assert calls == [0, 1, 2, 3], f"each point computed exactly once, got {calls}"
    assert [(r["conicity"], r["yaw_damper"]) for r in records] == [(c, d) for c in GRID["conicity"]
                                                                   for d in GRID["yaw_damper"]]
    failed = [r for r in records if r["error"] is not None]
    assert len(failed) == 1 and failed[0]["conicity"] == 0.3 and failed[0]["yaw_damper"] == 0.0
    assert failed[0]["error"] == "StudyPointError: failing on purpose" and failed[0]["result"] is None

    from rail_env.studies import critical_speed_point

    for r in records:  # the serial computation, in this process: the same numbers
        if r["error"] is None:
            serial = critical_speed_point(conicity=r["conicity"], yaw_damper=r["yaw_damper"], rate_kmh_s=RATE)
            assert r["result"]["bound"] == serial["bound"]
            np.testing.assert_equal(r["result"]["critical_speed_kmh"], serial["critical_speed_kmh"])
    with open(out / "table.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4 and rows[2]["error"].startswith("StudyPointError")


def test_sweep_command_writes_table_and_map_and_resumes_without_recomputing(tmp_path):
    out = tmp_path / "map"
    args = ["-m", "rail_env.cli", "sweep", "--param", "yaw_damper=1e6:2e6:2", "--param", "conicity=0.2",
            "--rate", "-60", "--out", str(out), "--no-progress", "--num-cpus", "2"]
    first = run_python(args, timeout=600)
    assert "2 points, 0 failed" in first.stdout
    assert (out / "map.png").stat().st_size > 10_000
    with open(out / "table.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [float(r["yaw_damper"]) for r in rows] == [1e6, 2e6]
    speeds = [float(r["result.critical_speed_kmh"]) for r in rows]
    assert all(100.0 < s < 410.0 for s in speeds), speeds  # hunting stops inside the run-down
    stamps = {p.name: p.stat().st_mtime_ns for p in (out / "points").iterdir()}
    again = run_python(args, timeout=300, check=False)
    assert again.returncode == 2 and "--resume" in again.stderr  # an existing study is never overwritten
    resumed = run_python(args + ["--resume"], timeout=300)
    assert "2 points, 0 failed" in resumed.stdout
    assert {p.name: p.stat().st_mtime_ns for p in (out / "points").iterdir()} == stamps
