"""Profile file readers and writers: round trips in every format, tolerant parsing, clear errors."""

import numpy as np
import pytest

from rail_env.profiles import Profile, read_profile, s1002, uic60
from rail_env.units import from_si


@pytest.fixture(scope="module")
def wheel():
    return s1002()


@pytest.fixture(scope="module")
def rail():
    return uic60()


@pytest.mark.parametrize("suffix", [".prw", ".whl", ".txt", ".dat", ".csv"])
def test_wheel_round_trip(tmp_path, wheel, suffix):
    # written with 1e-7 mm resolution: the round trip is exact to 1e-10 m
    path = wheel.to_file(tmp_path / f"s1002{suffix}")
    back = Profile.from_file(path, kind="wheel")
    assert back.kind == "wheel" and back.y.size == wheel.y.size
    np.testing.assert_allclose(back.y, wheel.y, atol=1e-10)
    np.testing.assert_allclose(back.z, wheel.z, atol=1e-10)


@pytest.mark.parametrize("suffix", [".prr", ".ban", ".csv"])
def test_rail_round_trip(tmp_path, rail, suffix):
    back = Profile.from_file(rail.to_file(tmp_path / f"uic60{suffix}"))
    assert back.kind == "rail"
    np.testing.assert_allclose(back.z, rail.z, atol=1e-10)


def test_kind_from_suffix(tmp_path, wheel):
    assert Profile.from_file(wheel.to_file(tmp_path / "w.prw")).kind == "wheel"
    assert Profile.from_file(wheel.to_file(tmp_path / "w.whl")).kind == "wheel"


def _circle_rows(n=31, R=300.0, flip=False):
    y = np.linspace(-30.0, 30.0, n)
    z = np.sqrt(R ** 2 - y ** 2) - R  # a crown-like arc in mm, z up
    return y, (-z if flip else z)


def test_simpack_with_keywords_and_length_units(tmp_path):
    y, z = _circle_rows()
    body = "\n".join(f"  {a / 1000:.9f}  {b / 1000:.9f}" for a, b in zip(y, z))
    text = ("! measured rail\nheader.begin\n  version = 1\n  type = 0\nheader.end\nspline.begin\n"
            "  approx.smooth = 0.0\n  units.len.f = 1.\n  point.begin\n" + body + "\n  point.end\nspline.end\n")
    path = tmp_path / "m.prr"
    path.write_text(text)
    p = read_profile(path)
    np.testing.assert_allclose(from_si(p.z, "mm"), z, atol=1e-6)  # units.len.f = 1: file in metres
    assert p.curvature_y(0.0) == pytest.approx(1 / 0.3, rel=1e-3)


def test_miniprof_header_and_commas(tmp_path):
    y, z = _circle_rows()
    text = "MiniProf export\nDate: 2024-05-01\nY [mm], Z [mm], flags\n" + "\n".join(
        f"{a:.4f}, {b:.4f}, 0" for a, b in zip(y, z))
    path = tmp_path / "m.ban"
    path.write_text(text)
    p = read_profile(path)
    assert p.y.size == y.size
    np.testing.assert_allclose(from_si(p.y, "mm"), y, atol=1e-4)  # written with 4 decimals


def test_z_down_files_are_flipped(tmp_path):
    # a rail stored with z pointing down is detected (its crown would be the lowest interior point)
    y, z = _circle_rows(flip=True)
    path = tmp_path / "down.txt"
    path.write_text("\n".join(f"{a} {b}" for a, b in zip(y, z)))
    assert read_profile(path).z.max() == pytest.approx(0.0, abs=1e-12)  # flipped automatically
    assert read_profile(path, flip_z=False).z.min() == pytest.approx(0.0, abs=1e-12)  # forced as is
    m = read_profile(path, mirror=True)
    np.testing.assert_allclose(m.y, -read_profile(path).y[::-1])


@pytest.mark.parametrize(
    "name, text, message",
    [
        ("empty.txt", "# nothing here\nY Z\n", "no numeric data"),
        ("few.txt", "0 0\n1 0.1\n2 0.3\n", "too few points"),
        ("nan.txt", "0 0\n1 nan\n2 0.3\n3 0.5\n4 0.6\n", "non-finite"),
        ("fold.txt", "0 0\n1 0.1\n2 0.3\n1.5 0.5\n3 0.6\n", "folds back"),
        ("nobegin.prr", "header.begin\nheader.end\n0 0\n", "point.begin"),
        ("noend.prw", "point.begin\n0 0\n1 1\n", "point.end"),
        ("bad.xyz", "0 0\n", "unknown profile suffix"),
    ],
)
def test_malformed_files_raise_with_the_file_name(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as err:
        read_profile(path)
    assert name in str(err.value)


def test_binary_file_is_rejected(tmp_path):
    path = tmp_path / "native.whl"
    path.write_bytes(b"MP\x00\x01\x02" * 20)
    with pytest.raises(ValueError, match="binary"):
        read_profile(path)


def test_from_file_detects_orientation_and_metres(tmp_path):
    """`Profile.from_file` detects a z-down file as `read_profile` does, and a file written in
    metres from its extent (a UIC60 head spans ~72 mm, read as mm a metre file spans 0.07 mm):
    "auto" converts with a warning, "mm" raises naming the file, "m" reads it silently
    (issue #21)."""
    import warnings

    rail = uic60()
    down = tmp_path / "down.txt"
    np.savetxt(down, np.c_[rail.y * 1e3, -rail.z * 1e3])
    np.testing.assert_allclose(Profile.from_file(down).z, rail.z, atol=1e-9)
    metres = tmp_path / "metres.txt"
    np.savetxt(metres, np.c_[rail.y, rail.z])
    with pytest.warns(UserWarning, match="written in metres"):
        p = Profile.from_file(metres)
    np.testing.assert_allclose(p.y, rail.y, atol=1e-12)
    with pytest.raises(ValueError, match=r"metres\.txt.*units='m'"):
        Profile.from_file(metres, units="mm")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_allclose(read_profile(metres, units="m").y, rail.y, atol=1e-12)
    with pytest.raises(ValueError, match="units"):
        read_profile(metres, units="inch")
