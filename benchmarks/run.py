"""Run every ``benchmarks/bench_*.py`` module and write ``benchmarks/results.md``.

Usage: ``python benchmarks/run.py [name ...]`` (names like ``contact`` select bench_contact.py;
``ray`` selects bench_ray.py, RLlib's sampling with 1 and 2 env runners, which needs the ``scale``
extra and a loopback-only network namespace for Ray, see tests/ray_isolation.py).
The table is printed and written atomically, so an interrupted run never leaves a broken file.
"""

from __future__ import annotations

import datetime
import importlib.util
import os
import platform
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from harness import Row  # noqa: E402


def _fmt_time(t: float) -> str:
    if t >= 1.0:
        return f"{t:.3f} s"
    if t >= 1e-3:
        return f"{t * 1e3:.3f} ms"
    return f"{t * 1e6:.2f} µs"


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main(argv: list[str]) -> int:
    selected = {f"bench_{a}" for a in argv}
    files = sorted(p for p in HERE.glob("bench_*.py") if not selected or p.stem in selected)
    sections = []
    for path in files:
        print(f"== {path.stem}", flush=True)
        rows: list[Row] = _load(path).run()
        lines = ["| case | median | min | max | budget / reference | ratio | note |",
                 "|---|---|---|---|---|---|---|"]
        for r in rows:
            ratio = f"{r.ratio:.3g}" if r.ratio is not None else ""
            lines.append(f"| {r.case} | {_fmt_time(r.median_s)} | {_fmt_time(r.min_s)} | "
                         f"{_fmt_time(r.max_s)} | {r.budget} | {ratio} | {r.note} |")
        table = "\n".join(lines)
        print(table, flush=True)
        sections.append(f"## {path.stem}\n\n{table}\n")
    header = (f"# Benchmark results\n\nWritten by `python benchmarks/run.py` on "
              f"{datetime.date.today().isoformat()}, {platform.processor() or platform.machine()}, "
              f"{os.cpu_count()} cores, Python {platform.python_version()}.\n\n")
    out = HERE / "results.md"
    previous = out.read_text() if out.exists() and selected else ""
    body = header + "\n".join(sections)
    if previous and selected:  # keep the sections of modules that were not rerun
        kept = [s for s in previous.split("\n## ")[1:] if s.split("\n", 1)[0] not in {p.stem for p in files}]
        body += "".join(f"\n## {s}" for s in kept)
    fd, tmp = tempfile.mkstemp(dir=HERE, suffix=".md.tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(body)
    os.replace(tmp, out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
