"""The observe-learn-plan-act loop of one run, and what it measured."""

from __future__ import annotations

import time
from collections import Counter, deque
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
    """What the agent sees now: after an episode ended, the first view of the next one."""
    score: int
    """Total score of the run so far, over all episodes."""
    seconds: float
    outcome: Observation
    """What the step itself produced, before any reset (its reward, timesteps, episode end)."""


@dataclass
class RunResult:
    level: str
    seed: int
    steps: int = 0
    """Agent steps: one decision each."""
    timesteps: int = 0
    """Environment timesteps, which an adapter may make several of one agent step."""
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
    objectives: int = 0
    """Times the level's objective arrangement came about (the cup above the table)."""
    interrupted: bool = False
    slips: int = 0
    """Steps the agent took for slips: they went as another action would have made them go
    (``AgentConfig.explain_slips``), and it learned nothing from them."""

    @property
    def steps_per_second(self) -> float:
        return self.steps / self.seconds if self.seconds > 0 else 0.0

    def count(self, behaviour: str, observation: Observation,
              value_names: tuple[str, ...]) -> int:
        """Count one step and what it produced; gives the step's number."""
        number = self.steps = self.steps + 1
        self.timesteps += observation.timesteps
        self.behaviours[behaviour] += 1
        self.events.update(observation.events)
        self.objectives += observation.objectives
        for event in observation.events:
            self.first_event_step.setdefault(event, number)
        if observation.reward > 0 and self.first_reward_step is None:
            self.first_reward_step = number
        self.inventory = dict(zip(value_names[1:], observation.values[1:]))
        return number


LOG_LENGTH = 200
"""Lines of the run's event log kept for people watching."""


class AgentRun:
    """One run of the agent, one step at a time: driven by :func:`run`, or by a person who
    steps it, acts for it and looks into what it expects.

    The decision for the next step is made once and kept until the step is taken, so that
    looking at it (its plan, its imagined states) changes nothing: a run stepped by hand with
    the agent's own choices is the same run as an unattended one with the same seed.
    """

    def __init__(self, env: Environment, agent: NaceAgent, seed: int) -> None:
        self.env, self.agent = env, agent
        self.result = RunResult(level=env.spec.name, seed=seed)
        self.log: deque[str] = deque(maxlen=LOG_LENGTH)
        self.last: Optional[StepReport] = None
        self._episode_score = 0
        self._pending: Optional[Decision] = None
        self._pending_seconds = 0.0
        """How long the pending decision took to make; it counts toward its step."""
        tick = time.perf_counter()
        self.observation = env.reset(seed)
        agent.start(self.observation)
        self.result.seconds += time.perf_counter() - tick

    @property
    def score(self) -> int:
        """The score so far, over all episodes."""
        return self.result.score + self._episode_score

    def next_decision(self) -> Decision:
        """What the agent will do at the next step, unless told otherwise."""
        if self._pending is None:
            tick = time.perf_counter()
            self._pending = self.agent.decide()
            self._pending_seconds = time.perf_counter() - tick
        return self._pending

    def step(self, action: Optional[str] = None) -> StepReport:
        """One step: the agent's own decision, or ``action`` chosen for it."""
        if action is None:
            decision = self.next_decision()
            deciding = self._pending_seconds
        else:
            deciding = 0.0
        tick = time.perf_counter()
        if action is not None:
            decision = self.agent.take(action)
        self._pending = None
        env, agent, result = self.env, self.agent, self.result
        observation = env.step(decision.action)
        agent.learn(observation)
        number = result.count(decision.behaviour, observation, env.spec.value_names)
        result.slips += agent.slipped is not None
        self._episode_score = observation.values[0]
        total = self.score
        self._note(number, decision, observation)
        outcome = observation
        if observation.episode_end:
            result.score, self._episode_score = total, 0
            result.episodes += 1
            self.log.append(f"step {number}: episode {result.episodes} begins")
            observation = env.reset()
            agent.start(observation)
        self.observation = observation
        elapsed = time.perf_counter() - tick + deciding
        result.seconds += elapsed
        result.slowest_step = max(result.slowest_step, elapsed)
        result.score_at[number] = total
        self.last = StepReport(number, decision, observation, total, elapsed, outcome)
        return self.last

    def _note(self, number: int, decision: Decision, observation: Observation) -> None:
        """The step's entries in the event log: rewards and events, new rules, failed
        predictions and forgotten rules."""
        log = self.log
        if observation.reward:
            log.append(f"step {number}: reward {observation.reward:+d}")
        for event in observation.events:
            log.append(f"step {number}: {event}")
        if self.agent.slipped is not None:
            log.append(f"step {number}: went as {self.agent.slipped} would have gone: taken "
                       "for a slip, nothing learned")
        learned = self.agent.knowledge.last_step
        used = set(self.agent.applied_rules())
        failed = [rule for rule in learned.contradicted if rule in used]
        for rule in sorted(failed)[:2]:
            log.append(f"step {number}: prediction failed: {rule.notation()}")
        if learned.made:
            more = len(learned.made) - 1 + learned.derived
            log.append(f"step {number}: new rule {learned.made[0].notation()}"
                       + (f" (+{more} more)" if more else ""))
        if learned.forgotten:
            more = len(learned.forgotten) - 1
            log.append(f"step {number}: forgot {learned.forgotten[0].notation()}"
                       + (f" (+{more} more)" if more else ""))

    def run(self, steps: int, on_step: Optional[Callable[[StepReport], None]] = None) -> None:
        """Take ``steps`` steps of the agent's own; Ctrl-C ends them, and the result says so."""
        try:
            for _ in range(steps):
                report = self.step()
                if on_step is not None:
                    on_step(report)
        except KeyboardInterrupt:
            self.result.interrupted = True

    def finish(self) -> RunResult:
        """The run's figures; the score includes the episode still going on."""
        self.result.score += self._episode_score
        self._episode_score = 0
        return self.result


def run(env: Environment, agent: NaceAgent, steps: int, seed: int,
        on_step: Optional[Callable[[StepReport], None]] = None) -> RunResult:
    """Run ``steps`` steps; the environment is reset with ``seed`` once, then as episodes end.

    ``seconds`` counts the agent's and the world's time, not what ``on_step`` spends.
    """
    stepper = AgentRun(env, agent, seed)
    stepper.run(steps, on_step)
    return stepper.finish()


def prepare(level: Level, config: AgentConfig, seed: int, slippery: Optional[float] = None,
            saved: Optional[SavedKnowledge] = None) -> tuple[GridWorld, NaceAgent]:
    """The world and the agent of one run: ``seed`` fixes both, so it fixes the trajectory."""
    env = GridWorld(level, slippery=slippery)
    agent = NaceAgent(env.spec, config, seed=seed,
                      knowledge=saved.knowledge if saved else None,
                      focus=saved.focus if saved else None)
    return env, agent


def summary(result: RunResult, rules: int) -> dict:
    """The figures of a run, as `nace run --json` (and `nace oracle --json`) prints them."""
    return {
        "level": result.level,
        "seed": result.seed,
        "steps": result.steps,
        "timesteps": result.timesteps,
        "score": result.score,
        "inventory": result.inventory,
        "rules": rules,
        "seconds": round(result.seconds, 3),
        "steps_per_second": round(result.steps_per_second, 1),
        "behaviours": dict(result.behaviours),
        "first_reward_step": result.first_reward_step,
        "episodes": result.episodes,
        "events": dict(result.events),
        "objectives": result.objectives,
        "first_event_step": dict(result.first_event_step),
        "slowest_step_seconds": round(result.slowest_step, 4),
        "interrupted": result.interrupted,
        "slips": result.slips,
    }
