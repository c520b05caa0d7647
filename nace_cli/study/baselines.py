"""Deep-RL baselines on the targets NACE is measured on, measured the same way: Stable-Baselines3's
PPO, A2C and DQN and sb3-contrib's TRPO (the ``baselines`` extra), with the paper's
hyperparameters (Appendix E, Tables 3 and 4) and its network.

A baseline's run trains one model from scratch for a budget of environment timesteps and
records every episode that ends within the budget, as :mod:`nace_cli.study.evaluation` records
an agent's: the same CSV rows, the same figure (so ``nace plot nace.csv ppo.csv`` overlays
them). Rewards are the environment's own: MiniGrid's ``1 - 0.9 * steps / max_steps``, a
level's rewards; a level whose episodes never end is recorded in windows of 100 timesteps.

What the networks see:

- MiniGrid: the 7 x 7 x 3 encoding of the egocentric view (``ImgObsWrapper``), its codes as
  they are (not divided by 255);
- a level: its view window (:mod:`nace_cli.adapters.gym`) one-hot per glyph, with one constant
  plane per carried item (the score, which grows without bound, is left out).

Both go through the paper's network: four 2 x 2 convolutions of 16, 32, 64 and 128 filters,
then 128 units, ReLU throughout (padded so that a 5 x 7 window keeps a cell after four
convolutions). One thread per run, so that ``--jobs`` runs share the cores fairly and a seed
fixes a run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Optional

from nace_cli.errors import MissingExtraError, NaceError
from nace_cli.study.evaluation import Recording, RunOutcome
from nace_cli.targets import is_minigrid, MINIGRID_PREFIX

ALGORITHMS = ("ppo", "a2c", "dqn", "trpo")
PAPER_HYPERPARAMETERS: dict[str, dict] = {
    "ppo": dict(learning_rate=3e-4, n_steps=2048, batch_size=64, n_epochs=10, gamma=0.99,
                clip_range=0.2, ent_coef=0.0, vf_coef=0.5, max_grad_norm=0.5),
    "a2c": dict(learning_rate=7e-4, n_steps=5, gamma=0.99, ent_coef=0.0, vf_coef=0.5,
                max_grad_norm=0.5),
    "dqn": dict(learning_rate=1e-4, buffer_size=1_000_000, learning_starts=100, batch_size=32,
                tau=1.0, gamma=0.99, train_freq=4, gradient_steps=1,
                target_update_interval=10_000, exploration_fraction=0.1,
                exploration_initial_eps=1.0, exploration_final_eps=0.05, max_grad_norm=10.0),
    "trpo": dict(learning_rate=1e-3, n_steps=2048, batch_size=128, gamma=0.99, cg_max_steps=15,
                 cg_damping=0.1, line_search_shrinking_factor=0.8, line_search_max_iter=10,
                 n_critic_updates=10, target_kl=0.01),
}
"""The paper's Tables 3 and 4, as Stable-Baselines3 names them."""
FILTERS = (16, 32, 64, 128)
HIDDEN = 128


@dataclass(frozen=True)
class BaselineSettings:
    algorithm: str
    target: str
    timesteps: int = 100_000
    runs: int = 1
    seed: int = 1
    """Seed of the first run; run ``k`` (from 1) uses ``seed + k - 1``, for world and model."""


def check(settings: BaselineSettings) -> None:
    """Refuse, before any run, an unknown algorithm, a missing extra or a bad target."""
    if settings.algorithm not in ALGORITHMS:
        raise NaceError(f"no algorithm '{settings.algorithm}' (algorithms: "
                        f"{', '.join(ALGORITHMS)})")
    _libraries(settings.algorithm)
    _make_env(settings.target).close()


def _libraries(algorithm: str):
    try:
        import stable_baselines3
        import torch
    except ImportError:
        raise MissingExtraError("nace baseline", "baselines") from None
    if algorithm == "trpo":
        try:
            import sb3_contrib
        except ImportError:
            raise MissingExtraError("nace baseline trpo", "baselines") from None
        return torch, sb3_contrib.TRPO
    return torch, getattr(stable_baselines3, algorithm.upper())


def _make_env(target: str):
    """The target as a Gymnasium environment whose observations the network takes."""
    try:
        import gymnasium
    except ImportError:
        raise MissingExtraError("nace baseline", "baselines") from None
    if is_minigrid(target):
        from nace_cli.adapters.minigrid import _modules

        _modules()  # the minigrid extra, or a one-line error naming it
        from minigrid.wrappers import ImgObsWrapper

        env_id = target[len(MINIGRID_PREFIX):].strip()
        try:
            return ImgObsWrapper(gymnasium.make(env_id))
        except gymnasium.error.Error as error:
            raise NaceError(f"{target}: {error}") from None
    from nace_cli.adapters import gym as nace_gym
    from nace_cli.targets import GENERATE_PREFIX, generated_level

    level = generated_level(target) if target.startswith(GENERATE_PREFIX) else target
    return _planes_wrapper()(nace_gym.make(level))


def _planes_wrapper():
    import gymnasium
    import numpy as np

    class Planes(gymnasium.ObservationWrapper):
        """A level's view window one-hot per glyph, and a constant plane per carried item."""

        def __init__(self, env) -> None:
            super().__init__(env)
            view = env.observation_space["view"]
            self.codes = int(view.high.max()) + 1
            self.items = env.observation_space["values"].shape[0] - 1
            self.observation_space = gymnasium.spaces.Box(
                0.0, 1e6, (self.codes + self.items,) + view.shape, dtype=np.float32)

        def observation(self, observation):
            view = observation["view"]
            planes = np.zeros(self.observation_space.shape, dtype=np.float32)
            planes[view, np.arange(view.shape[0])[:, None], np.arange(view.shape[1])] = 1.0
            for item, held in enumerate(observation["values"][1:]):
                planes[self.codes + item] = held
            return planes
    return Planes


def _extractor():
    import torch
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

    class PaperNetwork(BaseFeaturesExtractor):
        """Four 2 x 2 convolutions of 16, 32, 64 and 128 filters, then 128 units; ReLU."""

        def __init__(self, observation_space) -> None:
            super().__init__(observation_space, HIDDEN)
            channels, height, width = observation_space.shape
            layers, before = [], channels
            for filters in FILTERS:  # pad where the input is too small for one more
                pad = 1 if min(height, width) < 2 else 0
                layers += [torch.nn.Conv2d(before, filters, 2, padding=pad), torch.nn.ReLU()]
                height, width = height + 2 * pad - 1, width + 2 * pad - 1
                before = filters
            self.convolutions = torch.nn.Sequential(*layers, torch.nn.Flatten())
            self.linear = torch.nn.Sequential(
                torch.nn.Linear(before * height * width, HIDDEN), torch.nn.ReLU())

        def forward(self, observations):
            return self.linear(self.convolutions(observations))
    return PaperNetwork


def _recorder(budget: int, recording: Recording, report: Callable[[int], None]):
    """A callback that records the first ``budget`` timesteps of training, and then ends it."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Recorder(BaseCallback):
        def _on_step(self) -> bool:
            if recording.done >= budget:
                return False
            rewards, dones = self.locals["rewards"], self.locals["dones"]  # of its one env
            recording.add(1, float(rewards[0]), bool(dones[0]))
            if recording.done % 256 == 0 or recording.done == budget:
                report(recording.done)
            return recording.done < budget
    return Recorder()


def train_run(settings: BaselineSettings, run: int,
              report: Callable[[int], None]) -> RunOutcome:
    """One model trained from scratch for the budget; its episodes as an evaluation's."""
    torch, algorithm = _libraries(settings.algorithm)
    torch.set_num_threads(1)
    seed = settings.seed + run - 1
    started = time.perf_counter()
    env = _make_env(settings.target)
    episodic = is_minigrid(settings.target) or _episodic_level(env)
    outcome = RunOutcome(run, seed, settings.timesteps, episodic=episodic)
    options = dict(PAPER_HYPERPARAMETERS[settings.algorithm])
    if "buffer_size" in options:  # it never holds more than the budget
        options["buffer_size"] = min(options["buffer_size"], settings.timesteps)
    policy_kwargs = dict(features_extractor_class=_extractor(), normalize_images=False)
    env.reset(seed=seed)
    model = algorithm("CnnPolicy", env, seed=seed, policy_kwargs=policy_kwargs, verbose=0,
                      device="cpu", **options)
    # a logger that writes nowhere: left to itself, Stable-Baselines3 makes an empty
    # folder in the temporary directory for every run
    from stable_baselines3.common.logger import Logger
    model.set_logger(Logger(folder=None, output_formats=[]))
    recording = Recording(outcome)
    model.learn(total_timesteps=settings.timesteps,
                callback=_recorder(settings.timesteps, recording, report))
    recording.close()
    outcome.agent_steps = recording.done
    outcome.seconds = time.perf_counter() - started
    env.close()
    return outcome


def _episodic_level(env) -> bool:
    level = env.unwrapped.level
    return level.episode_length is not None or level.ends_when_gone is not None


def _train_task(settings: BaselineSettings, run: int, report) -> RunOutcome:
    return train_run(settings, run, report)


def train(settings: BaselineSettings, jobs: int = 1,
          on_progress: Optional[Callable[[int, int], None]] = None,
          on_finished: Optional[Callable[[RunOutcome], None]] = None) -> list[RunOutcome]:
    """Every run, ``jobs`` at a time in worker processes; ``on_finished`` hears of each run as
    it ends (what Ctrl-C leaves is what it heard)."""
    from nace_cli.study.pool import Task, run_tasks

    check(settings)
    outcomes: dict[int, RunOutcome] = {}

    def finished(run: int, outcome: RunOutcome, error) -> None:
        outcomes[run] = outcome
        if on_finished is not None:
            on_finished(outcome)
    runs = range(1, settings.runs + 1)
    run_tasks([Task(run, _train_task, (settings, run)) for run in runs], jobs, finished,
              on_progress)
    return [outcomes[run] for run in runs]
