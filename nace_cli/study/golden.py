"""Golden trajectories: what the agent does, step by step, on fixed targets and seeds, kept in a
file so that a change meant only to make it faster can be shown to change nothing it does.

A trajectory is the action of every step, the score and the number of rules at the end. It is
recorded with the default agent and the world's defaults, from no knowledge; the file says which
code version wrote it only in git, and is renewed with ``benchmarks/golden.py --renew`` in the
commit that changes behaviour on purpose, with the reason in its message.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from nace_cli.agent.config import AgentConfig
from nace_cli.atomic import write_atomic
from nace_cli.runner import AgentRun
from nace_cli.targets import new_agent, open_target
from nace_cli.world.level import shipped_level_names

MINIGRID_TARGETS = ("minigrid:MiniGrid-Empty-8x8-v0", "minigrid:MiniGrid-DoorKey-6x6-v0",
                    "minigrid:MiniGrid-LavaGapS5-v0")
SEEDS = (1, 2, 3)
STEPS = 300


@dataclass(frozen=True)
class Case:
    target: str
    seed: int
    steps: int = STEPS

    @property
    def name(self) -> str:
        return f"{self.target} seed {self.seed}"


@dataclass(frozen=True)
class Trajectory:
    actions: tuple[str, ...]
    score: int
    rules: int

    def as_dict(self) -> dict:
        # one letter per step keeps the file readable in a diff: the index of the action
        names = sorted(set(self.actions))
        return {"action_names": names,
                "actions": "".join(chr(ord("a") + names.index(a)) for a in self.actions),
                "score": self.score, "rules": self.rules}

    @classmethod
    def from_dict(cls, data: dict) -> "Trajectory":
        names = data["action_names"]
        return cls(tuple(names[ord(letter) - ord("a")] for letter in data["actions"]),
                   data["score"], data["rules"])

    def difference(self, other: "Trajectory") -> Optional[str]:
        """Where ``other`` first departs from this trajectory, in words; None if it does not."""
        for number, (mine, theirs) in enumerate(zip(self.actions, other.actions), start=1):
            if mine != theirs:
                return f"step {number}: {theirs} instead of {mine}"
        if len(self.actions) != len(other.actions):
            return f"{len(other.actions)} steps instead of {len(self.actions)}"
        if self.score != other.score:
            return f"score {other.score} instead of {self.score}"
        if self.rules != other.rules:
            return f"{other.rules} rules instead of {self.rules}"
        return None


def cases(minigrid: bool = True) -> list[Case]:
    """Every shipped level (a new one has no golden trajectory until the file is renewed),
    then the MiniGrid tasks."""
    targets = tuple(shipped_level_names()) + (MINIGRID_TARGETS if minigrid else ())
    return [Case(target, seed) for target in targets for seed in SEEDS]


def trajectory(case: Case, config: AgentConfig = AgentConfig()) -> Trajectory:
    """Run the agent from no knowledge on the case's target and record what it did."""
    target = open_target(case.target)
    agent = new_agent(target, config, case.seed)
    stepper = AgentRun(target.env, agent, case.seed)
    actions = []
    for _ in range(case.steps):
        actions.append(stepper.step().decision.action)
    result = stepper.finish()
    return Trajectory(tuple(actions), result.score, len(agent.knowledge.rules))


def load(path: Path) -> dict[str, Trajectory]:
    data = json.loads(path.read_text(encoding="utf-8"))
    return {name: Trajectory.from_dict(entry) for name, entry in data.items()}


def save(path: Path, trajectories: dict[str, Trajectory]) -> None:
    text = json.dumps({name: trajectories[name].as_dict() for name in sorted(trajectories)},
                      indent=1) + "\n"
    write_atomic(path, lambda stream: stream.write(text))
