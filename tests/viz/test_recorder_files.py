"""The rerun recorder's files (issue #21): a killed run leaves a readable partial recording and no
hidden file; a script that never calls close() still gets its recording; two recorders of one
process do not collide."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rerun")

from tests.viz.rrd import read_rrd  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def _script(path: Path, steps: int, close: bool, sleep: float) -> str:
    return textwrap.dedent(f"""
        import time, numpy as np
        from rail_env.viz import rerun as R
        R.FLUSH_EVERY = 0.0  # flush at every step (the default is every 2 s of wall time)
        rec = R.Recorder({str(path)!r})
        for k in range({steps}):
            rec.set_time(k * 0.01, step=k)
            rec.log_state(k * 0.01, wheelset_lateral=np.full(4, 1e-3 * k), contact_force=np.zeros((4, 2, 3)),
                          frictional_power=np.zeros((4, 2)), y_over_q=np.zeros((4, 2)))
        print("logged", flush=True)
        {"rec.close()" if close else "pass"}
        time.sleep({sleep})
    """)


def _run(code: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE, text=True)


def _lateral(path: Path) -> list:
    return [v for ent, rows in read_rrd(path).items() if "lateral" in ent for _, _, v in rows]


@pytest.mark.filterwarnings("ignore:RRD file has no footer")  # a killed writer wrote none: expected
def test_a_killed_run_leaves_a_readable_partial_recording(tmp_path):
    path = tmp_path / "run.rrd"
    p = _run(_script(path, 20, close=False, sleep=60))
    try:
        assert p.stdout.readline().strip() == "logged"
        time.sleep(0.5)
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    left = sorted(tmp_path.iterdir())
    assert not path.exists() and not [f for f in left if f.name.startswith(".")]
    (partial,) = left
    assert partial.name.endswith(".partial.rrd")
    assert len(_lateral(partial)) >= 19  # every flushed step is there


def test_a_script_without_close_still_writes_its_recording(tmp_path):
    path = tmp_path / "run.rrd"
    p = _run(_script(path, 5, close=False, sleep=0))
    assert p.wait(timeout=120) == 0
    assert [f.name for f in tmp_path.iterdir()] == ["run.rrd"]
    assert len(_lateral(path)) >= 5


def test_two_recorders_of_one_process_do_not_collide(tmp_path):
    from rail_env.viz.rerun import Recorder

    a, b = Recorder(tmp_path / "x.rrd"), Recorder(tmp_path / "x.rrd")
    assert a._tmp != b._tmp
    for r, value in ((a, 1e-3), (b, 2e-3)):
        r.set_time(0.0)
        r.log_state(0.0, wheelset_lateral=np.full(4, value), contact_force=np.zeros((4, 2, 3)),
                    frictional_power=np.zeros((4, 2)), y_over_q=np.zeros((4, 2)))
    a.close()
    b.close()
    assert [f.name for f in tmp_path.iterdir()] == ["x.rrd"]  # the last one closed holds the name
