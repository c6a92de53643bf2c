"""Driver of the kill-and-resume test (tests/studies/test_ray_sweep.py): a 2 × 2 critical-speed
map through `rail_env.studies.sweep`, with a point function that logs each completed computation
and, while RAIL_ENV_TEST_BLOCK is set, blocks on the points after the first two (so the test can
kill the driver with exactly two points finished). The point (0.3, 0) fails on purpose: a failing
point is recorded and the sweep goes on.

usage: python sweep_script.py OUT LOG fresh|resume
"""

from __future__ import annotations

import json
import os
import sys
import time
import uuid
from pathlib import Path

from rail_env.studies import StudyPointError, critical_speed_point, sweep

GRID = {"conicity": [0.1, 0.3], "yaw_damper": [0.0, 2e6]}
RATE = -40.0  #: km/h per s: a short run-down, 8 s simulated per point


def point(conicity: float, yaw_damper: float, *, log: str) -> dict:
    index = [(c, d) for c in GRID["conicity"] for d in GRID["yaw_damper"]].index((conicity, yaw_damper))
    if os.environ.get("RAIL_ENV_TEST_BLOCK") and index >= 2:
        while True:  # killed with the driver
            time.sleep(0.1)
    if (conicity, yaw_damper) == (0.3, 0.0):
        result = None
    else:
        result = critical_speed_point(conicity=conicity, yaw_damper=yaw_damper, rate_kmh_s=RATE)
    Path(log, f"{index}-{uuid.uuid4().hex}").write_text("done")
    if result is None:
        raise StudyPointError("failing on purpose")
    return result


def main() -> None:
    out, log, mode = sys.argv[1:4]
    import functools

    records = sweep(functools.partial(point, log=log), GRID, out=out, resume=mode == "resume", num_cpus=2,
                    progress=False)
    print(json.dumps(records))


if __name__ == "__main__":
    main()
