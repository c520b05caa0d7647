"""The observe-learn-plan-act loop of one run, and what it measured."""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Optional

from nace_cli.agent.agent import BEHAVIOURS, Decision, NaceAgent
from nace_cli.agent.config import AgentConfig
from nace_cli.agent.knowledge_file import SavedKnowledge
from nace_cli.world.env import Environment, Observation
from nace_cli.world.level import Level
from nace_cli.world.simulator import GridWorld


@dataclass
class StepReport:
    """One step of a run, as a renderer or a log sees it."""

    step: int
    decision: Decision
    observation: Observation
    score: int
    """Total score of the run so far, over all episodes."""
    seconds: float


@dataclass
class RunResult:
    level: str
    seed: int
    steps: int = 0
    score: int = 0
    inventory: dict[str, int] = field(default_factory=dict)
    episodes: int = 1
    first_reward_step: Optional[int] = None
    behaviours: Counter = field(default_factory=lambda: Counter({b: 0 for b in BEHAVIOURS}))
    events: Counter = field(default_factory=Counter)
    first_event_step: dict[str, int] = field(default_factory=dict)
    seconds: float = 0.0
    slowest_step: float = 0.0
    score_at: dict[int, int] = field(default_factory=dict)
    interrupted: bool = False

    @property
    def steps_per_second(self) -> float:
        return self.steps / self.seconds if self.seconds > 0 else 0.0


def run(env: Environment, agent: NaceAgent, steps: int, seed: int,
        on_step: Optional[Callable[[StepReport], None]] = None) -> RunResult:
    """Run ``steps`` steps; the environment is reset with ``seed`` once, then as episodes end."""
    spec = env.spec
    result = RunResult(level=spec.name, seed=seed)
    observation = env.reset(seed)
    agent.start(observation)
    episode_score = 0
    started = time.perf_counter()
    try:
        for number in range(1, steps + 1):
            tick = time.perf_counter()
            decision = agent.decide()
            observation = env.step(decision.action)
            agent.learn(observation)
            result.steps = number
            result.behaviours[decision.behaviour] += 1
            result.events.update(observation.events)
            for event in observation.events:
                result.first_event_step.setdefault(event, number)
            if observation.reward > 0 and result.first_reward_step is None:
                result.first_reward_step = number
            episode_score = observation.values[0]
            total = result.score + episode_score
            result.inventory = dict(zip(spec.value_names[1:], observation.values[1:]))
            if observation.episode_end:
                result.score = total
                episode_score = 0
                result.episodes += 1
                observation = env.reset()
                agent.start(observation)
            elapsed = time.perf_counter() - tick
            result.slowest_step = max(result.slowest_step, elapsed)
            result.score_at[number] = total
            if on_step is not None:
                on_step(StepReport(number, decision, observation, total, elapsed))
    except KeyboardInterrupt:
        result.interrupted = True
    result.score += episode_score
    result.seconds = time.perf_counter() - started
    return result


def prepare(level: Level, config: AgentConfig, seed: int, slippery: Optional[float] = None,
            saved: Optional[SavedKnowledge] = None) -> tuple[GridWorld, NaceAgent]:
    """The world and the agent of one run: ``seed`` fixes both, so it fixes the trajectory."""
    env = GridWorld(level, slippery=slippery)
    agent = NaceAgent(env.spec, config, seed=seed,
                      knowledge=saved.knowledge if saved else None,
                      focus=saved.focus if saved else None)
    return env, agent


def summary(result: RunResult, agent: NaceAgent) -> dict:
    """The figures of a run, as `nace run --json` prints them."""
    return {
        "level": result.level,
        "seed": result.seed,
        "steps": result.steps,
        "score": result.score,
        "inventory": result.inventory,
        "rules": len(agent.knowledge.rules),
        "seconds": round(result.seconds, 3),
        "steps_per_second": round(result.steps_per_second, 1),
        "behaviours": dict(result.behaviours),
        "first_reward_step": result.first_reward_step,
        "episodes": result.episodes,
        "events": dict(result.events),
        "first_event_step": dict(result.first_event_step),
        "slowest_step_seconds": round(result.slowest_step, 4),
        "interrupted": result.interrupted,
    }
