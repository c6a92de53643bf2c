"""RLlib configuration for rail_env's environments: PPO on RLlib's new API stack (RLModule, Learner,
EnvRunner, ConnectorV2), trained with :func:`train`.

The env runners build the env with ``gym.make_vec(env_id, num_envs=N,
vectorization_mode=VECTOR_ENTRY_POINT, **env_config)``, i.e. the registered ``vector_entry_point``
(``rail_env.envs.vector:HuntingVectorEnv`` for RailEnv/Hunting-v0): N coaches in one numba batch
per env runner, no SyncVectorEnv in between (RLlib only adds its ``DictInfoToList`` wrapper on
top). Several env runners are Ray actors sampling in parallel; the learner runs in the driver
(``num_learners=0``), on the CPU, with one torch thread.

``train`` starts Ray through :func:`rail_env._ray.init` (embedded on one machine, a cluster with
``address``), runs the iterations, prints env steps, episode return and env steps/s per iteration
and saves the algorithm to ``out/checkpoint`` (restore with ``Algorithm.from_checkpoint``).

Ray (the ``scale`` extra: ray[tune] plus RLlib's run-time needs) and torch are imported inside the
functions, so ``import rail_env.training`` works without them.
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from rail_env._validation import in_range, integer, positive

#: the default env; the "module:" prefix makes ``gym.make_vec`` import rail_env (and so register
#: the ids) in every env runner process, which has not imported rail_env itself
ENV_ID = "rail_env:RailEnv/Hunting-v0"
#: ``gymnasium.vector.AutoresetMode.NEXT_STEP.value``, as a string so that the config stays plain
NEXT_STEP = "NextStep"
#: name of the checkpoint directory inside ``out``
CHECKPOINT = "checkpoint"
#: default rollout per coach and iteration (SB3's n_steps in rail_env.training): 1.28 s of track
STEPS_PER_ENV = 128
#: default minibatch (SB3's batch_size in rail_env.training)
MINIBATCH = 512
#: the single module of a single-agent algorithm (``ray.rllib.core.DEFAULT_MODULE_ID``)
MODULE_ID = "default_policy"


def env_config_with_next_step(env_config: Mapping | None) -> dict:
    """``env_config`` (the env's keyword arguments) with ``autoreset_mode="NextStep"``.

    RLlib's SingleAgentEnvRunner assumes gymnasium's NEXT_STEP autoreset: it closes an episode with
    the observation returned by the step that ended it, takes the observation of the following
    step as the new episode's reset observation (dropping that step's reward) and never reads
    ``info["final_obs"]``. HuntingVectorEnv defaults to SAME_STEP (what SB3 wants), where the
    ending step already returns the new episode's first observation: under RLlib every episode
    would end on the wrong observation (a wrong bootstrap value at truncation) and the next one
    start a step late, its first transition lost. So NEXT_STEP is forced here; any other mode is
    refused. ``num_envs`` is refused too: RLlib passes it itself (``num_envs_per_env_runner``).
    """
    if env_config is None:
        env_config = {}
    if not isinstance(env_config, Mapping):
        raise ValueError(f"env_config: expected a dict of env keyword arguments or None, "
                         f"got {type(env_config).__name__}")
    out = dict(env_config)
    if "num_envs" in out:
        raise ValueError("env_config: must not contain 'num_envs' (RLlib passes it; set "
                         "num_envs_per_env_runner instead)")
    mode = out.get("autoreset_mode", NEXT_STEP)
    mode = getattr(mode, "value", mode)  # AutoresetMode.NEXT_STEP -> "NextStep"
    if mode != NEXT_STEP:
        raise ValueError(f"env_config['autoreset_mode']: RLlib's env runners need {NEXT_STEP!r} "
                         f"(gymnasium's NEXT_STEP autoreset), got {env_config['autoreset_mode']!r}")
    out["autoreset_mode"] = NEXT_STEP
    # PPO reads none of the per-wheel diagnostics, and each runner ships every step's info to the
    # driver: the minimal info made sampling 1.6x faster (benchmarks/bench_ray.py, info dropped)
    out.setdefault("info", "minimal")
    return out


#: HuntingVectorEnv's own arguments (the rest are HuntingConfig's)
_VECTOR_ARGS = ("max_episode_steps", "render_mode", "autoreset_mode")


def check_env(env_id: str, env_config: Mapping) -> None:
    """Raise ValueError unless ``env_id`` is a registered id with a ``vector_entry_point`` and —
    for rail_env's HuntingVectorEnv — ``env_config`` holds only arguments it accepts.

    Checked in the driver before Ray starts: an env runner whose env fails to build shows up in
    RLlib 2.60 only as an ``IndexError`` after half a minute of actor restarts (the env's own
    message is in the worker log). The HuntingConfig check is pure Python; no plant is built.
    """
    import importlib

    import gymnasium as gym

    if not isinstance(env_id, str) or not env_id:
        raise ValueError(f"env_id: expected a Gymnasium id such as {ENV_ID!r}, got {env_id!r}")
    module, _, name = env_id.rpartition(":")
    if module:  # gym.make_vec imports it in the env runners; gym.spec does not
        importlib.import_module(module)
    try:
        spec = gym.spec(name)
    except gym.error.Error as exc:
        raise ValueError(f"env_id: {exc}") from None
    if spec.vector_entry_point is None:
        raise ValueError(f"env_id: {name} has no vector_entry_point, which RLlib's VECTOR_ENTRY_POINT "
                         f"mode builds (rail_env's ids register one)")
    if spec.vector_entry_point == "rail_env.envs.vector:HuntingVectorEnv":
        from rail_env.envs.config import HuntingConfig

        steps = env_config.get("max_episode_steps", spec.max_episode_steps)
        if steps is not None:
            integer("env_config['max_episode_steps']", steps, 1, 10**9)
        HuntingConfig.from_kwargs(**{k: v for k, v in {**spec.kwargs, **env_config}.items()
                                     if k not in _VECTOR_ARGS})


def ppo_config(*, env_id: str = ENV_ID, env_config: Mapping | None = None, num_env_runners: int = 1,
               num_envs_per_env_runner: int = 16, num_cpus_per_env_runner: int = 1, seed: int = 0,
               train_batch_size: int | None = None, minibatch_size: int | None = None, num_epochs: int = 5,
               lr: float = 3e-4, gamma: float = 0.99, lambda_: float = 0.95, clip_param: float = 0.2,
               entropy_coeff: float = 0.0, vf_clip_param: float | None = None,
               hidden: Sequence[int] = (64, 64), normalize_actions: bool = False,
               sample_timeout_s: float = 600.0):
    """A ``PPOConfig`` on the new API stack for ``env_id`` with rail_env's native vector env.

    Args:
        env_id: a Gymnasium id with a ``vector_entry_point`` (``"module:id"`` imports the module);
            checked with its ``env_config`` by :func:`check_env`.
        env_config: env keyword arguments (``gym.make_vec`` kwargs, e.g. ``speed_kmh``,
            ``max_episode_steps``); ``autoreset_mode`` is set to "NextStep"
            (:func:`env_config_with_next_step` says why).
        num_env_runners: Ray actors that sample (0: the driver samples itself), ≥ 0.
        num_envs_per_env_runner: coaches per env runner, stepped in one numba batch, ≥ 1.
        num_cpus_per_env_runner: CPUs Ray reserves per env runner, ≥ 1; the runner's numba and
            torch use that many threads (not every core of the node, which oversubscribes it).
        seed: seed of the env runners' envs and of the network initialisation, ≥ 0.
        train_batch_size: env steps per iteration, summed over the runners, ≥ 1; each env runner
            samples ``train_batch_size / (num_env_runners · num_envs_per_env_runner)`` steps per env.
            None: :data:`STEPS_PER_ENV` steps per coach, whatever the number of runners.
        minibatch_size: samples per gradient step, in [1, train_batch_size]; None: 512 or the
            batch if smaller.
        num_epochs: passes over the batch per iteration, ≥ 1.
        lr: Adam learning rate, > 0.  gamma: discount per control step, in (0, 1] (0.99 at 100 Hz:
            a 1 s horizon).  lambda_: GAE λ, in [0, 1].  clip_param: PPO ratio clip ε, > 0.
        entropy_coeff: entropy bonus weight, ≥ 0.
        vf_clip_param: clip of the value loss, > 0, or None for none. RLlib's default 10 assumes
            values of order 1; the hunting reward is about −0.6 per step at 410 km/h, values
            −O(10–100), so a clip of 10 would cut the value gradient off (the squared error starts
            in the thousands), hence no clip by default.
        hidden: hidden layer sizes of the policy and of the (separate) value network.
        normalize_actions: RLlib's mapping of the policy's [-1, 1] output onto the action space's
            bounds, with a clip. rail_env's action spaces are Box(-1, 1) and its envs clip the
            action themselves, so the mapping would only clip again — in a Python loop over the
            coaches that costs ~20 % of the sampling time at 64 coaches per runner. True for an
            env with other bounds.
        sample_timeout_s: how long the driver waits for the env runners' samples [s], > 0 — the
            detailed contact steps at ~0.5× real time, so a batch can take minutes.
    """
    env_config = env_config_with_next_step(env_config)
    check_env(env_id, env_config)
    num_env_runners = integer("num_env_runners", num_env_runners, 0, 10_000)
    num_envs_per_env_runner = integer("num_envs_per_env_runner", num_envs_per_env_runner, 1, 1_000_000)
    num_cpus_per_env_runner = integer("num_cpus_per_env_runner", num_cpus_per_env_runner, 1, 1024)
    seed = integer("seed", seed, 0, 2**31 - 1)
    if train_batch_size is None:
        train_batch_size = STEPS_PER_ENV * max(1, num_env_runners) * num_envs_per_env_runner
    train_batch_size = integer("train_batch_size", train_batch_size, 1, 10**9)
    if minibatch_size is None:
        minibatch_size = min(MINIBATCH, train_batch_size)
    minibatch_size = integer("minibatch_size", minibatch_size, 1, 10**9)
    if minibatch_size > train_batch_size:
        raise ValueError(f"minibatch_size: must lie in [1, train_batch_size = {train_batch_size}], "
                         f"got {minibatch_size}")
    num_epochs = integer("num_epochs", num_epochs, 1, 10_000)
    lr = positive("lr", lr)
    gamma = in_range("gamma", gamma, 0.0, 1.0, low_open=True)
    lambda_ = in_range("lambda_", lambda_, 0.0, 1.0)
    clip_param = positive("clip_param", clip_param)
    entropy_coeff = in_range("entropy_coeff", entropy_coeff, 0.0)
    vf_clip = math.inf if vf_clip_param is None else positive("vf_clip_param", vf_clip_param)
    sample_timeout_s = positive("sample_timeout_s", sample_timeout_s)
    if isinstance(hidden, (str, bytes)) or not isinstance(hidden, Sequence) or not hidden:
        raise ValueError(f"hidden: expected a non-empty sequence of layer sizes, got {hidden!r}")
    hidden = [integer(f"hidden[{i}]", h, 1, 65_536) for i, h in enumerate(hidden)]

    import gymnasium as gym

    from rail_env._ray import require

    require()  # after the checks: a bad argument is reported without the seconds of importing RLlib
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    return (
        PPOConfig()
        .api_stack(enable_rl_module_and_learner=True, enable_env_runner_and_connector_v2=True)
        .framework("torch")
        .environment(env_id, env_config=env_config, normalize_actions=bool(normalize_actions),
                     clip_actions=False)
        .env_runners(num_env_runners=num_env_runners, num_envs_per_env_runner=num_envs_per_env_runner,
                     # the registered vector_entry_point: HuntingVectorEnv itself, not a SyncVectorEnv
                     # of N single envs (RLlib's default "sync")
                     gym_env_vectorize_mode=gym.VectorizeMode.VECTOR_ENTRY_POINT,
                     num_cpus_per_env_runner=num_cpus_per_env_runner, num_gpus_per_env_runner=0,
                     sample_timeout_s=sample_timeout_s)
        .learners(num_learners=0, num_gpus_per_learner=0)
        .training(train_batch_size=train_batch_size, minibatch_size=minibatch_size, num_epochs=num_epochs,
                  lr=lr, gamma=gamma, lambda_=lambda_, clip_param=clip_param, entropy_coeff=entropy_coeff,
                  vf_clip_param=vf_clip)
        # separate value network, as SB3's PPO in rail_env.training: the value (−O(10–100)) and
        # the policy would otherwise fight over one trunk
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=hidden, fcnet_activation="tanh",
                                                   vf_share_layers=False))
        .callbacks(on_environment_created=_limit_threads)
        .debugging(seed=seed)
    )


def _limit_threads(*, env_runner, **kwargs) -> None:
    """``on_environment_created`` callback: a remote env runner uses the threads Ray gave it.

    numba's parallel kernels and torch otherwise start one thread per core of the node in every
    env runner: 16 runners on a 16-core node would run 256 threads. numba's thread count is per
    calling thread; this callback runs on the actor's main thread, which is also the one that
    samples. The local env runner (index 0) is the driver and keeps its settings.
    """
    if env_runner.worker_index == 0:
        return
    import numba
    import torch

    n = max(1, int(env_runner.config.num_cpus_per_env_runner))
    numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    torch.set_num_threads(n)


def result_summary(result: Mapping) -> dict:
    """The figures of one ``algo.train()`` result that matter here (NaN where RLlib reported none).

    ``env_steps``: env steps sampled since the start (``num_env_steps_sampled_lifetime``);
    ``iteration_env_steps``: those of this iteration; ``episode_return_mean``/``episode_len_mean``:
    over the last (up to 100) finished episodes, ``num_episodes`` finished in this iteration;
    ``steps_per_s``: this iteration's env steps per wall second of the iteration (sampling +
    learning); ``sample_s``, ``learn_s``, ``sync_s``: RLlib's sampling, learner-update and
    weight-broadcast timers [s] — exponential moving averages over the iterations (coefficient
    0.01, so they lag: benchmarks/bench_ray.py times the calls itself); ``total_loss``,
    ``policy_loss``, ``vf_loss``: the learner's, this iteration.
    """
    runners = result.get("env_runners", {}) or {}
    timers = result.get("timers", {}) or {}
    learner = (result.get("learners", {}) or {}).get(MODULE_ID, {}) or {}

    def num(mapping, key):
        value = mapping.get(key)
        try:
            return float(value)
        except (TypeError, ValueError):
            return math.nan

    steps, wall = num(runners, "num_env_steps_sampled"), num(result, "time_this_iter_s")
    return {
        "iteration": int(result.get("training_iteration", 0)),
        "env_steps": num(result, "num_env_steps_sampled_lifetime"),
        "iteration_env_steps": steps,
        "episode_return_mean": num(runners, "episode_return_mean"),
        "episode_len_mean": num(runners, "episode_len_mean"),
        "num_episodes": num(runners, "num_episodes"),
        "steps_per_s": steps / wall if wall > 0 else math.nan,
        "sample_s": num(timers, "env_runner_sampling_timer"),
        "learn_s": num(timers, "learner_update_timer"),
        "sync_s": num(timers, "synch_weights"),
        "total_loss": num(learner, "total_loss"),
        "policy_loss": num(learner, "policy_loss"),
        "vf_loss": num(learner, "vf_loss"),
    }


def format_summary(s: Mapping) -> str:
    """One line for the log of :func:`train`."""
    return (f"iteration {s['iteration']}: {s['env_steps']:,.0f} env steps, episode return "
            f"{s['episode_return_mean']:.2f} (mean of the last episodes, length {s['episode_len_mean']:.0f}), "
            f"{s['steps_per_s']:,.0f} env steps/s, total loss {s['total_loss']:.3g}")


def local_cpus(config) -> int:
    """Logical CPUs for a local Ray start: every core, and at least one per env runner, so that a
    run with more runners than cores still starts (oversubscribed) instead of waiting for CPUs."""
    return max(os.cpu_count() or 1, config.num_env_runners * config.num_cpus_per_env_runner, 1)


def save_checkpoint(algo, out: Path) -> Path:
    """``algo.save_to_path`` into ``out/checkpoint``, through a temporary directory and renames.

    A directory cannot be renamed over a non-empty one, so the new checkpoint is written in full
    to ``out/.checkpoint.<random>``, the previous one renamed to ``out/checkpoint.previous``, the
    new one renamed into place, and only then the previous one deleted. An interrupted save leaves
    either the old checkpoint or the new one at ``out/checkpoint`` — or, if killed between the two
    renames, the old one at ``out/checkpoint.previous`` — never a half-written one.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    final, previous = out / CHECKPOINT, out / f"{CHECKPOINT}.previous"
    tmp = Path(tempfile.mkdtemp(dir=out, prefix=f".{CHECKPOINT}."))
    try:
        algo.save_to_path(str(tmp))
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes it 0700
        if final.exists():
            if previous.exists():  # left by an earlier interrupted save; `final` is newer
                shutil.rmtree(previous)
            os.replace(final, previous)
        os.replace(tmp, final)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    if previous.exists():
        shutil.rmtree(previous)
    return final


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def build_algorithm(config, *, address: str | None = None, num_cpus: int | None = None):
    """Start Ray and build the algorithm of ``config`` (a PPOConfig, e.g. from :func:`ppo_config`).

    Ray: embedded with ``num_cpus`` logical CPUs (default :func:`local_cpus`), or the cluster at
    ``address``; an already running Ray is used as it is. The caller stops the algorithm
    (``algo.stop()``: its env runners); Ray itself stays up (``ray.shutdown()``).
    """
    from rail_env import _ray

    if not hasattr(config, "build_algo"):
        raise ValueError(f"config: expected an RLlib AlgorithmConfig (ppo_config()), got {type(config).__name__}")
    _ray.init(address, num_cpus=local_cpus(config) if num_cpus is None and address is None else num_cpus)
    import torch

    # the learner runs in this process (num_learners=0): one torch thread leaves the other cores to
    # the env runners (and gives the same result on every machine)
    torch.set_num_threads(1)
    return config.build_algo()


def run_iterations(algo, *, iterations: int, out: Path, verbose: bool = True) -> dict:
    """``iterations`` × ``algo.train()``, one :func:`format_summary` line each when ``verbose``, then
    :func:`save_checkpoint` to ``out/checkpoint``; returns the last result."""
    iterations = integer("iterations", iterations, 1, 10**9)
    if out is None:
        raise ValueError("out: expected an output directory, got None")
    result = None
    for _ in range(iterations):
        result = algo.train()
        if verbose:
            print(format_summary(result_summary(result)), flush=True)
    path = save_checkpoint(algo, Path(out))
    if verbose:
        print(f"saved {path}", flush=True)
    return result


def train(config, *, iterations: int, out: Path, address: str | None = None,
          num_cpus: int | None = None, verbose: bool = True) -> dict:
    """Train ``config`` (a PPOConfig, e.g. from :func:`ppo_config`) for ``iterations`` iterations.

    :func:`build_algorithm` (starts or joins Ray), :func:`run_iterations` (prints a line per
    iteration when ``verbose``, saves ``out/checkpoint``), then stops the algorithm; returns the
    last ``algo.train()`` result. Continue from the checkpoint with
    ``ray.rllib.algorithms.algorithm.Algorithm.from_checkpoint(out / "checkpoint")``.
    """
    iterations = integer("iterations", iterations, 1, 10**9)  # before Ray starts: fail fast
    if out is None:
        raise ValueError("out: expected an output directory, got None")
    algo = build_algorithm(config, address=address, num_cpus=num_cpus)
    try:
        return run_iterations(algo, iterations=iterations, out=out, verbose=verbose)
    finally:
        algo.stop()


#: the names under which ``rail_env.training`` exports these (its ``train`` is SB3's)
train_rllib = train
