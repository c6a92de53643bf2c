"""The on-disk cache (`rail_env._cache`, issue #21): entries keyed by their inputs and the code
that computes them, written atomically, verified on load, rebuilt with a warning naming the file
when corrupt — for the contact tables, the rail modes and the wheelset bases alike."""

from __future__ import annotations

import numpy as np
import pytest

from rail_env import _cache


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("RAIL_ENV_CACHE", str(tmp_path))
    return tmp_path


def test_entries_round_trip_and_are_keyed_by_their_inputs(cache):
    calls = []

    def build():
        calls.append(1)
        return {"a": np.arange(5.0), "s": 2.5}

    a = _cache.load_or_build("demo", {"x": 1.0, "arr": np.ones(3)}, build)
    b = _cache.load_or_build("demo", {"x": 1.0, "arr": np.ones(3)}, build)
    assert len(calls) == 1 and np.array_equal(a["a"], b["a"]) and float(b["s"]) == 2.5
    _cache.load_or_build("demo", {"x": 1.0, "arr": np.ones(3) * 2}, build)  # other bytes: other entry
    assert len(calls) == 2 and len(list(cache.glob("demo-*.npz"))) == 2
    assert not list(cache.glob("*.tmp*"))  # atomic: no temporary left


@pytest.mark.parametrize("damage", [b"garbage", None])
def test_a_corrupt_entry_is_rebuilt_with_a_warning_naming_it(cache, damage):
    build = lambda: {"a": np.arange(1000.0)}  # noqa: E731
    _cache.load_or_build("demo", {"x": 1}, build)
    (path,) = cache.glob("demo-*.npz")
    raw = path.read_bytes()
    # garbage (not a zip at all), or one flipped byte inside the array data (the zip's CRC or the
    # entry's checksum catches it)
    k = len(raw) // 2
    path.write_bytes(damage if damage is not None else raw[:k] + bytes([raw[k] ^ 0xFF]) + raw[k + 1:])
    with pytest.warns(RuntimeWarning, match=path.name):
        out = _cache.load_or_build("demo", {"x": 1}, build)
    assert np.array_equal(out["a"], np.arange(1000.0))
    assert np.array_equal(_cache._load(path)["a"], np.arange(1000.0))  # rewritten sound


def test_the_source_of_the_code_is_part_of_the_key():
    assert _cache.source_hash("contact") != _cache.source_hash("fem")
    assert _cache.source_hash("contact") == _cache.source_hash("contact")


def test_a_corrupt_rail_modes_cache_no_longer_breaks_the_api(cache):
    """Issue #21: a truncated rail_modes-*.npz raised BadZipFile without the file's name, for good."""
    from rail_env.fem.rail_modes import rail_modes
    from rail_env.fem.waveguide import rail_section
    from tests.fem.test_rail_modes import L_R, rail_like

    section = rail_section(rail_like(), element_size=0.012)
    first = rail_modes(section, ring_length=L_R, max_frequency=800.0, cache=True)
    (path,) = cache.glob("rail_modes-*.npz")
    path.write_bytes(path.read_bytes()[:100])
    with pytest.warns(RuntimeWarning, match="rail_modes-"):
        again = rail_modes(section, ring_length=L_R, max_frequency=800.0, cache=True)
    # (rebuilt: equal to the eigensolver tolerance; the near-rigid waves below 1 Hz to 1e-3 Hz)
    np.testing.assert_allclose(again.wave_frequencies, first.wave_frequencies, rtol=1e-5, atol=1e-3)


def test_first_time_work_is_announced_once_and_quiet_on_request(cache, capsys, monkeypatch):
    """Issue #21: a cache miss says what is built, that it happens once, where it is kept, and
    how long it took; a hit says nothing; RAIL_ENV_QUIET=1 silences it."""
    monkeypatch.delenv("RAIL_ENV_QUIET", raising=False)
    _cache.load_or_build("rail_modes", {"x": 3.0}, lambda: {"a": np.zeros(2)})
    err = capsys.readouterr().err
    assert "rail_env: building rail modes (first run only; cached in" in err and str(cache) in err
    assert "rail modes: done in" in err
    _cache.load_or_build("rail_modes", {"x": 3.0}, lambda: {"a": np.zeros(2)})
    assert capsys.readouterr().err == ""
    monkeypatch.setenv("RAIL_ENV_QUIET", "1")
    _cache.load_or_build("rail_modes", {"x": 4.0}, lambda: {"a": np.zeros(2)})
    assert capsys.readouterr().err == ""
