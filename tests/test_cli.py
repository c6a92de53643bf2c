"""The ``rail-env`` command line: each shipped sub-command runs and writes what it promises.

Numbers checked against the library API they print (the physics is tested in the sub-packages).
"""

import re

import pytest

from rail_env.cli import COMMANDS, build_parser, main


def test_help_lists_every_available_command(capsys):
    parser = build_parser()
    assert main([]) == 2  # no command: help and the usage exit code
    out = capsys.readouterr().out
    for name, (mod, _) in COMMANDS.items():
        import importlib.util

        if importlib.util.find_spec(f"rail_env.commands.{mod}") is not None:
            assert name in out
    assert parser.prog == "rail-env"


def test_profiles_plot_writes_png(tmp_path):
    out = tmp_path / "profiles.png"
    assert main(["profiles", "--plot", str(out), "--y", "3"]) == 0
    assert out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_conicity_table_matches_library(capsys):
    # the printed 3 mm conicity equals equivalent_conicity() on the library's own table
    import numpy as np

    from rail_env.contact import contact_table, equivalent_conicity

    assert main(["conicity", "--amplitudes", "3"]) == 0
    out = capsys.readouterr().out
    m = re.search(r"amplitude\s+3\.0 mm: tan γe = ([0-9.]+)", out)
    assert m, out
    table = contact_table(np.linspace(-0.01, 0.01, 801))
    assert float(m.group(1)) == pytest.approx(equivalent_conicity(table, 0.003), abs=2e-3)


def test_bad_argument_is_reported_not_raised(capsys):
    assert main(["profiles", "--plot", "x.png", "--y", "nan"]) == 2
    assert "error" in capsys.readouterr().err


def test_quantities_take_units_and_one_default_unit_per_kind(capsys):
    """Issue #21: every flag with a unit takes a bare number in that unit (mm for all lengths) or a
    number with a unit of the same kind; another kind is refused by name."""
    from rail_env.units import argument, parse

    assert parse("3", "mm") == 3.0 and parse("3mm", "mm") == 3.0 and parse("0.003m", "mm") == pytest.approx(3.0)
    assert parse("250 um", "mm") == pytest.approx(0.25) and parse("300km/h", "km/h") == 300.0
    assert parse("100m/s", "km/h") == pytest.approx(360.0) and parse("20ms", "s") == pytest.approx(0.02)
    for bad, unit in (("3kg", "mm"), ("3mm", "km/h"), ("fast", "s")):
        with pytest.raises(ValueError, match=f"not a quantity in {unit}"):
            parse(bad, unit)
    assert argument("kN").__name__ == "quantity in kN"
    parser = build_parser()
    args = parser.parse_args(["profiles", "--plot", "p.png", "--y", "0.004m", "--gauge", "1.435m"])
    assert args.y == pytest.approx(4.0) and args.gauge == pytest.approx(1435.0)
    args = parser.parse_args(["simulate", "--speed", "100m/s", "--kick", "0.5cm", "--duration", "500ms"])
    assert (args.speed, args.kick, args.duration) == (pytest.approx(360.0), pytest.approx(5.0), pytest.approx(0.5))
    with pytest.raises(SystemExit):
        parser.parse_args(["simulate", "--speed", "3mm"])
    assert "quantity in km/h" in capsys.readouterr().err


def test_simulate_runs_the_elastic_models(capsys):
    assert main(["simulate", "--scenario", "centred", "--speed", "200", "--duration", "0.05",
                 "--wheelsets", "elastic"]) == 0
    out = capsys.readouterr().out
    assert "elastic wheelsets: largest wheel deformation" in out and "elastic track" not in out
    assert main(["simulate", "--scenario", "centred", "--speed", "200", "--duration", "0.05",
                 "--wheelsets", "elastic", "--track", "elastic"]) == 0
    out = capsys.readouterr().out
    assert "elastic wheelsets: largest wheel deformation" in out and "elastic track: largest rail deformation" in out


def test_warmup_runs_the_first_run_work(capsys):
    """`rail-env warmup` (make install runs it) goes through each stage and says so."""
    assert main(["warmup"]) == 0
    captured = capsys.readouterr()
    assert "warm-up done" in captured.out and "simulated" not in captured.out  # the demo's own print is kept quiet
    for stage in ("the demo", "the batched vector env", "simulate"):
        assert f"warm-up: {stage}" in captured.err
