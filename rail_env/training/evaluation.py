"""Held-out evaluation of controllers: the metrics, their table and a rerun recording.

:func:`evaluate` runs every controller on the same batch of held-out episodes (seeds from
EVAL_SEED_OFFSET on, never used in training) and measures wheelset lateral displacement, flange
contact, frictional power, Y/Q, derailments and return; :func:`format_table` prints them as
markdown; :func:`record` writes one episode as a rerun recording.
"""

from __future__ import annotations

from pathlib import Path

from rail_env.training.config import ENV_ID, EVAL_SEED_OFFSET
from rail_env.training.controllers import PASSIVE_COACH

#: lateral wheelset displacement [m] beyond which a wheel runs on its flange: on S1002/UIC60 1:40
#: the contact point jumps from the tread (contact angle 0.13 rad) to the flange root (0.30 rad)
#: at 5.04 mm, and onto the flange proper (1.22 rad, 70°) at 6.7 mm (rail_env.contact BranchTable
#: of the default model; tests/test_training.py checks the jump); rounded down to 0.1 mm
FLANGE_LATERAL = 5.0e-3


def _merge(env_kwargs: dict, overrides: dict) -> dict:
    out = dict(env_kwargs)
    for k, v in overrides.items():
        out[k] = {**out.get(k, {}), **v} if k == "model_options" and isinstance(v, dict) else v
    return out


def evaluate(controllers, *, env_kwargs: dict | None = None, n_episodes: int = 8,
             seed: int = EVAL_SEED_OFFSET + 12345, steps: int = 500, trace: bool = False):
    """Run every controller on the same ``n_episodes`` held-out episodes (one batch, reset with
    ``seed``: the same speeds, friction and initial kicks for all) for ``steps`` control steps.

    Returns one dict per controller: ``name``, ``rms_lateral`` [m] (wheelset lateral displacement,
    all wheelsets and steps), ``flange_share`` (share of member-steps with any wheelset beyond
    FLANGE_LATERAL), ``mean_power`` / ``max_power`` [W] (total frictional power of the 8
    contacts), ``max_y_over_q``, ``derailments`` (episodes ending in derailment or divergence),
    ``return`` (mean undiscounted episode reward); with ``trace`` also ``t`` (steps,) [s],
    ``y0`` (steps,) [m] lateral of wheelset 0 and ``power0`` (steps,) [W], of episode 0.
    An episode that terminates early contributes its steps up to the end.
    """
    import gymnasium as gym
    import numpy as np

    from rail_env.envs.registration import register_envs

    register_envs()
    rows = []
    for ctl in controllers:
        kwargs = _merge(env_kwargs or {}, ctl.env_overrides)
        kwargs.pop("max_episode_steps", None)  # the evaluation runs `steps` steps
        env = gym.make_vec(ENV_ID, num_envs=n_episodes, max_episode_steps=None, **kwargs)
        obs, info = env.reset(seed=seed)
        ctl.reset()
        alive = np.ones(n_episodes, bool)
        ret = np.zeros(n_episodes)
        failed = np.zeros(n_episodes, bool)
        sq = n_alive = flange = 0.0
        p_sum, p_max, yq_max = 0.0, 0.0, 0.0
        t, y0, p0 = [], [], []
        for k in range(steps):
            obs, reward, term, _, info = env.step(ctl.act(obs))
            a = alive
            y = info["wheelset_lateral"][a]
            p = info["total_frictional_power"][a]
            ret[a] += reward[a]
            sq += float(np.sum(y**2))
            n_alive += a.sum()
            flange += float(np.sum(np.abs(y).max(axis=1) >= FLANGE_LATERAL))
            p_sum += float(p.sum())
            p_max = max(p_max, float(p.max(initial=0.0)))
            yq_max = max(yq_max, float(np.abs(info["y_over_q"][a]).max(initial=0.0)))
            if trace:
                t.append((k + 1) / env.config.control_hz)
                y0.append(info["wheelset_lateral"][0, 0] if alive[0] else np.nan)
                p0.append(info["total_frictional_power"][0] if alive[0] else np.nan)
            failed |= term & alive
            alive = alive & ~term
        env.close()
        row = {"name": ctl.name, "rms_lateral": float(np.sqrt(sq / (4 * n_alive))),
               "flange_share": flange / n_alive, "mean_power": p_sum / n_alive, "max_power": p_max,
               "max_y_over_q": yq_max, "derailments": int(failed.sum()), "episodes": n_episodes,
               "return": float(ret.mean())}
        if trace:
            row.update(t=np.array(t), y0=np.array(y0), power0=np.array(p0))
        rows.append(row)
    return rows


def format_table(rows, reference: str | None = None) -> str:
    """The evaluation rows as a markdown table (mm, kW); mean-power change against the row named
    ``reference`` (default: the passive coach, i.e. zero action without yaw dampers)."""
    reference = PASSIVE_COACH if reference is None else reference
    ref = next((r["mean_power"] for r in rows if r["name"] == reference), None)
    head = ("| controller | rms lateral [mm] | flange contact [%] | mean P [kW] | max P [kW] | "
            "max Y/Q | derailments | return |" + (" ΔP vs passive coach |" if ref else ""))
    lines = [head, "|" + "---|" * (8 + bool(ref))]
    for r in rows:
        cells = [r["name"], f"{r['rms_lateral'] * 1e3:.2f}", f"{100 * r['flange_share']:.1f}",
                 f"{r['mean_power'] / 1e3:.1f}", f"{r['max_power'] / 1e3:.1f}",
                 f"{r['max_y_over_q']:.2f}", f"{r['derailments']}/{r['episodes']}",
                 f"{r['return']:.1f}"]
        if ref:
            cells.append(f"{100 * (r['mean_power'] / ref - 1):+.0f} %")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def record(controller, path: Path, *, env_kwargs: dict | None = None, seed: int = EVAL_SEED_OFFSET,
           steps: int = 500) -> Path:
    """One episode of ``controller`` (single env, reset with ``seed``) as a rerun recording."""
    import gymnasium as gym

    from rail_env.envs.registration import register_envs
    from rail_env.viz.recording import RerunRecorder

    register_envs()
    kwargs = _merge(env_kwargs or {}, controller.env_overrides)
    kwargs.pop("max_episode_steps", None)
    env = RerunRecorder(gym.make(ENV_ID, max_episode_steps=steps, **kwargs), Path(path))
    obs, _ = env.reset(seed=seed)
    controller.reset()
    for _ in range(steps):
        obs, _, term, trunc, _ = env.step(controller.act(obs[None, :])[0])
        if term or trunc:
            break
    env.close()
    return Path(path)
