"""Every shipped level: it loads, survives random play, and replays identically from a seed."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from nace_cli.world import GridWorld, parse_level, resolve_level, shipped_level_names
from nace_cli.world.level import shipped_levels_dir
from nace_cli.world.objects import OBJECT_TYPES, ObjectType

LEVELS_DIR = Path(__file__).resolve().parents[1] / "levels"
RANDOM_STEPS = 1000


def random_play(name: str, seed: int, steps: int = RANDOM_STEPS,
                slippery: float | None = None) -> list:
    """Observations of ``steps`` random actions, starting a new episode whenever one ends."""
    world = GridWorld(resolve_level(name), slippery=slippery)
    actions = np.random.default_rng(seed)
    observations = [world.reset(seed)]
    for _ in range(steps):
        if observations[-1].episode_end:
            observations.append(world.reset())
        action = world.spec.actions[int(actions.integers(len(world.spec.actions)))]
        observations.append(world.step(action))
    return observations


def test_the_new_levels_are_shipped():
    assert {"sokoban", "maze", "orchard"} <= set(shipped_level_names())
    assert len(shipped_level_names()) >= 12


@pytest.mark.parametrize("name", shipped_level_names())
def test_shipped_level_loads_with_a_name_and_description(name):
    level = resolve_level(name)
    assert level.name == name
    assert level.description
    assert sum(row.count(level.glyph_of("agent")) for row in level.rows) == 1


@pytest.mark.parametrize("name", shipped_level_names())
def test_shipped_level_survives_random_play(name):
    world = GridWorld(resolve_level(name))
    agent = world.level.glyph_of("agent")
    actions = np.random.default_rng(1)
    observation = world.reset(1)
    for _ in range(RANDOM_STEPS):
        if observation.episode_end:
            observation = world.reset()
        observation = world.step(world.spec.actions[int(actions.integers(len(world.spec.actions)))])
        rows = world.render_rows()
        assert sum(row.count(agent) for row in rows) == 1
        assert rows[observation.agent[0]][observation.agent[1]] == agent
        assert all(type(value) is int for value in observation.values)
        assert len(observation.values) == len(world.spec.value_names)
        assert type(observation.reward) is int
        for (r, c), glyph in observation.cells():
            assert rows[r][c] == glyph


@pytest.mark.parametrize("name", shipped_level_names())
def test_same_seed_and_actions_give_the_same_trajectory(name):
    assert random_play(name, seed=5, steps=300) == random_play(name, seed=5, steps=300)
    assert (random_play(name, seed=5, steps=200, slippery=0.3)
            == random_play(name, seed=5, steps=200, slippery=0.3))


def test_different_seeds_can_differ_where_food_respawns():
    def food_trajectory(seed: int) -> list:
        world = GridWorld(resolve_level("food"))
        world.reset(seed)
        actions = np.random.default_rng(0)  # the same actions for every seed
        return [world.step(world.spec.actions[int(actions.integers(4))]) for _ in range(400)]

    trajectories = [food_trajectory(seed) for seed in range(4)]
    assert any(trajectory != trajectories[0] for trajectory in trajectories[1:])


def test_trailing_whitespace_in_the_pong_file_does_not_matter():
    text = (LEVELS_DIR / "pong.level").read_text(encoding="utf-8")
    stripped = "\n".join(line.rstrip() for line in text.splitlines()) + "\n"
    header, art = text.split("map:\n")
    padded = header + "map:\n" + "\n".join(line.ljust(12) for line in art.splitlines()) + "\n"
    original = parse_level(text)
    for variant in (stripped, padded):
        level = parse_level(variant)
        assert level.rows == original.rows
        assert level.legend == original.legend
        assert level == original
    assert all(len(row) == 12 for row in original.rows)
    assert original.rows[3][11] == "c"


# --- the new levels can be won ------------------------------------------------------------

SOKOBAN_SOLUTION = ("left up*2 right down right up*2 right*4 down*2 right*2 up down*2 right up*3 "
                    "left*2 down left up")
MAZE_TO_BOTH_BATTERIES = ("down*2 right down*2 left down*2 right*3 down*2 left right*14 up*2 left "
                          "up*2 left*2 up*2 left*4 up*2 left right down*2 right*7 up*2 right")


def moves(text: str) -> list[str]:
    """``"up*2 left"`` as ``["up", "up", "left"]``."""
    return [name for word in text.split()
            for name, _, times in [word.partition("*")] for _ in range(int(times or 1))]


def test_sokoban_can_be_solved():
    world = GridWorld(resolve_level("sokoban"))
    world.reset(0)
    for action in moves(SOKOBAN_SOLUTION):
        observation = world.step(action)
    assert observation.episode_end and observation.values == (3,)
    assert "level complete" in observation.events


def test_maze_key_opens_the_door_to_the_battery():
    world = GridWorld(resolve_level("maze"))
    world.reset(0)
    for action in moves(MAZE_TO_BOTH_BATTERIES):
        world.step(action)
    assert world.board.count("battery") == 0
    assert world.board.count("door") == 0


def test_orchard_has_all_its_parts():
    level = resolve_level("orchard")
    assert (level.width, level.height) == (40, 20)
    assert {"food", "cat", "egg", "chicken", "fence", "trash"} <= set(level.object_names())


# --- levels/README.md ---------------------------------------------------------------------


def readme() -> str:
    return (LEVELS_DIR / "README.md").read_text(encoding="utf-8")


def table_row(kind: ObjectType) -> str:
    """The README's row for one object type, from the type's own facts."""
    if kind.agent:
        entry = "-"
    elif kind.bump is not None:
        entry = "its hook decides"
    elif kind.requires is not None:
        entry = f"enters if holding a {kind.requires}"
    else:
        entry = "enters" if kind.enterable else "blocked"
    score = f"{kind.score:+d}" if kind.score else ""
    if kind.collects:
        inventory = f"+1 {kind.collects}"
    elif kind.requires:
        inventory = f"-1 {kind.requires}"
    else:
        inventory = ", ".join(kind.items)
    moves = "yes" if kind.motion is not None else ""
    return (f"| `{kind.glyph}` | {kind.name} | {entry} | {score} | {inventory} | {moves} "
            f"| {kind.summary} |")


def test_readme_object_table_matches_the_object_types():
    rows = [line for line in readme().splitlines() if re.match(r"\| `.` \|", line)]
    assert rows == [table_row(kind) for kind in OBJECT_TYPES]


def test_readme_states_the_size_limits():
    from nace_cli.world import level

    text = readme()
    assert f"{level.MAX_COLS} columns (`MAX_COLS`)" in text
    assert f"{level.MAX_ROWS} rows (`MAX_ROWS`)" in text
    assert f"{level.MAX_FILE_BYTES // 1024} KiB (`MAX_FILE_BYTES`)" in text


def test_readme_example_is_a_working_level():
    example = readme().split("## Example", 1)[1].split("```")[1].lstrip("\n")
    level = parse_level(example, source="corridor.level")
    assert (level.name, level.view, level.episode_length) == ("corridor", (2, 1), 100)
    world = GridWorld(level)
    world.reset(0)
    for action in "right right down right right right up right".split():
        observation = world.step(action)
    assert observation.values == (1, 0)  # the battery collected, the key used on the door


def test_levels_ship_inside_the_package_folder():
    assert sorted(p.name for p in LEVELS_DIR.glob("*.level")) == sorted(
        entry.name for entry in shipped_levels_dir().iterdir() if entry.name.endswith(".level"))
