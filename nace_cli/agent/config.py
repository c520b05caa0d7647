"""Every parameter of the agent, in one place."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Optional


@dataclass(frozen=True)
class AgentConfig:
    """Parameters of the NACE agent; the defaults are the paper's where it gives them, and
    switch on this agent's additions (docs/agent.md)."""

    horizon: int = 100
    """Deepest plan the breadth-first search considers."""
    queue_bound: int = 2000
    """Most predicted states waiting in the search's queue at any time."""
    max_states: int = 8000
    """Most distinct predicted states one search visits in all."""
    deep_searches: bool = True
    """Where the search ran out of budget with nothing to gain and nothing to find out, search
    again with ``deep_factor`` times the budget, before exploring: a cup to bring across a
    wide room, a swap at a time, takes more states than ``max_states``. A deeper search that
    finds nothing either is not made again until the rules change, or ``deep_wait`` steps
    on. None is made where the world moves by itself (``deep_in_moving_worlds``)."""
    deep_past_strands: bool = True
    """With ``deep_searches`` and ``spare_other_gains``: a search whose only gain strands
    another object, and that ran out of budget, is made again deeper too, for a gain that
    strands none (a box brought round to the far target, so that the box that can reach only
    the near one keeps it); failing that, without the undo checks, since the way there may
    need a push that cannot be undone. And the rest of the last plan to a gain is not kept in
    place of a new plan where its gain strands and the new plan's does not."""
    deep_in_moving_worlds: bool = False
    """With ``deep_searches``: search deeper even where the agent's rules foresee the world
    change by itself (a cat walking). There every state of a search is new, and the states
    go to the world's moves, not to the agent's choices: a deeper search there seldom finds
    anything, and can take most of a minute."""
    deep_only_for_gains: bool = True
    """With ``deep_searches``: search deeper only where the rules could bring about a gain
    from the map as it is (``Predictor.gain_possible``): where every rule that foresees a
    reward reads a value the map does not hold (food out of view), a deeper search could
    find only something to find out further away, which exploring finds as well."""
    bold_in_moving_worlds: bool = False
    """With ``cautious_experiments``: where a cautious search ran out of budget with nothing
    worth following, search again without caution even where the rules foresee the world
    change by itself (a cat walking). There the states of both searches go mostly to the
    world's moves, and the second costs what the first did."""
    brief_curiosity: bool = True
    """Where the agent's rules foresee no gain at all (no rule gives a reward, and the level
    has no objective), the search stops at ``curious_states`` states once it has found an
    experiment worth making (less certain than ``curiosity_ceiling``): it could go on only to
    find a slightly less certain one further away, and before the first gain of a level with
    several objects that costs most of the run's time."""
    curious_states: int = 1000
    """See ``brief_curiosity``."""
    brief_in_moving_worlds: bool = True
    """With ``brief_curiosity``: where the rules foresee the world change by itself (a cat
    walking), a search that could find a gain stops too, once it has an experiment worth
    making and ``curious_states`` states, but only at the end of the depth it is searching
    then: every gain as near as that has been looked for, and the states beyond go mostly to
    the world's moves (each cat's every way, at each place the agent could be)."""
    brief_exploring: bool = True
    """Where the last search went through every state it could reach and found nothing
    worth following (no gain, no experiment), nothing it rested on has changed since (the
    same rules in the same order of expectation, the world exactly as foreseen), and no rule
    foresees the world change by itself, the search stops at the first place to explore as
    stale as any the last whole search reached: the whole search would take the same place,
    and would only find again that there is nothing else. (Exploring plans end where the
    place they go to comes into view.) Where the world moves by itself, a search one step
    later reaches one step further into the world's moves, and can find what the last one
    could not (a ball come within reach)."""
    deep_factor: int = 8
    """See ``deep_searches``."""
    deep_wait: int = 20
    """See ``deep_searches``."""
    threshold: float = 0.5
    """Rules with a truth expectation at or below this are not used for planning."""
    evidence_cap: int = 20
    """Beyond this much evidence, new evidence unlearns old evidence of the other sign."""
    forget_below: float = 0.3
    """Rules whose truth expectation falls below this (with 4 or more evidence) are dropped."""
    curiosity_ceiling: float = 0.9
    """A state predicted at least this certainly is not worth being curious about."""
    babble_share: float = 0.5
    """While some action has no rule, this share of curious steps babbles instead."""
    world_curiosity: bool = False
    """Also plan toward uncertain changes the agent does not cause (the paper's agent does)."""
    encounter_curiosity: bool = True
    """Be unsure of how the world's own changes go where the agent stands in their way (a
    ball about to fly into it): the agent can bring that about, so it can find out."""
    encounters_in_the_way: bool = True
    """With ``encounter_curiosity``: unsure where the agent stands in an object's way even
    when another of the object's rules foresees its own cell emptying for certain (a rule
    that reads the floor behind the ball): where the ball goes is what is not known. Only a
    cell the agent itself stands on counts; a rule of the agent's own for that cell wins it."""
    stale_after_gain: bool = True
    """After a gain, every cell not seen since counts as stale as the stalest (whatever the
    gain used up may have reappeared in any of them), so exploring goes to the nearest of them
    rather than to the one seen longest ago."""
    agent_persists: bool = True
    """The agent is always somewhere: a step foreseen to take it out of its cell and put it
    nowhere, where a rule would put it into a cell not seen yet, is only as certain as that
    rule. Otherwise the agent vanishes there, for certain, and the way into what it has not
    seen is never tried."""
    untried_arrivals: bool = True
    """With ``agent_persists``: a value the agent has never moved toward counts as a cell not
    seen yet. A step into food never eaten, foreseen to take the agent out of its cell and
    put it nowhere, is then as uncertain as a step into the unseen, and worth trying; a wall
    bumped into once is known."""
    stays_unless_placed: bool = True
    """With ``agent_persists``: a step foreseen to take the agent out of its cell and put it
    nowhere, where no rule would put it into a cell not seen yet or a value never walked into
    (a rule for leaving a cell that holds beside a wall, and a rule for arriving that fails on
    the wall), is foreseen to leave it where it was. The environment always has the agent
    somewhere, so a state without it is never what happens; a step into the wall then
    foresees what it does, and a slip that went as one is explained as one."""
    borrowed_loads: bool = True
    """An action with no rule yet under what the agent carries (a key of a colour never
    carried before) is foreseen by its rules under the load it has the most rules for, but
    unsure: no more certain than ``BORROWED_CERTAINTY`` (0.5), and saying nothing of the
    values. So the agent goes and tries it, instead of being unable to plan any step of it."""
    shared_turns: bool = True
    """With ``rotations``: a step weighs a rule's quarter turns with it, since they are the same
    claim made facing another way. Otherwise each turn waits for steps of its own action, and
    a rule refuted going one way stays believed going the others. Any rule of a directed
    action has its turns weighed where they are held, a rule about the world too: its turn
    is often its own copy for another action (action independence) when what it reads looks
    the same turned."""
    curious_sights: bool = False
    """Of curious plans that walk into a cell not seen yet, equally unsure, and at most
    ``sight_window`` steps longer than the shortest, take the one that would bring the most
    cells not seen yet into view per timestep, where that is at least ``sight_margin`` times
    what the shortest would: the cells its last action has mostly had in view, around where
    the agent ends up (learned from what the agent saw after each action). Only where the
    view depends on the action (MiniGrid's lies ahead of the agent; a level's lies all round
    it, and there nothing changes). Off by default: it makes FourRooms much better, and the
    environments it was not made for a little worse, all told (docs/agent.md)."""
    sight_window: int = 3
    """With ``curious_sights``: how many steps longer than the shortest a curious plan may
    be and still be taken for what it would bring into view."""
    sight_margin: float = 2.0
    """With ``curious_sights``: how many times as much per timestep as the first plan found
    another must bring into view to be taken instead (where two ways show about as much,
    the nearest stays, as without)."""
    sights_unstick: bool = True
    """A step that changed nothing but showed cells never seen before (a turn in MiniGrid, a
    new episode's first view) is not one that left the agent stuck: its map is new, so the
    rules are not dropped at random before the next search, as they are after a step that
    changed nothing at all."""
    safe_babble: bool = True
    """A step with no plan (babbling) takes a random action of those the rules foresee no
    loss of, where some are and some are not; where all or none are, any action, drawn as
    the paper's agent draws it."""
    weakest_loss_babble: bool = True
    """With ``safe_babble``: where every action is foreseen to lose, babble one of those
    whose foreseen loss rests on the least established rule (the lowest truth expectation).
    A loss seen once may have been a coincidence (an obstacle that happened to walk in), and
    a loss foreseen is never tried otherwise, so nothing else would ever find that out."""
    doubt_overdue_plans: bool = True
    """When plans to a gain have gone on past the step the first of them promised it, plan as
    after a step that changed nothing: each rule left out at random by how unsure it is."""
    paid_shortcuts: bool = True
    """Take a plan to a gain through a certain loss (an electric fence) when the steps it saves
    are worth more than the loss, at the reward per step gained so far."""
    cautious_experiments: bool = True
    """Leave out of curious and exploring plans any certain step that moves an object where
    the agent's rules cannot move it back (a ball pushed against a wall), as long as some
    other experiment is left."""
    wary_experiments: bool = True
    """With ``cautious_experiments``: where the experiment chosen walks into something not
    met yet which, were it pushed on, might not be pushed straight back (the cell past it a
    wall, or not seen yet), make the same contact from a side where it could be: the first
    push of a box is an experiment too."""
    wary_pushes: bool = True
    """With ``wary_experiments``: the same for something already seen to change (a box that
    went onto its target, never seen pushed), where the experiment might push it where no
    push brings it back (down into the row along the bottom wall): the same action into the
    same kind of thing elsewhere, where a push back could follow, takes its place. Where no
    such plan is found, the most curious experiment that is not risky does: a risky one is
    made only when no other is left (for a first contact too)."""
    spare_other_gains: bool = True
    """With ``cautious_experiments``: a gain that leaves another object of the kind it moved
    with no gain in reach, where it had one before, is planned only where the search finds
    no other gain (a box pushed onto the one target that a box against the wall could still
    reach)."""
    shared_targets: bool = True
    """With ``spare_other_gains``: a gain that makes something new where it is made (a box
    placed on a target) also strands where the other objects of its kind, each sent to a
    gain of its own, can make fewer gains after it than before: two boxes left with one
    target between them, though each alone could still reach it."""
    brief_objectives: bool = True
    """A step foreseen to bring about the level's objective, where all else went as foreseen,
    is learned from as foreseen at the objective's cells: once made, the arrangement is the
    level's to take away (the cup reappears elsewhere), and one such step must not teach that
    the action makes the object vanish."""
    behind_blockers: bool = True
    """When an object stops the agent, the rule learned includes what stands behind it (the
    wall behind a ball), not only the object: otherwise one ball against a wall teaches that
    balls never move."""
    kin_behind_blockers: bool = True
    """With ``behind_blockers``: another of the same kind behind the object counts too (a box
    behind a box stops a push as a wall does), unless the map is made of that more than of
    anything else but the floor (a wall behind a wall says nothing new)."""
    known_say_more: bool = True
    """A correction (the shape of a rule that foresaw a cell wrongly, with what was there) is
    not made where a rule known from before reads more, matches in full and foresaw the cell
    right, but was left out of the step's prediction (at random, after a step that changed
    nothing): the correction would generalise what that rule has already narrowed down."""
    keep_unchanged_plans: bool = True
    """Go on with the last plan without searching again while nothing it rested on has
    changed: the rules are the same, and the world is exactly as the plan foresaw."""
    cheap_ties: bool = True
    """Of plans equally short, prefer the one whose steps have cost fewer environment
    timesteps after the step before them (on MiniGrid, a move the way the agent already faces
    costs one timestep, a turn about three); where every step costs the same, as on the
    shipped levels, nothing changes."""
    recall_layouts: bool = True
    """When an episode begins exactly as the last one did (the agent in the same place,
    seeing the same), believe the rest of the map is as the last episode first saw it, until
    seen otherwise; where layouts change between episodes the view seldom matches."""
    recall_constants: bool = False
    """At the start of an episode, believe of each cell not seen yet what it held when first
    seen in every episode before, where that was the same in at least two of them (the
    walls around the room, where the obstacles in it move). Such a cell counts as never
    seen, for exploring, until the agent sees it."""
    skip_cut_short: bool = True
    """Learn nothing from a step on which the episode's time ran out: the world may have cut
    the action short (a MiniGrid move whose turn took the last timestep never stepped
    forward, and looked like a move into the goal that does nothing)."""
    skip_unfinished: bool = True
    """Learn no rule from a step the environment did only part of (``Observation.unfinished``):
    a move that only turned, toward a wall, would look like a move into the wall that costs
    nothing, and weigh against the rule that it loses."""
    learn_no_change: bool = True
    """An action done facing a way (``drop-left``) with no rule yet for what it does to the
    agent (with what it carries) is learned from even when nothing changes: the agent's cell
    and the one it acts toward count as mispredicted, so a put-down against a wall teaches
    that it does nothing there. Moves are left as they were."""
    rival_evidence: bool = True
    """Once slips have been seen (``explain_slips``), a new rule starts with the
    confirmations of its rivals (same preconditions and action, another outcome) as evidence
    against it, so that one surprise does not outweigh what was seen before. In a world seen
    never to slip the newest observation wins, as in the paper: there a rival means that
    something has changed."""
    explain_slips: bool = True
    """A step that went exactly as another action certainly would have made it go, and not
    as the chosen action certainly would, is taken for a slip (the world did something else
    than asked) and nothing is learned from it about the chosen action."""
    slips_excuse: bool = True
    """With ``explain_slips`` and ``doubt_overdue_plans``: a step taken for a slip does not
    make a plan to a gain overdue; the next plan to a gain promises it anew. A slip is no
    sign that the rules are wrong, yet a slip that pushed the ball aside made the plan late,
    and the agent then left rules out at random, among them the one that pushes a ball back,
    so that caution refused the pushes toward the goal."""
    doubt_under_noise: bool = True
    """Once slips have been seen, a rule counts as certain only when it has come true often
    enough that all of its confirmations being slips is as unlikely as ``fluke_odds``; until
    then what it foresees is unsure, so the agent goes and checks it."""
    fluke_odds: float = 0.05
    """See ``doubt_under_noise``."""
    vouched_moves: bool = True
    """With ``doubt_under_noise``: a rule made or confirmed on a step that moved the agent one
    cell the way its action is named after is relied on from then on, as in a world that
    never slips. That step was the action asked for: a slip to another move would have taken
    the agent another way (``off_line_slips`` tells those apart from the first step), and a
    slip to the same move is that move. Only steps that moved no such way (a push against
    the wall, a pick-up) can be slips that look like the action asked for."""
    vouched_outcomes: bool = True
    """With ``vouched_moves``: a rule made or confirmed on a step that no slip could have
    brought about is relied on from then on too: every other action is foreseen, by rules
    that match in full where it would have left the agent (however often they have come
    true), to have left it elsewhere, or to have changed the values otherwise, or for certain
    to change nothing where something changed. A bump into the wall in the open, where any
    other move would have moved the agent, was the bump asked for; in a corner, where a slip
    to the other wall looks the same, it may not be."""
    slips_by_moves: bool = True
    """With ``explain_slips``, once a slip has been seen: a step that moved the agent as
    another action usually does, and as the chosen action does less than half of the times
    it moves the agent, is a slip too, even where no rule foresaw where it went."""
    wary_of_slips: bool = True
    """Once slips have been seen: of plans equally short, take the one that passes the fewest
    foreseen losses a slip could bring about (the steps beside an electric fence), into every
    state the search reaches and to the gain. Noise-free nothing changes."""
    wayless_slips: bool = True
    """With ``slips_by_moves``: for an action named after no way (pong's stay), the times it
    left the agent where it was count against a move it made as another action usually
    does. A move blocked by a wall most of the times it was tried is still a move; an action
    that has kept the agent in place fifty times and now moves it as "up" does was a slip.
    Otherwise its first such move is all it has ever done when it moved, and is learned."""
    slips_as_done: bool = True
    """With ``explain_slips``: a slip that changed the values (a gain, a loss, something
    picked up) is learned from as a step of the action it went as (the world did that
    action), not thrown away, so that a catch a slip made still teaches that catching pays."""
    still_slips: bool = True
    """With ``explain_slips``, once a slip has been seen: a step that left the agent where it
    was, where the chosen action certainly foresaw it move, is a slip too if another action
    certainly foresees it staying and everything seen as it came (a step into the wall, or
    staying put while the ball rolls on). Otherwise a slip in front of the goal teaches that
    stepping onto the goal goes nowhere."""
    off_line_slips: bool = True
    """With ``explain_slips``: a move that took the agent one cell another way than the one it
    is named after (and than it has gone as often) is a slip, from the first step on, before
    any rule could tell; with ``slips_as_done`` it is learned from as the move named after the
    way it went, which it was. Otherwise a slip on the very first step is learned from as the
    move asked for: the cell the agent left, a change with no cause along that move's line,
    is paired with each neighbour in turn, and "the floor behind: the agent's cell empties"
    is then confirmed by every move."""
    blocked_destinations: bool = True
    """A payoff beside an object where the agent ended its move (a pong ball caught) is made a
    rule for every move that ends there, from the cell each would start from. A move that
    left the agent where it was, and not by bumping into the object (pressing against the
    wall as the ball rolls in), ends where it began. Otherwise it is taken to have gone one
    cell the way it is named after, and the catch is learned for standing still one cell
    off, where no ball is ever caught."""
    own_line_only: bool = True
    """Where a change behind the agent takes the agent's cell in as a precondition, no rule
    for the agent's cell is made from that step (from that cluster, nor from the agent's own
    line), unless some other focus object stood in the cluster (a cat walking into where the
    agent was). Otherwise one slip backwards makes a rule that moving leaves the agent's cell
    whenever the floor is behind it, which matches in full wherever it goes and hides that the
    cell ahead is new to it."""
    explained_values: bool = True
    """Where a step lost as the agent foresaw for certain, no new rule about the agent is
    made from what changed beside its line or behind it: the rule that foresaw the loss
    explains it, and what the world did around it then (an obstacle rolling past as the
    agent bumped into another) would otherwise be taken for a cause of it too, and never
    tested, since a loss foreseen is not tried again. (A gain foreseen is sought again, and
    whatever else was taken for its cause is tested then.)"""
    unpaid_corrections: bool = True
    """A rule made to correct what was foreseen wrong at a cell beside the agent's line or
    behind it (an obstacle foreseen to come in that did not) does not take on what the step
    did to the values (a point lost, a key taken): that was not the cell's doing. The step's
    rules of what did change carry it, as before; on the agent's own line a correction
    carries it too."""
    rotations: Optional[bool] = None
    """Rotated rule variants (spatial symmetry); None: as the level says."""
    action_independence: Optional[bool] = None
    """Copies of external-change rules for every action; None: as the level says."""
    spatial_equivariance: bool = True
    """Rules apply at any location; off: every rule is tied to the cell it was learned at."""
    attentional_bias: bool = True
    """Learn only from changed or mispredicted cells; off (the paper's ablation): every cell
    seen is a consequence, changed or not, with every known cell within reach of it as a
    precondition."""
    state_tracking: bool = True
    """Remember cells outside the view window; off: only the current window is known."""

    def as_paper(self) -> "AgentConfig":
        """This configuration with every addition beyond the paper that has a switch turned
        off (:data:`PAPER_SETTINGS`); ``docs/agent.md`` lists those that have none."""
        return replace(self, **PAPER_SETTINGS)

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "AgentConfig":
        known = {f.name for f in fields(cls)}
        return cls(**{key: value for key, value in data.items() if key in known})


PAPER_SETTINGS = {
    "world_curiosity": True,  # the paper's agent is curious about every change it foresees
    "encounter_curiosity": False,
    "encounters_in_the_way": False,
    "stale_after_gain": False,
    "shared_turns": False,
    "agent_persists": False,
    "untried_arrivals": False,
    "stays_unless_placed": False,
    "borrowed_loads": False,
    "deep_searches": False,
    "deep_past_strands": False,
    "deep_only_for_gains": False,
    "brief_curiosity": False,
    "brief_in_moving_worlds": False,
    "brief_exploring": False,
    "sights_unstick": False,
    "curious_sights": False,
    "safe_babble": False,
    "weakest_loss_babble": False,
    "doubt_overdue_plans": False,
    "paid_shortcuts": False,
    "cautious_experiments": False,
    "wary_experiments": False,
    "wary_pushes": False,
    "spare_other_gains": False,
    "shared_targets": False,
    "brief_objectives": False,
    "behind_blockers": False,
    "kin_behind_blockers": False,
    "known_say_more": False,
    "keep_unchanged_plans": False,
    "learn_no_change": False,
    "cheap_ties": False,
    "recall_layouts": False,
    "recall_constants": False,
    "skip_cut_short": False,
    "skip_unfinished": False,
    "explain_slips": False,
    "slips_excuse": False,
    "slips_by_moves": False,
    "wayless_slips": False,
    "wary_of_slips": False,
    "slips_as_done": False,
    "still_slips": False,
    "rival_evidence": False,
    "doubt_under_noise": False,
    "vouched_moves": False,
    "vouched_outcomes": False,
    "own_line_only": False,
    "explained_values": False,
    "unpaid_corrections": False,
    "off_line_slips": False,
    "blocked_destinations": False,
}
"""The settings that make this agent the paper's, as far as switches go (``--paper``)."""


def checked_setting(name: str, value: object) -> object:
    """``value`` as the agent's setting ``name`` (an int given for a share becomes a float);
    a ValueError saying why where it cannot be one. Counts are at least 1, shares and
    thresholds from 0 to 1, switches true or false."""
    known = {f.name: f for f in fields(AgentConfig)}
    if name not in known:
        raise ValueError(f"no agent setting named '{name}' (settings: {', '.join(known)})")
    default = known[name].default
    if isinstance(default, bool) or default is None:
        if not isinstance(value, bool):
            raise ValueError(f"{name} is a switch: true or false, not {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name} is a number, not {value!r}")
    if isinstance(default, int):
        if not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} is a whole number of at least 1, not {value!r}")
        return value
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} is from 0 to 1, not {value!r}")
    return float(value)
