"""Regenerate ``regression_fast.npz``: the rigid coach with fast contact on its two reference runs
(issue #15, "must not change"), written by the code as it was before the step was rebuilt.

    python tests/mbs/data/make_regression.py

Run it only when the physics of the fast model changes on purpose, and say so in the commit: the
file is what `tests/mbs/test_regression.py` holds every later version to (1e-9).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

#: (name, speed [km/h], duration [s]): the 410 km/h flange-contact limit cycle and the decay of
#: the same kick at 200 km/h (the passive coach without yaw dampers, `simulate`'s defaults)
CASES = (("limit_cycle_410", 410.0, 6.0), ("decay_200", 200.0, 3.0))
#: every DECIMATE-th output sample (1 ms) is kept
DECIMATE = 5


def run(speed_kmh: float, duration: float):
    from rail_env import simulate

    return simulate("hunting", speed_kmh=speed_kmh, duration=duration)


def main() -> None:
    out = {}
    for name, speed, duration in CASES:
        r = run(speed, duration)
        out[f"{name}_t"] = r.t[::DECIMATE]
        out[f"{name}_lateral"] = r.wheelset_lateral[::DECIMATE]
        out[f"{name}_yaw"] = r.wheelset_yaw[::DECIMATE]
        out[f"{name}_power"] = r.total_frictional_power[::DECIMATE]
        out[f"{name}_amplitude"] = np.array(r.hunting_amplitude)
        out[f"{name}_frequency"] = np.array(r.hunting_frequency)
        print(f"{name}: amplitude {r.hunting_amplitude * 1e3:.4f} mm, frequency {r.hunting_frequency:.4f} Hz")
    here = Path(__file__).parent
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                         cwd=here).stdout.strip()
    out["source_commit"] = np.array(rev)
    tmp = here / "regression_fast.tmp.npz"
    np.savez_compressed(tmp, **out)
    tmp.replace(here / "regression_fast.npz")


if __name__ == "__main__":
    main()
