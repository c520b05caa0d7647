"""Planner: bounded breadth-first search over predicted states.

It looks for, in this order of preference: the shortest plan to a *desired* state (a certain
score gain or the level's objective); the plan to the least certain state, where uncertainty
may only sit at the last step; and the plan to the place seen longest ago. States are
de-duplicated by map and inventory at their smallest depth, and only certain ones are expanded;
at most ``queue_bound`` states wait in the queue at any time, and at most ``max_states`` are
visited in all.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Callable, Optional

from nace_cli.agent.predictor import Prediction, Predictor


@dataclass
class Plan:
    actions: tuple[str, ...]
    final: Prediction
    """The predicted state at the end of the plan."""
    score: float
    """Certainty for a curious plan, age for an exploring one, reward for an achieving one."""


@dataclass
class SearchResult:
    achieve: Optional[Plan] = None
    curious: Optional[Plan] = None
    explore: Optional[Plan] = None
    states: int = 0


def search(predictor: Predictor, start: Prediction, actions: tuple[str, ...],
           age: Callable[[Prediction], int], horizon: int, queue_bound: int,
           max_states: int) -> SearchResult:
    """Breadth-first search from ``start`` (a certain 'prediction' of the present)."""
    result = SearchResult()
    seen = {(start.cells, start.inventory)}
    queue = deque([(start, ())])
    while queue and len(seen) < max_states:
        state, path = queue.popleft()
        if len(path) >= horizon:
            continue
        for action in actions:
            predicted = predictor.predict(state.cells, state.anchors, state.inventory, action)
            if predicted is None or predicted.avoided:
                continue
            plan_actions = path + (action,)
            if predicted.desired:
                result.achieve = Plan(plan_actions, predicted, predicted.reward)
                result.states = len(seen)
                return result
            if predicted.certainty < 1.0:
                if result.curious is None or predicted.certainty < result.curious.score:
                    result.curious = Plan(plan_actions, predicted, predicted.certainty)
                continue
            key = (predicted.cells, predicted.inventory)
            if key in seen:
                continue
            seen.add(key)
            gained = age(predicted)
            if result.explore is None or gained > result.explore.score:
                result.explore = Plan(plan_actions, predicted, gained)
            if len(queue) < queue_bound:
                queue.append((predicted, plan_actions))
    result.states = len(seen)
    return result
