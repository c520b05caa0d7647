"""Hypothesizer: creates rules from what changed or was mispredicted, weighs every rule by the
evidence for and against it, and chooses the rules the planner may use."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Optional

import numpy as np

from nace_cli.agent.config import AgentConfig
from nace_cli.agent.observer import StepChanges
from nace_cli.agent.rules import MOVES, Evidence, Rule, direction_word, faces_a_way
from nace_cli.agent.state import PAD, UNKNOWN, Codebook

MAX_CLUSTER = 3
KEPT_LIMIT = 50_000
"""Most rules whose coded preconditions, or whose first making, the hypothesizer keeps; past
it, each starts over."""
REACH = 2
"""Preconditions lie on a cross of this radius around the consequence cell (or diagonally
next to it, see ``within_reach``)."""
NEIGHBOURS = ((0, 1), (1, 0), (0, -1), (-1, 0))
DIAGONALS = ((1, 1), (1, -1), (-1, 1), (-1, -1))
DIRECTION = {"left": (0, -1), "right": (0, 1), "up": (-1, 0), "down": (1, 0)}


def within_reach(dr: int, dc: int) -> bool:
    """Where a precondition may lie from its rule's cell: on a cross of radius REACH, or on a
    diagonal next to it."""
    if dr == 0 or dc == 0:
        return abs(dr) <= REACH and abs(dc) <= REACH
    return abs(dr) == 1 and abs(dc) == 1


IN_REACH = tuple((dr, dc) for dr in range(-REACH, REACH + 1) for dc in range(-REACH, REACH + 1)
                 if within_reach(dr, dc))
"""Every offset :func:`within_reach` allows, the rule's own cell included."""


class Focus:
    """Which glyphs deserve attention, and which of them is the agent itself."""

    def __init__(self) -> None:
        self.members: dict[str, int] = {}
        """Glyphs that have been unique in the map, with how often they changed while unique."""
        self.self_counts: dict[str, int] = {}
        """How often each glyph was seen where the agent is."""

    @property
    def value(self) -> Optional[str]:
        if not self.self_counts:
            return None
        return max(sorted(self.self_counts), key=self.self_counts.__getitem__)

    def update(self, inner: np.ndarray, changed: np.ndarray, codebook: Codebook,
               agent: tuple[int, int]) -> None:
        counts = np.bincount(inner.ravel(), minlength=len(codebook.glyphs))
        changed_codes = set(inner[changed].tolist())
        for code in np.flatnonzero(counts == 1).tolist():
            if code == UNKNOWN:
                continue
            glyph = codebook.glyph(code)
            self.members[glyph] = self.members.get(glyph, 0) + (code in changed_codes)
        own = codebook.glyph(int(inner[agent]))
        self.self_counts[own] = self.self_counts.get(own, 0) + 1
        self.members.setdefault(own, 0)


@dataclass
class StepLearning:
    """What one step did to the rules, for people watching; it plays no part in weighing
    rules (the agent reads which rules a step bore out, for ``vouched_moves``)."""

    made: list[Rule] = field(default_factory=list)
    """Rules made from this step's observation (or observed again after being forgotten)."""
    derived: int = 0
    """Variants made alongside them (rotations, copies for other actions)."""
    confirmed: set[Rule] = field(default_factory=set)
    contradicted: set[Rule] = field(default_factory=set)
    forgotten: list[Rule] = field(default_factory=list)
    """Rules dropped this step because the evidence turned against them."""
    relied: set[Rule] = field(default_factory=set)
    """Rules the agent's own prediction used that came true at their cell (``relied``)."""

    @property
    def changed(self) -> set[Rule]:
        return set(self.made) | self.confirmed | self.contradicted


@dataclass
class Knowledge:
    """Every rule the agent has made, with its evidence."""

    rules: dict[Rule, Evidence] = field(default_factory=dict)
    forgotten: dict[Rule, Evidence] = field(default_factory=dict)
    """Rules dropped as refuted, with their evidence: not made again as variants, and when
    observed again they come back with the evidence they had."""
    last_step: StepLearning = field(default_factory=StepLearning)
    """What the last step made, confirmed, contradicted and forgot."""
    relied: dict[Rule, int] = field(default_factory=dict)
    """How often each rule was used for the agent's own prediction and came true at its cell,
    whether or not that cell changed (a wall that stopped the agent, as foreseen)."""
    losses_end_episodes: bool = False
    """A loss has ended an episode (lava): then no loss is a price worth paying."""
    left_out: int = 0
    """How many rules the last call of :meth:`usable` left out at random."""
    places: list[int] = field(default_factory=list)
    """For each rule the last call of :meth:`usable` gave, in its order, where its place
    comes among all the rules: that of the first rule of its cause let in, which is what
    puts it in that order. Increasing, and unmoved by rules left out elsewhere (what a
    predictor breaks ties by: ``CompiledRule.order``)."""

    def add(self, rule: Rule, observed: bool = True, cap: int = 20,
            rivals_count: bool = False) -> bool:
        """Make ``rule`` (one positive observation), unless it exists; ``observed`` is False for
        derived variants. With ``rivals_count``, a new rule starts with the evidence of its
        rivals (same cause, another outcome) as evidence against it: every time they were
        seen to come true, the same situation had an outcome other than this rule's."""
        if rule in self.rules:
            return False
        old = self.forgotten.pop(rule, None)
        if old is not None:
            if not observed:
                self.forgotten[rule] = old
                return False
            old.add(True, cap)
            self.rules[rule] = old
        else:
            against = 0
            if rivals_count:
                cause = rule.same_cause()
                against = sum(e.positive for r, e in self.rules.items()
                              if r.same_cause() == cause)
            self.rules[rule] = Evidence(1, min(against, cap - 1))
        if observed:
            self.last_step.made.append(rule)
        else:
            self.last_step.derived += 1
        return True

    def forget_refuted(self, below: float, least_evidence: int = 4) -> None:
        """Drop rules the evidence has clearly turned against, so that knowledge stays small."""
        for rule in [r for r, e in self.rules.items()
                     if e.total >= least_evidence and e.expectation < below]:
            self.forgotten[rule] = self.rules.pop(rule)
            self.last_step.forgotten.append(rule)

    def usable(self, config: AgentConfig, rng: np.random.Generator,
               nothing_happened: bool) -> list[tuple[Rule, float]]:
        """The rules to plan with: confident enough, the best of competing ones, and, after a
        step that changed nothing, each dropped at random by how unsure it is."""
        best: dict[str, tuple[Rule, float]] = {}
        places: dict[str, int] = {}
        self.left_out = 0
        # in the order they were made: ties go to the older rule, not to a one-off surprise
        for place, (rule, evidence) in enumerate(self.rules.items()):
            expectation = evidence.expectation
            if expectation <= config.threshold:
                continue
            if nothing_happened and rng.random() < 1.0 - expectation:
                self.left_out += 1
                continue
            cause = rule.cause_key()
            held = best.get(cause)
            if held is None:
                places[cause] = place
            if held is None or expectation > held[1]:
                best[cause] = (rule, expectation)
        self.places = list(places.values())
        return list(best.values())


class Hypothesizer:
    """Learns from one step at a time."""

    def __init__(self, config: AgentConfig, actions: tuple[str, ...], rotations: bool,
                 independence: bool) -> None:
        self.config = config
        self.actions = actions
        self.rotations = rotations and all(a in actions for a in MOVES)
        self.independence = independence
        self.rivals_count = False
        """Whether a new rule starts with its rivals' confirmations against it: set by the
        agent once it has seen the world slip (``AgentConfig.rival_evidence``)."""
        self._interned: dict[Rule, Rule] = {}
        """The first of each rule about the agent made with turns (:meth:`Rule.rotated`):
        the same rule made at a later step turns as that one did, without working it out."""
        self._coded: tuple[int, Optional[dict], dict] = (0, None, {})
        """Each rule's preconditions as the matcher reads them (:attr:`_Matcher.coded`), for
        the map's padded width and the codebook's codes (which only grow: a glyph keeps its
        code): worked out at the first step that counts a rule, not at each."""

    def learn(self, knowledge: Knowledge, step: StepChanges, codebook: Codebook,
              focus: Focus, applied: Optional[dict[tuple[int, int], Rule]],
              floor: Optional[int] = None, foreseen_values: bool = False) -> None:
        """Weigh the rules against the step and make new ones from it; ``floor`` is the code
        of what the agent leaves behind when it moves, if it has moved yet.
        ``foreseen_values``: the step changed the values as the agent foresaw for certain
        (with ``explained_values``, no rule about the agent is made from a change beside its
        line: what the values did is explained already; the agent says so of losses)."""
        knowledge.last_step = StepLearning()
        if step.action is None:
            return
        self._weigh(knowledge, step, codebook)
        if applied:
            self._count_relied(knowledge, step, codebook, applied)
        agent_glyph = focus.value
        if not self.config.attentional_bias:
            for _, rule in self._unattended(step, codebook, agent_glyph):
                self._add_with_variants(knowledge, rule, agent_glyph, attended=False)
            knowledge.forget_refuted(self.config.forget_below)
            return
        made: list[tuple[tuple[int, int], Rule]] = []
        for cluster, only_read in self._clusters(step, codebook, focus, agent_glyph, floor):
            rules = self._rules_from(cluster, step, codebook, agent_glyph, only_read)
            if not any(step.changed[cell] for cell in cluster):
                # a failed prediction where nothing changed says something about what the
                # agent did, nothing about the world changing by itself
                rules = [(cell, rule) for cell, rule in rules
                         if agent_glyph and rule.involves(agent_glyph)]
            made.extend(rules)
        if applied:
            made.extend(self._corrections(step, codebook, applied, agent_glyph, made,
                                          knowledge if self.config.known_say_more else None,
                                          self.config.threshold))
        if foreseen_values and self.config.explained_values and agent_glyph is not None:
            made = [(cell, rule) for cell, rule in made
                    if _on_own_line(cell, step) or not rule.involves(agent_glyph)]
        for _, rule in made:
            self._add_with_variants(knowledge, rule, agent_glyph)
            if step.values_before != step.values_after:
                for variant in self._same_destination(rule, agent_glyph, step):
                    knowledge.add(variant, observed=False, rivals_count=self.rivals_count)
        knowledge.forget_refuted(self.config.forget_below)

    def _same_destination(self, rule: Rule, agent_glyph: Optional[str],
                          step: StepChanges) -> list[Rule]:
        """For a payoff that came from where the agent stood after its move, next to an object
        (a pong ball caught), the same rule for every other action that ends the move on that
        same cell: standing still beside the ball, stepping down or up in front of it.
        An action done facing a way (``drop-left``) is none of those: what it does depends on
        the way it faces, not on where the agent ends up. A move into the object ends on it
        (an egg handed over). With ``blocked_destinations``, a move that left the agent where
        it was (``step``), and not by bumping into the object, ends where it began (pressing
        against the wall as the ball rolls in), and the same rule is made for the move
        itself, from the cell it would have come from."""
        if agent_glyph is None or len(rule.conditions) != 2 or rule.where is not None \
                or faces_a_way(rule.action):
            return []
        at = [(dr, dc) for dr, dc, v in rule.conditions if v == agent_glyph]
        other = [c for c in rule.conditions if c[2] != agent_glyph]
        if len(at) != 1 or len(other) != 1 or other[0][:2] != (0, 0):
            return []
        moved = DIRECTION.get(rule.action, (0, 0))
        end = (at[0][0] + moved[0], at[0][1] + moved[1])
        if self.config.blocked_destinations and end != (0, 0) and \
                step.agent_after == step.agent_before:
            end = at[0]  # it stayed where it was, and not for bumping into the object
        variants = []
        for action in self.actions:
            way = DIRECTION.get(action, (0, 0))
            start = (end[0] - way[0], end[1] - way[1])
            if (action != rule.action or start != at[0]) and start != (0, 0) and \
                    within_reach(*start) \
                    and not faces_a_way(action):
                conditions = tuple(sorted([(start[0], start[1], agent_glyph), other[0]]))
                variants.append(Rule(action, rule.inventory, conditions, rule.result,
                                     rule.reward, rule.inventory_after))
        return variants

    # --- evidence -------------------------------------------------------------------------
    def _weigh(self, knowledge: Knowledge, step: StepChanges, codebook: Codebook) -> None:
        attention = step.changed | step.mismatched
        if not self.config.attentional_bias:
            attention = step.attended
        cap = self.config.evidence_cap
        matcher = _Matcher(step, attention)
        codes = codebook.codes
        stride, known, coded = self._coded
        if stride != matcher.stride or known is not codes or len(coded) > KEPT_LIMIT:
            self._coded = (matcher.stride, codes, {})
        matcher.coded = self._coded[2]
        for rule, evidence in list(knowledge.rules.items()):
            if rule.action != step.action or rule.inventory != step.inventory_before:
                continue
            result = codes.get(rule.result)
            values_wrong = rule.changes_values() and (rule.reward != step.reward or
                                              rule.inventory_after != step.inventory_after)
            counted = matcher.count(rule, codes, result, values_wrong)
            if counted is None:
                continue
            wrongs, rights = counted
            family = [evidence]
            if self.config.shared_turns and self.rotations and rule.where is None and \
                    direction_word(rule.action) and (wrongs or rights):
                variant = rule
                for _ in range(3):
                    variant = variant.rotated()
                    other = knowledge.rules.get(variant)
                    if other is not None:
                        family.append(other)
            for member in family:
                for _ in range(wrongs):
                    member.add(False, cap)
                for _ in range(rights):
                    member.add(True, cap)
            if wrongs:
                knowledge.last_step.contradicted.add(rule)
            elif rights:
                knowledge.last_step.confirmed.add(rule)

    @staticmethod
    def _count_relied(knowledge: Knowledge, step: StepChanges, codebook: Codebook,
                      applied: dict[tuple[int, int], Rule]) -> None:
        relied = knowledge.relied
        after = step.after
        for cell, rule in applied.items():
            if rule in knowledge.rules and _inside(cell, step) and step.attended[cell] and \
                    int(after[PAD + cell[0], PAD + cell[1]]) == codebook.codes.get(rule.result) \
                    and rule.reward == step.reward and rule.inventory_after == step.inventory_after:
                relied[rule] = relied.get(rule, 0) + 1
                knowledge.last_step.relied.add(rule)

    # --- rule creation --------------------------------------------------------------------
    def _clusters(self, step: StepChanges, codebook: Codebook, focus: Focus,
                  agent_glyph: Optional[str],
                  floor: Optional[int] = None
                  ) -> list[tuple[list[tuple[int, int]], frozenset[tuple[int, int]]]]:
        """The clusters of cells to make rules from, each with the cells of it that are only
        read as preconditions, never a consequence: with ``own_line_only``, the agent's cells
        of its own line that a cluster behind it took in. In no cluster that holds them is a
        rule made for them from this step, unless some other focus object stood in that
        cluster (a cat walking into where the agent was)."""
        changed = [tuple(p) for p in np.argwhere(step.changed).tolist()]
        clusters: list[list[tuple[int, int]]] = []
        placed: set[tuple[int, int]] = set()
        direction = DIRECTION.get(direction_word(step.action) or "")
        surprised = step.changed | step.mismatched
        before = step.before
        focus_codes = {codebook.codes[g] for g in focus.members if g in codebook.codes}
        agent_code = codebook.codes.get(agent_glyph) if agent_glyph else None
        own: list[tuple[int, int]] = []
        borrowed: set[tuple[int, int]] = set()
        if direction and agent_glyph is not None:
            # what the agent did happens along its line of movement: where it stood, where it
            # went, and what it pushed; what changes beside that line is someone else's doing
            (r, c), (dr, dc) = step.agent_before, direction
            line = [(r + k * dr, c + k * dc) for k in range(MAX_CLUSTER)]
            ahead = []
            for cell in line[1:]:
                if not (_inside(cell, step) and surprised[cell]):
                    break
                ahead.append(cell)
            if ahead or surprised[line[0]]:
                # where the agent stood is part of what it did, with what changed right ahead
                own = [line[0]] + ahead
                if self.config.behind_blockers and len(own) == 2 and not step.changed[line[0]]:
                    # an object that stopped the agent may have been stopped itself, by what
                    # stands behind it (a ball against a wall): that is part of the cause,
                    # unless nothing stands there but the floor or another of the same (a
                    # wall behind a wall), or the object is one seen to change by itself (a
                    # cat in the way is in the way); a value never seen alone in the map,
                    # whose changes are not counted, has not been seen to. With
                    # ``kin_behind_blockers`` another of the same counts too (a box behind
                    # a box), unless the map is made of it more than of anything else but
                    # the floor (walls)
                    blocker, behind = line[1], line[2]
                    value = int(before[PAD + blocker[0], PAD + blocker[1]])
                    still = focus.members.get(codebook.glyph(value), 0) == 0
                    stands = int(before[PAD + behind[0], PAD + behind[1]]) \
                        if _inside(behind, step) else UNKNOWN
                    same = stands == value and (not self.config.kin_behind_blockers
                                                or value == _commonest(before, floor))
                    if still and value != agent_code and stands not in (UNKNOWN, floor) \
                            and not same:
                        own.append(behind)
                clusters.append(own)
                placed.update(own)
        for start in changed:
            if start in placed:
                continue
            cluster, frontier = [], [start]
            placed.add(start)
            while frontier:
                cell = frontier.pop(0)
                if len(cluster) == MAX_CLUSTER:
                    clusters.append(cluster)
                    cluster = []
                cluster.append(cell)
                for dr, dc in NEIGHBOURS:
                    near = (cell[0] + dr, cell[1] + dc)
                    if _inside(near, step) and near not in placed and step.changed[near]:
                        placed.add(near)
                        frontier.append(near)
            clusters.append(cluster)
        for cell in (tuple(p) for p in np.argwhere(step.mismatched & ~step.changed).tolist()):
            if cell in placed:
                continue
            joined = False
            for cluster in clusters:
                if cluster is own:
                    continue
                if len(cluster) < MAX_CLUSTER and any(_adjacent(cell, other) for other in cluster):
                    cluster.append(cell)
                    joined = True
            if not joined:
                clusters.append([cell])
        if not clusters and direction and step.values_before != step.values_after:
            # only values changed (a delivery, a bump that scored): the agent is the cause
            clusters.append([step.agent_before])
        if direction:
            # a change beside the agent's line may be the agent's doing when a focus object
            # (the agent) stands next to it on the action's axis; the agent's own line needs no
            # such help, and what stands behind the agent is not part of what it did
            axis = [direction, (-direction[0], -direction[1])]
            for cluster in clusters:
                if cluster is own:
                    continue
                for cell in list(cluster):
                    for dr, dc in axis:
                        near = (cell[0] + dr, cell[1] + dc)
                        if near in cluster or not _inside(near, step):
                            continue
                        if int(before[PAD + near[0], PAD + near[1]]) in focus_codes:
                            cluster.append(near)
                            if near in own and (dr, dc) == direction and \
                                    self.config.own_line_only:
                                borrowed.add(near)  # taken in from behind the agent
        # a lone change of an object has no visible cause: each known neighbour is a
        # hypothesis, and evidence will keep the right one (a cat turns where a wall is ahead
        # of it); something appearing out of empty floor (a respawn) has no local cause at all
        paired = []
        for cluster in clusters:
            if len(cluster) == 1 and step.changed[cluster[0]]:
                (r, c), = cluster
                if int(before[PAD + r, PAD + c]) not in focus_codes:
                    continue
                for dr, dc in NEIGHBOURS + DIAGONALS:
                    near = (r + dr, c + dc)
                    if not (_inside(near, step) and step.attended[near]):
                        continue
                    value = int(before[PAD + near[0], PAD + near[1]])
                    # a diagonal neighbour counts only if it is the agent and the step paid
                    # or cost something: it may have stepped next to the object just then (a
                    # pong ball caught by moving in front of it)
                    if value != UNKNOWN and (dr == 0 or dc == 0 or (
                            value == agent_code and step.values_before != step.values_after)):
                        paired.append([cluster[0], near])
            else:
                paired.append(cluster)
        if not borrowed:
            return [(cluster, frozenset()) for cluster in paired]
        others = focus_codes - {agent_code}
        result = []
        for cluster in paired:
            read = frozenset(borrowed.intersection(cluster))
            if read and any(int(grid[PAD + r, PAD + c]) in others for r, c in cluster
                            if (r, c) not in read for grid in (step.before, step.after)):
                read = frozenset()
            result.append((cluster, read))
        return result

    def _rules_from(self, cluster: list[tuple[int, int]], step: StepChanges,
                    codebook: Codebook, agent_glyph: Optional[str],
                    only_read: frozenset = frozenset()) -> list:
        before, after = step.before, step.after
        glyph = codebook.glyph
        made = []
        consequences = [c for c in cluster if (step.changed[c] or step.mismatched[c])
                        and c not in only_read]
        if not consequences and step.values_before != step.values_after:
            consequences = cluster[:1]
        for cell in consequences:
            conditions = []
            for other in cluster:
                dr, dc = other[0] - cell[0], other[1] - cell[1]
                if not within_reach(dr, dc) or (dr and dc and len(cluster) > 2):
                    continue
                value = int(before[PAD + other[0], PAD + other[1]])
                if value == UNKNOWN:
                    continue
                conditions.append((dr, dc, glyph(value)))
            result = int(after[PAD + cell[0], PAD + cell[1]])
            if len(conditions) < 2 or result == UNKNOWN:
                continue
            made.append((cell, self._rule(step, conditions, glyph(result), cell, agent_glyph)))
        return made

    def _unattended(self, step: StepChanges, codebook: Codebook,
                    agent_glyph: Optional[str]) -> list[tuple[tuple[int, int], Rule]]:
        """Rules without the attentional bias (the paper's Appendix B): every cell seen before
        and after the step is a consequence, whether it changed or not, and every known cell
        within reach of it is a precondition, whether it took part or not."""
        before, after = step.before, step.after
        glyph = codebook.glyph
        made = []
        for cell in (tuple(p) for p in np.argwhere(step.attended).tolist()):
            result = int(after[PAD + cell[0], PAD + cell[1]])
            if int(before[PAD + cell[0], PAD + cell[1]]) == UNKNOWN or result == UNKNOWN:
                continue
            conditions = []
            for dr, dc in IN_REACH:
                near = (cell[0] + dr, cell[1] + dc)
                if not _inside(near, step):
                    continue
                value = int(before[PAD + near[0], PAD + near[1]])
                if value != UNKNOWN:
                    conditions.append((dr, dc, glyph(value)))
            made.append((cell, self._rule(step, conditions, glyph(result), cell, agent_glyph)))
        return made

    def _corrections(self, step: StepChanges, codebook: Codebook,
                     applied: dict[tuple[int, int], Rule], agent_glyph: Optional[str],
                     made: list[tuple[tuple[int, int], Rule]],
                     knowledge: Optional[Knowledge] = None,
                     threshold: float = 0.5) -> list[tuple[tuple[int, int], Rule]]:
        """Where the rule used at a cell was wrong: the same shape with what was really there,
        unless a rule made from this step's changes already says more about that cell (a
        correction would otherwise generalise too far: pushing a ball is not just 'the agent
        next to a ball'). With ``knowledge``, also unless a rule known from before says more
        and foresaw the cell right, matching there in full: it was only left out of this
        step's prediction (after a step that changed nothing, rules are left out at random)."""
        shapes: dict[tuple[int, int], list[set]] = {}
        for cell, rule in made:
            shapes.setdefault(cell, []).append({(dr, dc) for dr, dc, _ in rule.conditions})
        corrections = []
        for cell in (tuple(p) for p in np.argwhere(step.mismatched).tolist()):
            used = applied.get(cell)
            if used is None:
                continue
            offsets = {(dr, dc) for dr, dc, _ in used.conditions}
            if any(offsets <= shape for shape in shapes.get(cell, ())):
                continue
            conditions = []
            for dr, dc, _ in used.conditions:
                value = int(step.before[PAD + cell[0] + dr, PAD + cell[1] + dc])
                if value == UNKNOWN:
                    break
                conditions.append((dr, dc, codebook.glyph(value)))
            else:
                if agent_glyph is None or all(v != agent_glyph for _, _, v in conditions):
                    continue
                result = int(step.after[PAD + cell[0], PAD + cell[1]])
                if knowledge is not None and _known_more(knowledge, step, codebook, cell,
                                                         offsets, codebook.glyph(result),
                                                         threshold):
                    continue
                rule = self._rule(step, conditions, codebook.glyph(result), cell, agent_glyph)
                if self.config.unpaid_corrections and rule.changes_values() and \
                        not _on_own_line(cell, step):
                    # what was foreseen wrong beside the agent's line (an obstacle foreseen
                    # to come in that did not) is corrected; what the values did is not its
                    # doing, and stays with the rules of the changes that were
                    rule = replace(rule, reward=0, inventory_after=rule.inventory)
                corrections.append((cell, rule))
        return corrections

    def _rule(self, step: StepChanges, conditions, result: str, cell,
              agent_glyph: Optional[str]) -> Rule:
        where = None if self.config.spatial_equivariance else tuple(cell)
        reward, inventory = step.reward, step.inventory_after
        if agent_glyph is None or (result != agent_glyph and
                                   all(v != agent_glyph for _, _, v in conditions)):
            # score and inventory change by what the agent does, not by the world alone
            reward, inventory = 0, step.inventory_before
        return Rule(step.action, step.inventory_before, tuple(sorted(conditions)), result,
                    reward, inventory, where)

    def _add_with_variants(self, knowledge: Knowledge, rule: Rule,
                           agent_glyph: Optional[str], attended: bool = True) -> None:
        if attended and rule.is_no_change() and not (agent_glyph and rule.involves(agent_glyph)):
            return  # that the world stays as it is needs no rule, unless the agent acted on it
        cap = self.config.evidence_cap
        if agent_glyph is not None and rule.involves(agent_glyph):
            if attended and not rule.on_axis() and not rule.agent_diagonal(agent_glyph):
                return
            knowledge.add(rule, cap=cap, rivals_count=self.rivals_count)
            if self.rotations and direction_word(rule.action) and rule.where is None:
                interned = self._interned
                if len(interned) > KEPT_LIMIT:
                    interned.clear()
                variant = interned.setdefault(rule, rule)  # made again: its turns are known
                for _ in range(3):
                    variant = variant.rotated()
                    if variant.action in self.actions:
                        knowledge.add(variant, observed=False, rivals_count=self.rivals_count)
        else:
            knowledge.add(rule, cap=cap, rivals_count=self.rivals_count)
            if self.independence:
                for action in self.actions:
                    if action != rule.action:
                        knowledge.add(rule.for_action(action), observed=False,
                                       rivals_count=self.rivals_count)


class _Matcher:
    """Where rules match on one step's map before it, and how their consequences fared.

    A rule's matches are looked for where the rarest of the values its preconditions read
    stands (the agent's own value stands in one cell): each such cell is checked directly,
    and only a rule whose every value is common is matched over the whole map at once. Both
    ways find the same cells."""

    FEW = 32
    """At most this many cells to check one by one; more, and the map is compared whole."""

    def __init__(self, step: StepChanges, attention: np.ndarray) -> None:
        self.step = step
        self.attention = attention
        height, width = step.attended.shape
        self.height, self.width = height, width
        self.stride = width + 2 * PAD
        self.flat_before = step.before.ravel()
        self.before = self.flat_before.tolist()
        self.after = step.after.ravel().tolist()
        self.counts = np.bincount(self.flat_before, minlength=256).tolist()  # codes are bytes
        self.attended = step.attended
        self.at: dict[int, list[int]] = {}  # where each value stands (padded, flat), as asked
        self.coded: dict[Rule, tuple[tuple[int, int], ...]] = {}
        """Each rule's preconditions as ``(flat offset, code)``, by rule: a glyph's code never
        changes, so a rule's are the same at every step on one map (kept by the
        hypothesizer from step to step)."""

    def count(self, rule: Rule, codes: dict, result: Optional[int],
              values_wrong: bool) -> Optional[tuple[int, int]]:
        """How many of the cells where ``rule`` matches (seen both before and after the step)
        came out otherwise than it says, and how many as it says and drew attention (changed,
        or foreseen otherwise); None where it matches nowhere."""
        conditions = self.coded.get(rule)
        if conditions is None:
            listed = []
            for dr, dc, glyph in rule.conditions:
                code = codes.get(glyph)
                if code is None:
                    return None  # a glyph not in the map yet: kept for a later step
                listed.append((dr * self.stride + dc, code))
            conditions = self.coded[rule] = tuple(listed)
        counts = self.counts
        rarest = min(conditions, key=lambda c: counts[c[1]])
        seen = counts[rarest[1]]
        if rule.where is not None:
            r, c = rule.where
            cells = [(PAD + r) * self.stride + PAD + c]
        elif seen == 0:
            return None
        elif seen <= self.FEW:
            at = self.at.get(rarest[1])
            if at is None:
                at = self.at[rarest[1]] = np.flatnonzero(self.flat_before == rarest[1]).tolist()
            cells = [p - rarest[0] for p in at]
        else:
            return self._count_whole(rule, conditions, result, values_wrong)
        before, after, attended, attention = self.before, self.after, self.attended, \
            self.attention
        stride, height, width = self.stride, self.height, self.width
        wrongs = rights = 0
        matched = False
        for q in cells:
            r, c = divmod(q, stride)
            r -= PAD
            c -= PAD
            if not (0 <= r < height and 0 <= c < width) or not attended[r, c]:
                continue
            if any(before[q + offset] != code for offset, code in conditions):
                continue
            matched = True
            if values_wrong or after[q] != result:
                wrongs += 1
            elif attention[r, c]:
                rights += 1
        return (wrongs, rights) if matched else None

    def _count_whole(self, rule: Rule, conditions: list[tuple[int, int]],
                     result: Optional[int], values_wrong: bool) -> Optional[tuple[int, int]]:
        step, height, width = self.step, self.height, self.width
        grid = step.before
        mask = self.attended.copy()
        for (dr, dc, _), (_, code) in zip(rule.conditions, conditions):
            mask &= grid[PAD + dr:PAD + dr + height, PAD + dc:PAD + dc + width] == code
        if not mask.any():
            return None
        new = step.after[PAD:PAD + height, PAD:PAD + width]
        wrong = mask if values_wrong else mask & (new != result)
        right = mask & ~wrong & self.attention
        return int(wrong.sum()), int(right.sum())


def _known_more(knowledge: Knowledge, step: StepChanges, codebook: Codebook,
                cell: tuple[int, int], offsets: set, result: str, threshold: float) -> bool:
    """Whether a rule of the step's action, planned with (above ``threshold``), reads more
    cells than ``offsets`` around ``cell``, matches there in full and foresees ``result``."""
    before = step.before
    for rule, evidence in knowledge.rules.items():
        if rule.action != step.action or rule.inventory != step.inventory_before or \
                rule.result != result or rule.where is not None or \
                len(rule.conditions) <= len(offsets) or evidence.expectation <= threshold:
            continue
        if not offsets <= {(dr, dc) for dr, dc, _ in rule.conditions}:
            continue
        if all(int(before[PAD + cell[0] + dr, PAD + cell[1] + dc]) == codebook.codes.get(glyph)
               for dr, dc, glyph in rule.conditions):
            return True
    return False


def _commonest(grid: np.ndarray, floor: Optional[int]) -> int:
    """The value most cells of ``grid`` hold, the floor and cells not seen aside: what the
    map is made of (its walls); UNKNOWN where there is nothing else."""
    values, counts = np.unique(grid, return_counts=True)
    held = [(int(count), int(value)) for value, count in zip(values, counts)
            if int(value) not in (UNKNOWN, floor)]
    return max(held)[1] if held else UNKNOWN


def _on_own_line(cell: tuple[int, int], step: StepChanges) -> bool:
    """Whether ``cell`` is where the agent stood before the step or lies ahead of it on the
    line of the step's action (any cell, for an action named after no way)."""
    way = DIRECTION.get(direction_word(step.action or "") or "")
    if way is None:
        return True
    dr, dc = cell[0] - step.agent_before[0], cell[1] - step.agent_before[1]
    if way[0] == 0:
        return dr == 0 and dc * way[1] >= 0
    return dc == 0 and dr * way[0] >= 0


def _inside(cell: tuple[int, int], step: StepChanges) -> bool:
    height, width = step.attended.shape
    return 0 <= cell[0] < height and 0 <= cell[1] < width


def _adjacent(a: tuple[int, int], b: tuple[int, int]) -> bool:
    return abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1

