"""The callbacks of a training run: what happens between SB3's learning steps.

Evaluation on a separate vector env with the training observation statistics (synced by SB3's
EvalCallback), reseeded with the SAME held-out seed before every evaluation so the learning curve
compares like with like; the best model saved on each new best; atomic checkpoints; a wall-time
limit. SB3 callbacks count calls of the vector env, i.e. steps per env
(:meth:`TrainConfig.per_env`).
"""

from __future__ import annotations

from rail_env.training.config import EVAL_SEED_OFFSET, TrainConfig
from rail_env.training.files import save_run


def _callbacks(config: TrainConfig, eval_env):
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList, EvalCallback

    class AtomicCheckpoint(BaseCallback):
        """Checkpoint (model + VecNormalize, atomically) every ``every`` vector steps."""

        def __init__(self, every: int):
            super().__init__()
            self.every = every

        def _on_step(self) -> bool:
            if self.n_calls % self.every == 0:
                save_run(self.model, config.out / "checkpoints",
                         f"{config.algo}_{self.num_timesteps}_steps")
            return True

    class SaveBest(BaseCallback):
        def _on_step(self) -> bool:
            save_run(self.model, config.out, "best_model")
            return True

    every = config.per_env(config.eval_freq)

    class SameEvalSeed(BaseCallback):
        """Reseed the evaluation env right before each evaluation: the same held-out episodes."""

        def _on_step(self) -> bool:
            if self.n_calls % every == 0:
                eval_env.seed(EVAL_SEED_OFFSET + config.seed)
            return True

    evaluation = EvalCallback(eval_env, callback_on_new_best=SaveBest(),
                              n_eval_episodes=config.n_eval_episodes, eval_freq=every,
                              log_path=str(config.out / "eval"), deterministic=True,
                              verbose=config.verbose)
    class WallTime(BaseCallback):
        """Stop learning once ``max_minutes`` of wall time have passed (the model is then saved)."""

        def _on_training_start(self) -> None:
            import time

            self.t0 = time.monotonic()

        def _on_step(self) -> bool:
            import time

            if config.max_minutes > 0 and time.monotonic() - self.t0 > 60.0 * config.max_minutes:
                if config.verbose:
                    print(f"wall-time limit of {config.max_minutes} min reached at "
                          f"{self.num_timesteps} steps")
                return False
            return True

    return CallbackList([SameEvalSeed(), evaluation,
                         AtomicCheckpoint(config.per_env(config.checkpoint_freq)), WallTime()])
