"""The parts of rail_env.studies that need no Ray: grids, the study files, resuming a finished
study, the table and the map figure, and the stability map's parameter checks."""

from __future__ import annotations

import csv
import json
import math

import pytest

from rail_env.studies import critical_speed_map, grid_points, map_figure, sweep, write_table
from rail_env.studies.runner import point_key
from rail_env.studies.stability import check_map_parameters, critical_speed_point


def square(x, y):
    return {"z": x * x + y}


def test_grid_points_are_the_product_first_name_slowest():
    pts = grid_points({"a": [1, 2], "b": (10, 20, 30), "c": 0.5})
    assert len(pts) == 6 and pts[0] == {"a": 1, "b": 10, "c": 0.5} and pts[1] == {"a": 1, "b": 20, "c": 0.5}
    assert pts[-1] == {"a": 2, "b": 30, "c": 0.5}
    assert point_key({"a": 1, "b": 2}) == point_key({"b": 2, "a": 1})


@pytest.mark.parametrize("grid, match", [({}, "non-empty"), ({"a": []}, "at least one"),
                                         ({"result": [1]}, "reserved"), ({"a b": [1]}, "identifiers"),
                                         ({"a": [1, 1]}, "repeat"), ({"a": [object()]}, "numbers")])
def test_bad_grids_are_refused_by_name(grid, match):
    with pytest.raises(ValueError, match=match):
        grid_points(grid)


def test_finished_study_resumes_from_its_files_without_ray(tmp_path, monkeypatch):
    """All points on disk: the resume computes nothing (no Ray start) and returns them in grid
    order; another function or grid in the same directory is refused."""
    import rail_env._ray

    grid = {"x": [1.0, 2.0], "y": [0.0]}
    out = tmp_path / "s"
    (out / "points").mkdir(parents=True)
    (out / "study.json").write_text(json.dumps({"function": f"{__name__}.square", "grid": grid}))
    for p in grid_points(grid):
        rec = {"parameters": p, "result": square(**p), "error": None, "seconds": 0.1}
        (out / "points" / f"{point_key(p)}.json").write_text(json.dumps(rec))
    monkeypatch.setattr(rail_env._ray, "init", lambda *a, **k: pytest.fail("Ray started for a finished study"))
    records = sweep(square, grid, out=out, resume=True, progress=False)
    assert [r["result"]["z"] for r in records] == [1.0, 4.0] and [r["x"] for r in records] == [1.0, 2.0]
    with open(out / "table.csv") as fh:
        assert [row["result.z"] for row in csv.DictReader(fh)] == ["1.0", "4.0"]
    with pytest.raises(FileExistsError, match="resume"):
        sweep(square, grid, out=out, progress=False)
    with pytest.raises(ValueError, match="another study"):
        sweep(square, {"x": [1.0, 3.0], "y": [0.0]}, out=out, resume=True, progress=False)
    with pytest.raises(ValueError, match="another study"):
        sweep(lambda x, y: x, grid, out=out, resume=True, progress=False)


def test_table_spreads_dict_results_and_keeps_failures(tmp_path):
    recs = [{"a": 1, "result": {"v": 1.5, "w": None}, "error": None, "seconds": 1.0},
            {"a": 2, "result": None, "error": "RuntimeError: x", "seconds": 0.5},
            {"a": 3, "result": {"v": math.nan, "w": "below_end"}, "error": None, "seconds": 1.0}]
    with open(write_table(recs, tmp_path / "t.csv")) as fh:
        rows = list(csv.DictReader(fh))
    assert rows[0]["result.v"] == "1.5" and rows[1]["error"] == "RuntimeError: x" and rows[2]["result.v"] == "nan"


def test_map_parameters_are_checked_before_any_work():
    check_map_parameters(["conicity", "yaw_damper", "mu", "k_primary_x"])
    with pytest.raises(ValueError, match="unknown parameters \\['speed_kmh'\\]"):
        critical_speed_map({"speed_kmh": [200, 300]})
    with pytest.raises(ValueError, match="options: unknown"):
        critical_speed_map({"mu": [0.2]}, duration=3)
    with pytest.raises(ValueError, match="conicity"):
        critical_speed_point(conicity=0.9)
    with pytest.raises(ValueError, match="yaw_damper"):
        critical_speed_point(yaw_damper=-1.0)
    with pytest.raises(ValueError, match="model"):
        critical_speed_map({"mu": [0.2]}, model="flexible")
    with pytest.raises(NotImplementedError, match="elastic"):
        critical_speed_map({"mu": [0.2]}, model="elastic")


def test_map_figure_draws_one_and_two_parameters(tmp_path):
    two = [{"conicity": c, "yaw_damper": d, "result": {"critical_speed_kmh": 200 + 100 * c + d / 1e5,
                                                       "bound": "below_end" if d == 0 else None},
            "error": "StudyPointError: diverged" if (c, d) == (0.3, 1e6) else None, "seconds": 1.0}
           for c in (0.1, 0.2, 0.3) for d in (0.0, 1e6)]
    assert map_figure(two, tmp_path / "two.png").stat().st_size > 10_000
    one = [r for r in two if r["yaw_damper"] == 1e6]
    assert map_figure(one, tmp_path / "one.png", x="conicity").stat().st_size > 5_000
    with pytest.raises(ValueError, match="not a parameter"):
        map_figure(two, tmp_path / "bad.png", x="mu")
