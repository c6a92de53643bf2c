"""wheelset_contact: load balance, free rolling, left/right symmetry of the centred wheelset,
the paper's centred-running frictional power density (§3.1, Fig. 13), signs at a lateral shift."""

import numpy as np
import pytest

from rail_env.contact import wheelset_contact
from rail_env.units import from_si


@pytest.fixture(scope="module")
def centred():
    return wheelset_contact(0.0, wheel_load=50e3, mu=0.3)


def test_centred_load_symmetry_and_free_rolling(centred):
    L, R = centred["left"], centred["right"]
    assert L.converged and R.converged
    for w in (L, R):
        # vertical load carried by the normal forces (the balance iterated on), tol 1e-4
        fz = sum(p.normal_force * np.cos(p.contact_angle) for p in w.patches)
        assert fz == pytest.approx(50e3, rel=2e-4)
        assert w.patches[0].normal.contact.sum() > 100  # a resolved patch at 0.75 mm
    # mirror symmetry: equal vertical and longitudinal forces, opposite lateral forces
    assert L.force[2] == pytest.approx(R.force[2], rel=1e-6)
    assert L.force[1] == pytest.approx(-R.force[1], rel=1e-3)
    assert L.pmax == pytest.approx(R.pmax, rel=1e-9)
    # free rolling: no net torque of the creep forces on the axle
    torque = sum(p.tangential.force[0] * p.geometry.rolling_radius for w in (L, R) for p in w.patches)
    assert abs(torque) < 1e-3 * 0.3 * 50e3 * 0.46


def test_centred_power_density_as_in_the_paper(centred):
    # paper §3.1/Fig. 13 (rigid wheelset and rails, 200 km/h, μ = 0.3): maximum P_F/A ≈ 13 W/mm²,
    # found in the slip zone at the rear of the patch; accepted band ±35 % (profile sampling,
    # grid and the paper's bilinear elements differ)
    p = centred["right"].patches[0]
    peak = from_si(p.tangential.power_density.max(), "W/mm2")
    assert 8.5 < peak < 17.5
    t = p.tangential
    x_slip = t.x[t.slip]
    assert x_slip.mean() < t.x[p.normal.contact].mean()  # slip at the trailing edge (x < 0)


def test_shift_to_the_left_loads_the_left_flange_side():
    r = wheelset_contact(0.003, wheel_load=50e3, mu=0.3)
    L, R = r["left"], r["right"]
    # y > 0: the left wheel rolls on the larger radius and steeper contact angle
    assert L.contact_angle > R.contact_angle
    assert L.patches[0].geometry.rolling_radius > R.patches[0].geometry.rolling_radius
    # larger radius → negative longitudinal creepage → forward creep force on the left wheel
    assert L.patches[0].creepage[0] < 0 < L.force[0]
    assert R.force[0] < 0
    assert L.force[0] == pytest.approx(-R.force[0], rel=0.05)  # free rolling


def test_bad_input():
    with pytest.raises(ValueError, match="mu"):
        wheelset_contact(0.0, mu=0.0)
    with pytest.raises(ValueError, match="wheel_load"):
        wheelset_contact(0.0, wheel_load=-1.0)
    with pytest.raises(ValueError, match="lateral_shift"):
        wheelset_contact(float("nan"))


def test_contact_command_and_figure(tmp_path, capsys):
    # `rail-env contact --y 3mm --plot FILE` prints the patches and writes a figure; lengths on the
    # command line are in mm (issue #21), with a unit accepted; a bare "0.003" is refused with the
    # hint that it looks like metres
    from rail_env.cli import main

    out = tmp_path / "contact.png"
    assert main(["contact", "--y", "3mm", "--plot", str(out)]) == 0
    text = capsys.readouterr().out
    assert "left" in text and "right" in text and "W/mm²" in text and "y = 3.00 mm" in text
    assert out.stat().st_size > 10_000
    assert main(["contact", "--y", "0.003"]) == 2
    assert "0.003m" in capsys.readouterr().err
    from rail_env.commands.contact import lateral_shift

    assert lateral_shift("3") == lateral_shift("3mm") == pytest.approx(lateral_shift("0.003m")) == pytest.approx(3.0)
    assert lateral_shift("-2.5") == -2.5 and lateral_shift("0") == 0.0
