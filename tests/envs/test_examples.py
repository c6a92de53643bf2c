"""The examples run as users run them and print the number they promise.

Over the plant test double (always) the checks are the bookkeeping ones (exact counts); with the
real dynamics of rail_env.mbs the gym.make example must show the passive coach hunting at
410 km/h with an amplitude at the flange (paper §3.2, Fig. 15: bends near ±6.5 mm, |y| < 7.5 mm).
"""

from __future__ import annotations

import re
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

from tests.envs.conftest import needs_dynamics

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def number(text, label):
    return float(re.search(rf"{label} (-?[\d.]+)", text).group(1))


def run_inprocess(name, capsys):
    runpy.run_path(str(EXAMPLES / name), run_name="__main__")
    return capsys.readouterr().out


def test_make_vec_example(double_plant, capsys):
    out = run_inprocess("hunting_make_vec.py", capsys)
    assert out.startswith("HuntingVectorEnv AutoresetMode.SAME_STEP")
    # 120 steps with a 50-step limit: every member truncates at 50 and 100, more only by
    # termination (the double derails once its oscillation exceeds 12 mm)
    assert number(out, "episodes ended") >= 32


def test_sb3_example(double_plant, capsys):
    out = run_inprocess("hunting_sb3.py", capsys)
    assert number(out, "timesteps learned") == 2048  # 2 rollouts of n_steps 128 × 8 envs


def test_make_example(double_plant, capsys):
    out = run_inprocess("hunting_make.py", capsys)
    assert number(out, "hunting amplitude after 1 s") >= 0.0


@needs_dynamics
def test_make_example_real_dynamics_hunts():
    out = subprocess.run([sys.executable, str(EXAMPLES / "hunting_make.py")], capture_output=True,
                         text=True, check=True).stdout
    assert 4.0 <= number(out, "hunting amplitude after 1 s") <= 9.0, out


def test_elastic_wheelsets_example_widens_the_limit_cycle(tmp_path):
    """The rigid/elastic example, shortened to 2.5 s: the elastic models' limit cycles are the
    wider (paper Fig. 15/16: rigid within ±7.5 mm, elastic to 10 mm; measured 7.4 mm rigid, 9.8 mm
    with elastic wheelsets on the simple track, 12.5 mm for the full elastic model, whose flange
    pushes the rail head out by up to 4.7 mm) and the figure is written."""
    fig = tmp_path / "phase.png"
    out = subprocess.run([sys.executable, str(EXAMPLES / "elastic_wheelsets.py"), str(fig), "--duration", "2.5"],
                         capture_output=True, text=True, check=True).stdout
    rigid = float(re.search(r"rigid: amplitude ([\d.]+)", out).group(1))
    wheelsets = float(re.search(r"elastic wheelsets: amplitude ([\d.]+)", out).group(1))
    elastic = float(re.search(r"elastic: amplitude ([\d.]+)", out).group(1))
    assert 5.0 < rigid < 9.0 and wheelsets > 1.15 * rigid and elastic > 1.15 * wheelsets, out
    assert "rail under the wheel" in out
    assert fig.stat().st_size > 10_000
