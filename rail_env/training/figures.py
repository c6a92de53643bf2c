"""Figures of a run and of an evaluation: the learning curve and the controller comparison.

matplotlib is imported only when a figure is drawn (Agg backend); figures are written atomically
(``rail_env.training.files``).
"""

from __future__ import annotations

from pathlib import Path

from rail_env.training.evaluation import FLANGE_LATERAL
from rail_env.viz._figure import pyplot, save_figure


def learning_curve_figure(run_dir: Path, path: Path, reference_returns: dict | None = None) -> Path:
    """Evaluation return (``eval/evaluations.npz``) and training episode return
    (``progress.csv``, rollout/ep_rew_mean) against env steps; horizontal lines for
    ``reference_returns`` {name: return} (e.g. the baselines from
    :func:`rail_env.training.evaluate`)."""
    import csv

    plt = pyplot()
    import numpy as np

    run_dir = Path(run_dir)
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    prog = run_dir / "progress.csv"
    if prog.exists():
        with open(prog) as fh:
            rows = [r for r in csv.DictReader(fh) if r.get("rollout/ep_rew_mean")]
        if rows:
            ax.plot([float(r["time/total_timesteps"]) for r in rows],
                    [float(r["rollout/ep_rew_mean"]) for r in rows], lw=1, alpha=0.7,
                    label="training episodes (stochastic)")
    ev = run_dir / "eval" / "evaluations.npz"
    if ev.exists():
        data = np.load(ev)
        ax.plot(data["timesteps"], data["results"].mean(axis=1), "o-", ms=3,
                label="evaluation, held-out seed (deterministic)")
    for k, (name, value) in enumerate((reference_returns or {}).items()):
        ax.axhline(value, ls="--", lw=1, color=f"C{k + 2}", label=name)
    ax.set_xlabel("environment steps")
    ax.set_ylabel("episode return (5 s)")
    ax.set_yscale("symlog", linthresh=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("RailEnv/Hunting-v0, 410 km/h: learning curve")
    return save_figure(fig, path, dpi=120, tight=False)  # atomic; closes the figure


def comparison_figure(rows, path: Path) -> Path:
    """Wheelset-0 lateral displacement and total frictional power of episode 0 per controller
    (rows from :func:`rail_env.training.evaluate` with ``trace=True``)."""
    plt = pyplot()

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True, constrained_layout=True)
    for r in rows:
        a1.plot(r["t"], r["y0"] * 1e3, lw=1, label=r["name"])
        a2.plot(r["t"], r["power0"] / 1e3, lw=1, label=r["name"])
    for s in (1, -1):
        a1.axhline(s * FLANGE_LATERAL * 1e3, color="k", ls=":", lw=0.8)
    a1.set_ylabel("wheelset 0 lateral [mm]")
    a2.set_ylabel("frictional power [kW]")
    a2.set_xlabel("time [s]")
    a2.set_yscale("log")
    a1.legend(fontsize=8, ncol=2)
    a1.set_title("held-out episode 0: dotted = flange-root contact")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    return save_figure(fig, path, dpi=120, tight=False)  # atomic; closes the figure
