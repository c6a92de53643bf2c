"""The rigid coach with fast contact must not change while the step is rebuilt (issue #15):
its two reference runs against ``data/regression_fast.npz``, written by
``data/make_regression.py`` from the code before the rebuild (commit in the file).

The tolerance is 1e-9 (m, rad, relative for the power, amplitude and frequency): a flange-contact
limit cycle is chaotic enough that any change in the order of floating-point operations grows
far beyond it within the 6 s, so in practice this asks for the same bits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.mbs.data.make_regression import CASES, DECIMATE, run

REF = np.load(Path(__file__).parent / "data" / "regression_fast.npz")


@pytest.mark.parametrize("name,speed,duration", CASES, ids=[c[0] for c in CASES])
def test_fast_rigid_runs_unchanged(name, speed, duration):
    r = run(speed, duration)
    np.testing.assert_allclose(r.t[::DECIMATE], REF[f"{name}_t"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.wheelset_lateral[::DECIMATE], REF[f"{name}_lateral"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.wheelset_yaw[::DECIMATE], REF[f"{name}_yaw"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.total_frictional_power[::DECIMATE], REF[f"{name}_power"], rtol=1e-9, atol=1e-6)
    assert r.hunting_amplitude == pytest.approx(float(REF[f"{name}_amplitude"]), rel=1e-9)
    assert r.hunting_frequency == pytest.approx(float(REF[f"{name}_frequency"]), rel=1e-9)


def test_reference_runs_are_what_they_claim():
    """The reference itself: a limit cycle at 410 km/h (amplitude 7.4 mm, 5.9 Hz: the values in
    `rail_env.mbs.integrators`' docstring) and a decaying motion at 200 km/h."""
    assert float(REF["limit_cycle_410_amplitude"]) == pytest.approx(7.41e-3, rel=0.01)
    assert float(REF["limit_cycle_410_frequency"]) == pytest.approx(5.90, rel=0.01)
    y = REF["decay_200_lateral"][:, 0]
    t = REF["decay_200_t"]
    early = np.ptp(y[(t > 0.2) & (t < 1.2)])
    late = np.ptp(y[t > 2.0])
    assert late < 0.5 * early
