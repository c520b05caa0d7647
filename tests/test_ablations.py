"""The paper's ablations (Appendix B), each with fixed seeds: switching an inductive bias off
changes what the agent learns and does in the way the paper describes."""

from __future__ import annotations

import pytest

from nace_cli.agent.config import AgentConfig
from nace_cli.runner import AgentRun
from nace_cli.targets import new_agent, open_target


def run_on(target: str, config: AgentConfig, steps: int, seed: int = 1) -> AgentRun:
    opened = open_target(target)
    stepper = AgentRun(opened.env, new_agent(opened, config, seed), seed)
    stepper.run(steps)
    return stepper


def test_without_attention_every_seen_cell_makes_rules_with_every_cell_in_reach():
    """'Inefficient rule learning over unchanged areas': rules about cells that did not change
    and that the agent did not touch, with preconditions on whatever stood near them."""
    attended = run_on("food", AgentConfig(), 40).agent
    unattended = run_on("food", AgentConfig(attentional_bias=False), 40).agent
    me = attended.focus.value

    def untouched(agent):
        return [r for r in agent.knowledge.rules if r.is_no_change() and not r.involves(me)]

    assert untouched(attended) == []
    assert len(untouched(unattended)) > 50
    assert len(unattended.knowledge.rules) > 10 * len(attended.knowledge.rules)
    assert max(len(r.conditions) for r in unattended.knowledge.rules) >= 9
    assert max(len(r.conditions) for r in attended.knowledge.rules) <= 3


def test_without_attention_learning_is_slower():
    """The same 120 steps of food, with curiosity about any doubt at all, so that a rule's one
    irrelevant precondition out of a dozen still makes the agent curious: far less food."""
    config = AgentConfig(curiosity_ceiling=1.0)
    attended = run_on("food", config, 120).finish()
    unattended = run_on("food", AgentConfig(curiosity_ceiling=1.0, attentional_bias=False),
                        120).finish()
    assert attended.score >= 10
    assert unattended.score <= attended.score // 4


def test_without_spatial_equivariance_a_rule_holds_only_where_it_was_learned():
    """'Must relearn rules per location': every rule is tied to its cell, and on food the
    agent that must learn every move again at every cell eats almost nothing."""
    default = run_on("food", AgentConfig(), 300)
    tied = run_on("food", AgentConfig(spatial_equivariance=False), 300)
    assert all(rule.where is not None for rule in tied.agent.knowledge.rules)
    assert all(rule.where is None for rule in default.agent.knowledge.rules)
    assert default.finish().score >= 20
    assert tied.finish().score <= 2


def test_without_state_tracking_the_agent_circles_in_empty_8x8():
    """Appendix B.4: in MiniGrid-Empty-8x8 the agent without state tracking turns for ever,
    curious about the cell behind it that it has forgotten, and never reaches the goal."""
    pytest.importorskip("minigrid")
    forgetful = run_on("minigrid:MiniGrid-Empty-8x8-v0", AgentConfig(state_tracking=False), 0)
    cells, behaviours = [], []
    for _ in range(200):
        report = forgetful.step()
        cells.append(report.observation.agent)
        behaviours.append(report.decision.behaviour)
    assert forgetful.finish().score == 0
    assert len(set(cells[-100:])) <= 4
    assert behaviours[-100:].count("CURIOUS") >= 90
    default = run_on("minigrid:MiniGrid-Empty-8x8-v0", AgentConfig(), 200).finish()
    assert default.score >= 5
