"""Planner: bounded breadth-first search over predicted states.

It looks for, in this order of preference: the shortest plan to a *desired* state (a certain
score gain or the level's objective); the plan to the least certain state, where uncertainty
may only sit at the last step; and the plan to the place seen longest ago. States are
de-duplicated by map and inventory at their smallest depth, and only certain ones are expanded;
at most ``queue_bound`` states wait in the queue at any time, and at most ``max_states`` are
visited in all. Steps into a foreseen loss are left out, unless a loss is given a price in
steps (``loss_steps``): then a plan to a gain through certain losses replaces the shortest one
when its steps and its price together come to fewer steps (a search of its own, with a budget
of its own). In a world that slips (``wary``), of plans equally short the search keeps the one
that passes the fewest losses one other action away. Where the rules foresee no gain at all,
a search may stop early once it holds an experiment worth making (``brief``).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Callable, Optional

from nace_cli.agent.collection import paused_collection
from nace_cli.agent.predictor import MISSING, Prediction, Predictor


STRAND_CHECKS = 8
"""Most gains one search asks ``strands`` of; past them, it plans the first it found."""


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
    cut: bool = False
    """Whether the budget (``max_states`` or ``queue_bound``) left states unsearched."""
    stranding: bool = False
    """Whether ``achieve`` is a gain that ``strands`` said leaves another object with no gain
    in reach, planned for want of another."""
    settled: bool = False
    """Whether the search stopped at a state as old as ``stalest`` (:func:`search`), before
    it had gone through every state it could reach."""


def search(predictor: Predictor, start: Prediction, actions: tuple[str, ...],
           age: Callable[[Prediction], int], horizon: int, queue_bound: int,
           max_states: int, loss_steps: float = 0.0,
           allows: Optional[Callable[[Prediction, Prediction, str], bool]] = None,
           orders: Optional[dict[Optional[str], tuple[str, ...]]] = None,
           first: Optional[str] = None,
           contact: Optional[Callable[[Prediction, str], tuple[object, bool]]] = None,
           wary: bool = False, shun_risky: Optional[float] = None,
           strands: Optional[Callable[[Prediction, Prediction], bool]] = None,
           brief: Optional[tuple[int, float, bool]] = None,
           sights: Optional[tuple[int, float, Callable[[Prediction, Prediction,
                                                       tuple[str, ...]], Optional[float]]]]
           = None, stalest: Optional[int] = None) -> SearchResult:
    """Breadth-first search from ``start`` (a certain 'prediction' of the present).

    ``loss_steps`` above 0 is what one point of certain loss is worth in steps; see
    :func:`shortcut`. ``allows(state, predicted, action)``, where given, is asked of every
    certain step that brings no gain; the search goes on from no state it refuses.
    ``orders``, where given, is the order to try the actions in after each action (after
    ``first`` at the start): of plans equally short, the search finds first the one whose
    steps come first in those orders. ``contact(state, action)``, where given, says of the
    unsure last step of a curious plan what it is an experiment on (the cell it walks into,
    say) and whether making it there is risky; where the curious plan found is risky, the
    first plan found of the same experiment that is not takes its place. With
    ``shun_risky`` as well, where there is none, the most curious of the plans that are not
    risky takes its place, if it is less certain than ``shun_risky``: a risky experiment is
    made only where no other is left. ``strands(state, predicted)``, where given, is asked of
    each gain found (of the first :data:`STRAND_CHECKS`): a gain it says leaves another
    object with no gain in reach is planned only where the search finds no other.
    ``brief``, ``(states, ceiling, moving)``, where given and the predictor foresees no gain
    at all (``Predictor.can_gain``): the search stops at ``states`` states once it has a
    curious plan less certain than ``ceiling``. With ``moving``, where the predictor could
    foresee a gain but foresees the world move by itself (``Predictor.world_moves``), so too,
    but at the end of the depth it is searching when it has those states and that plan: no
    gain as near is left unfound.
    ``sights``, ``(window, margin, worth)``, where given: of the curious plans as unsure as
    the one found first and at most ``window`` steps longer, the one whose
    ``worth(state, final, actions)`` is the highest, if more than ``margin`` times the
    first's, takes its place (ties: the first found), ``state`` being the one its last step
    is made from; a plan worth None is not compared, and where the first is worth None, or
    risky (``contact``), it stays.
    ``stalest``, where given, is the greatest ``age`` any state can have: the search stops at
    the first state that has it, which no later one could displace as the place to explore
    (only where the caller knows there is nothing else to find).

    ``wary``: of plans equally short, the search keeps the one that passes the fewest
    foreseen losses one other action away (in a world that slips, each is a loss a slip
    could bring about: a step beside an electric fence), into every state it reaches and to
    the gain it finds, and the first such plan of those equally safe."""
    with paused_collection():  # the search makes no cycles, only a great many tuples
        return _search(predictor, start, actions, age, horizon, queue_bound, max_states,
                       loss_steps, allows, orders, first, contact, wary, shun_risky, strands,
                       _brief(predictor, brief), sights, stalest)


def _brief(predictor: Predictor, brief: Optional[tuple[int, float, bool]]
           ) -> Optional[tuple[int, float, bool]]:
    """``brief`` as the search keeps to it (:func:`search`): ``(states, ceiling, whole
    depths)``, or None where it does not stop early."""
    if brief is None:
        return None
    states, ceiling, moving = brief
    if not predictor.can_gain:
        return states, ceiling, False
    if moving and predictor.world_moves:
        return states, ceiling, True
    return None


def _search(predictor, start, actions, age, horizon, queue_bound, max_states, loss_steps,
            allows, orders, first, contact, wary, shun_risky, strands, brief,
            sights, stalest) -> SearchResult:
    result = SearchResult()
    stranding: Optional[Plan] = None  # with ``strands``: the first gain that strands another
    checks = 0  # gains ``strands`` has been asked of
    safe: dict[object, Plan] = {}  # the first curious plan of each experiment not risky
    into, risky_into = None, False  # the curious plan's experiment, and whether it is risky
    calm: Optional[Plan] = None  # with ``shun_risky``: the most curious plan not risky
    # with ``sights``: the curious plans as unsure as the first and not much longer, with the
    # state each last step is made from; and how long they may be
    rivals: list[tuple[Plan, Prediction]] = []
    longest = 0
    seen = {start.key}
    queue = deque([(start, ())])
    popleft, push = queue.popleft, queue.append
    predict = predictor.predict_anew  # looked up in the state's row first, where remembered
    remember = predictor.remember  # then each state's predictions are looked up at once
    unknown: dict = {}  # what is looked up where nothing is remembered (never written to)
    met_loss = False  # whether some step foresees a certain loss, which a shortcut might pay
    explore_score = None
    explore_key = None
    # with ``wary``: for each state waiting in the queue, its depth, the losses one slip away
    # that the best plan into it passes, and that plan; and the safest gain found so far
    waiting: dict[tuple, list] = {start.key: [0, 0.0, ()]}
    achieve_risk = 0.0
    limit = max_states  # with ``brief``: fewer, once an experiment worth making is found
    settled = False  # with ``stalest``: a place to explore that none can displace was found
    depths = brief is not None and brief[2]  # with ``brief``: whether to end at a depth's end
    last_depth = -1  # then: the depth being searched when ``limit`` was reached
    while queue and not settled:
        if len(seen) >= limit:
            if not depths or len(seen) >= max_states:
                break
            depth = len(queue[0][1])  # that of the next state to go on from
            if last_depth < 0:
                last_depth = depth
            elif depth > last_depth:
                break
        state, path = popleft()
        risk = 0.0
        if wary:
            if result.achieve is not None and len(path) >= len(result.achieve.actions):
                break  # no plan from here is as short as the gain found
            _, risk, path = waiting.pop(state.key)
        if len(path) >= horizon:
            continue
        cells, anchors, inventory = state.cells, state.anchors, state.inventory
        known = predictor.row(cells, anchors, inventory) if remember else unknown
        if wary:  # the losses one slip from here away: every action's prediction first
            if not remember:
                known = {}
            for action in actions:
                predicted = known.get(action, MISSING)
                if predicted is MISSING:
                    predicted = known[action] = predict(cells, anchors, inventory, action)
                if predicted is not None and predicted.avoided:
                    risk -= predicted.reward
        for action in actions if orders is None else orders[path[-1] if path else first]:
            predicted = known.get(action, MISSING)
            if predicted is MISSING:
                predicted = predict(cells, anchors, inventory, action)
                if remember:
                    known[action] = predicted
            if predicted is None:
                continue
            if not predicted.plain:
                if predicted.avoided:
                    met_loss = met_loss or predicted.certainty >= 1.0
                    continue
                if predicted.desired:
                    if wary and result.achieve is not None and risk >= achieve_risk:
                        continue
                    if strands is not None:
                        if checks < STRAND_CHECKS:
                            checks += 1
                            if strands(state, predicted):
                                if stranding is None:
                                    stranding = Plan(path + (action,), predicted,
                                                     predicted.reward)
                                continue  # another gain may leave every other one in reach
                        elif stranding is not None and result.achieve is None:
                            result.achieve = stranding  # asked enough: the first gain found
                            result.stranding = True
                            return _achieved(result, predictor, start, actions, met_loss,
                                             loss_steps, queue_bound, max_states, len(seen))
                    result.achieve = Plan(path + (action,), predicted, predicted.reward)
                    achieve_risk = risk
                    if wary and risk > 0.0:
                        continue  # an as short and safer one may follow
                    return _achieved(result, predictor, start, actions, met_loss, loss_steps,
                                     queue_bound, max_states, len(seen))
                # unsure: a curious plan, whose uncertainty sits at its last step
                plan_actions = path + (action,)
                if contact is not None:
                    cell, risky = contact(state, action)
                    if not risky and cell not in safe:
                        safe[cell] = Plan(plan_actions, predicted, predicted.certainty)
                    if not risky and shun_risky is not None and (
                            predicted.certainty < (shun_risky if calm is None else calm.score)):
                        calm = Plan(plan_actions, predicted, predicted.certainty)
                if result.curious is None or predicted.certainty < result.curious.score:
                    result.curious = Plan(plan_actions, predicted, predicted.certainty)
                    if contact is not None:
                        into, risky_into = cell, risky
                    if brief is not None and predicted.certainty < brief[1]:
                        limit = min(max_states, brief[0])
                    if sights is not None:
                        rivals = [(result.curious, state)]
                        longest = len(plan_actions) + sights[0]
                elif sights is not None and predicted.certainty == result.curious.score and \
                        len(plan_actions) <= longest and (contact is None or not risky):
                    rivals.append((Plan(plan_actions, predicted, predicted.certainty), state))
                continue
            key = predicted.key
            if key in seen:
                if wary:
                    entry = waiting.get(key)
                    if entry is not None and entry[0] == len(path) + 1 and risk < entry[1] \
                            and (allows is None or allows(state, predicted, action)):
                        # as short a way in, and safer: the state goes on from this one
                        entry[1], entry[2] = risk, path + (action,)
                        if key == explore_key:
                            result.explore = Plan(entry[2], result.explore.final,
                                                  explore_score)
                continue
            seen.add(key)
            if allows is not None and not allows(state, predicted, action):
                continue
            plan_actions = path + (action,)
            gained = age(predicted)
            if explore_score is None or gained > explore_score:
                result.explore = Plan(plan_actions, predicted, gained)
                explore_score = gained
                explore_key = key
                if stalest is not None and gained >= stalest and not wary:
                    settled = True
                    break
            if len(queue) < queue_bound:
                push((predicted, plan_actions))
                if wary:
                    waiting[key] = [len(plan_actions), risk, plan_actions]
            else:
                result.cut = True
    result.cut = result.cut or (bool(queue) and not settled)
    result.settled = settled
    if result.achieve is None and stranding is not None:
        result.achieve = stranding  # no other gain found
        result.stranding = True
    if result.achieve is not None:  # found by a wary search, or one that strands
        return _achieved(result, predictor, start, actions, met_loss, loss_steps, queue_bound,
                         max_states, len(seen))
    if risky_into:
        if into in safe:
            result.curious = safe[into]  # the same experiment, made where it loses nothing
        elif calm is not None:
            result.curious = calm  # another experiment, one that loses nothing
    elif len(rivals) > 1:
        result.curious = _most_worth(rivals, sights[2], sights[1])
    result.states = len(seen)
    return result


def _most_worth(rivals: list[tuple[Plan, Prediction]],
                worth: Callable[[Prediction, Prediction, tuple[str, ...]], Optional[float]],
                margin: float) -> Plan:
    """The plan of ``rivals`` worth the most, of those worth more than ``margin`` times the
    first; ties go to the one found first. Where the first is worth nothing to compare
    (None), it stays; other plans worth None are passed over."""
    best = rivals[0][0]
    best_worth = worth(rivals[0][1], best.final, best.actions)
    if best_worth is None:
        return best
    best_worth *= margin
    for plan, state in rivals[1:]:
        value = worth(state, plan.final, plan.actions)
        if value is not None and value > best_worth:
            best, best_worth = plan, value
    return best


def _achieved(result: SearchResult, predictor: Predictor, start: Prediction,
              actions: tuple[str, ...], met_loss: bool, loss_steps: float, queue_bound: int,
              max_states: int, states: int) -> SearchResult:
    """The search's result once it has found the shortest plan to a gain: that plan, or
    one through certain losses that is cheaper (:func:`shortcut`)."""
    if met_loss and loss_steps > 0.0:
        result.achieve = shortcut(predictor, start, actions, result.achieve, loss_steps,
                                  queue_bound, max_states)
    result.states = states
    return result


def shortcut(predictor: Predictor, start: Prediction, actions: tuple[str, ...], plan: Plan,
             loss_steps: float, queue_bound: int, max_states: int) -> Plan:
    """The cheapest plan to a desired state that goes through certain losses, if it costs
    fewer steps than ``plan`` (the shortest plan without loss) takes, each point of loss
    counting as ``loss_steps`` steps; else ``plan``.

    Every step must be certain. Only plans shorter than ``plan`` can win, so the search is
    bounded by its length."""
    best, best_cost = plan, float(len(plan.actions))
    cheapest = {(start.cells, start.inventory): 0.0}
    queue = deque([(start, (), 0.0)])
    while queue and len(cheapest) < max_states:
        state, path, cost = queue.popleft()
        if len(path) + 1 >= best_cost:
            break  # breadth first: every later path is at least this long
        for action in actions:
            predicted = predictor.predict(state.cells, state.anchors, state.inventory, action)
            if predicted is None or predicted.certainty < 1.0:
                continue
            after = cost + 1.0 + (-predicted.reward * loss_steps if predicted.reward < 0 else 0)
            if after >= best_cost:
                continue
            plan_actions = path + (action,)
            if predicted.desired:
                best, best_cost = Plan(plan_actions, predicted, predicted.reward), after
                continue
            key = (predicted.cells, predicted.inventory)
            if cheapest.get(key, after + 1.0) <= after:
                continue
            cheapest[key] = after
            if len(queue) < queue_bound:
                queue.append((predicted, plan_actions, after))
    return best
