"""Knowledge files: a save and load round trip, atomic writes, and every way a file can be bad
reported as a KnowledgeError that names the file."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from nace_cli import atomic
from nace_cli.agent import knowledge_file
from nace_cli.agent.config import AgentConfig
from nace_cli.agent.hypothesizer import Focus, Knowledge
from nace_cli.agent.knowledge_file import FORMAT, VERSION, SavedKnowledge, load, save, snapshot
from nace_cli.agent.rules import Evidence, Rule
from nace_cli.errors import KnowledgeError
from nace_cli.runner import prepare, run
from nace_cli.world import resolve_level


@pytest.fixture(scope="module")
def learned() -> SavedKnowledge:
    """What a real agent learned in 60 steps of the food level."""
    config = AgentConfig(horizon=50)
    env, agent = prepare(resolve_level("food"), config, seed=2)
    run(env, agent, 60, seed=2)
    assert len(agent.knowledge.rules) >= 16
    return snapshot("food", agent.knowledge, agent.focus, config, 60)


def hand_made() -> SavedKnowledge:
    """Knowledge with every kind of field: inventory, reward, a place, forgotten rules."""
    knowledge = Knowledge()
    door = Rule("right", (1, 0), ((0, -1, "x"), (0, 0, "D")), "x", 0, (0, 0))
    food = Rule("up", (0, 0), ((0, 0, "f"), (1, 0, "x")), "x", 1, (0, 0))
    placed = Rule("left", (0, 0), ((0, 0, " "), (0, 1, "x")), "x", 0, (0, 0), where=(2, 5))
    knowledge.rules = {door: Evidence(7, 2), food: Evidence(20, 0), placed: Evidence(1, 0)}
    knowledge.forgotten = {Rule("down", (0, 0), ((-1, 0, "x"), (0, 0, "o")), "x", 0, (0, 0)):
                           Evidence(1, 5)}
    knowledge.losses_end_episodes = True
    focus = Focus()
    focus.members = {"x": 12, "v": 3, "f": 0}
    focus.self_counts = {"x": 40, " ": 1}
    return SavedKnowledge("keys-and-doors", knowledge, focus, AgentConfig(threshold=0.6).as_dict(),
                          123)


def evidence_of(knowledge: Knowledge) -> tuple[dict, dict]:
    return ({r: (e.positive, e.negative) for r, e in knowledge.rules.items()},
            {r: (e.positive, e.negative) for r, e in knowledge.forgotten.items()})


# --- round trip ----------------------------------------------------------------------------


@pytest.mark.parametrize("which", ["learned", "hand-made"])
def test_save_then_load_gives_back_what_was_saved(tmp_path, learned, which):
    saved = learned if which == "learned" else hand_made()
    path = tmp_path / "k.json"
    save(saved, path)
    back = load(path)
    assert back.level == saved.level
    assert back.steps == saved.steps
    assert back.config == saved.config
    assert evidence_of(back.knowledge) == evidence_of(saved.knowledge)
    assert back.focus.members == saved.focus.members
    assert back.focus.self_counts == saved.focus.self_counts
    assert back.focus.value == saved.focus.value
    assert back.knowledge.losses_end_episodes == saved.knowledge.losses_end_episodes
    assert back.saved  # a time stamp
    # and once more: a loaded file saves to the same content
    again = tmp_path / "again.json"
    save(back, again)
    first, second = json.loads(path.read_text()), json.loads(again.read_text())
    first.pop("saved"), second.pop("saved")
    assert first == second


def test_a_file_that_does_not_say_whether_losses_end_episodes(tmp_path, learned):
    """Files written before the field was kept: a loss they know of may have ended episodes
    (lava), so no loss is paid for; without any known loss nothing is assumed."""
    data = valid_json(learned)
    del data["losses_end_episodes"]
    assert not load(write(tmp_path / "k.json", data)).knowledge.losses_end_episodes
    data["rules"].append(entry(learned, reward=-1))
    assert load(write(tmp_path / "k.json", data)).knowledge.losses_end_episodes


def test_loaded_rules_are_equal_to_the_originals(tmp_path):
    saved = hand_made()
    save(saved, tmp_path / "k.json")
    back = load(tmp_path / "k.json", level="keys-and-doors")
    placed = next(r for r in back.knowledge.rules if r.where is not None)
    assert placed.where == (2, 5)  # (row, column), kept apart from the (x, y) of the file
    assert set(back.knowledge.rules) == set(saved.knowledge.rules)
    for rule, evidence in back.knowledge.rules.items():
        assert evidence.expectation == pytest.approx(saved.knowledge.rules[rule].expectation)


def test_the_file_is_json_with_format_version_and_offsets_as_dx_dy(tmp_path):
    saved = hand_made()
    path = tmp_path / "k.json"
    save(saved, path)
    data = json.loads(path.read_text(encoding="utf-8"))
    assert data["format"] == FORMAT == "nace-knowledge"
    assert data["version"] == VERSION == 1
    assert data["level"] == "keys-and-doors"
    assert data["steps"] == 123
    assert len(data["rules"]) == 3 and len(data["forgotten"]) == 1
    door = next(entry for entry in data["rules"] if entry["action"] == "right")
    assert door["conditions"] == [[-1, 0, "x"], [0, 0, "D"]]  # [dx, dy, glyph]
    assert (door["positive"], door["negative"]) == (7, 2)
    assert door["inventory"] == [1, 0] and door["inventory_after"] == [0, 0]
    placed = next(entry for entry in data["rules"] if entry["where"] is not None)
    assert placed["where"] == [5, 2]  # [x, y]


# --- atomic writes -------------------------------------------------------------------------


def test_saving_leaves_no_temporary_file(tmp_path, learned):
    path = tmp_path / "deep" / "er" / "k.json"
    save(learned, path)
    save(learned, path)
    assert sorted(p.name for p in path.parent.iterdir()) == ["k.json"]


def test_saving_replaces_an_existing_file(tmp_path, learned):
    path = tmp_path / "k.json"
    path.write_text(json.dumps({"format": FORMAT, "padding": "z" * 100_000}))
    save(learned, path)
    once = path.read_bytes()
    assert len(once) < 100_000
    load(path)
    save(learned, path)
    twice = path.read_bytes()
    assert len(twice) == len(once)  # not appended
    assert json.loads(twice)["rules"] == json.loads(once)["rules"]


def test_saving_renames_a_new_file_over_the_old_one(tmp_path, learned):
    """A reader that opened the old file reads the old file to its end: the new content is
    written elsewhere and renamed into place, never written into the file being read."""
    path = tmp_path / "k.json"
    save(hand_made(), path)
    old = path.read_bytes()
    with open(path, "rb") as reader:
        save(learned, path)
        assert reader.read() == old
    assert path.read_bytes() != old
    assert load(path).level == "food"


def test_a_failed_save_keeps_the_old_file_and_cleans_up(tmp_path, learned, monkeypatch):
    path = tmp_path / "k.json"
    save(hand_made(), path)
    old = path.read_bytes()

    def no_rename(source, target):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", no_rename)
    with pytest.raises(KnowledgeError) as error:
        save(learned, path)
    assert str(path) in str(error.value)
    assert path.read_bytes() == old
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k.json"]


def test_saving_into_a_directory_that_cannot_be_made_names_the_file(tmp_path, learned):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    target = blocker / "k.json"
    with pytest.raises(KnowledgeError) as error:
        save(learned, target)
    assert str(target) in str(error.value)
    assert blocker.read_text() == "not a directory"


# --- bad files -----------------------------------------------------------------------------


def valid_json(learned: SavedKnowledge) -> dict:
    return knowledge_file.to_json(learned)


def write(path: Path, data) -> Path:
    path.write_text(data if isinstance(data, str) else json.dumps(data), encoding="utf-8")
    return path


def assert_refused(path: Path, *words: str, level: str | None = None) -> KnowledgeError:
    before = path.read_bytes() if path.is_file() else None
    with pytest.raises(KnowledgeError) as caught:
        load(path, level)
    message = str(caught.value)
    assert str(path) in message
    assert "\n" not in message
    for word in words:
        assert word in message
    if before is not None:
        assert path.read_bytes() == before  # loading never changes the file
    return caught.value


def test_a_missing_file(tmp_path):
    assert_refused(tmp_path / "nothing.json", "no such")


def test_a_directory(tmp_path):
    (tmp_path / "dir.json").mkdir()
    assert_refused(tmp_path / "dir.json", "directory")


@pytest.mark.parametrize("text", ["", "   \n\n"])
def test_an_empty_file(tmp_path, text):
    assert_refused(write(tmp_path / "empty.json", text), "empty")


def test_a_truncated_file(tmp_path, learned):
    path = tmp_path / "k.json"
    save(learned, path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    error = assert_refused(path, "JSON")
    assert error.line is not None  # where the text stops making sense


@pytest.mark.parametrize("text", ["{not json", '{"format": "nace-knowledge",}', "[1, 2",
                                  "\x00\x01garbage"])
def test_corrupt_json(tmp_path, text):
    assert_refused(write(tmp_path / "bad.json", text), "JSON")


def test_not_utf8(tmp_path):
    path = tmp_path / "bad.json"
    path.write_bytes(b'{"format": "\xff\xfe"}')
    assert_refused(path, "UTF-8")


@pytest.mark.parametrize("data", [[], 42, None, {"version": 1},
                                  {"format": "something-else", "version": 1, "level": "food"}])
def test_a_wrong_format(tmp_path, data):
    assert_refused(write(tmp_path / "other.json", data), "not a knowledge file")


@pytest.mark.parametrize("version", [0, 2, "1", None])
def test_a_wrong_version(tmp_path, learned, version):
    data = valid_json(learned)
    data["version"] = version
    assert_refused(write(tmp_path / "k.json", data), "version")


def test_a_wrong_level(tmp_path, learned):
    path = tmp_path / "k.json"
    save(learned, path)
    assert load(path, level="food").level == "food"
    assert_refused(path, "'food'", "'maze'", level="maze")


def entry(learned: SavedKnowledge, **changes) -> dict:
    rule = dict(valid_json(learned)["rules"][0])
    for key, value in changes.items():
        if value is KeyError:
            del rule[key]
        else:
            rule[key] = value
    return rule


MALFORMED = {
    "not an object": ["a rule"],
    "no action": {"action": KeyError},
    "action not a string": {"action": 3},
    "no conditions": {"conditions": KeyError},
    "empty conditions": {"conditions": []},
    "condition of two": {"conditions": [[0, 0]]},
    "offset not a number": {"conditions": [["0", 0, "x"]]},
    "glyph of two characters": {"conditions": [[0, 0, "xx"], [1, 0, " "]]},
    "result not a glyph": {"result": ""},
    "reward a string": {"reward": "1"},
    "negative evidence below zero": {"negative": -1},
    "evidence a float": {"positive": 1.5},
    "inventory not a list": {"inventory": 3},
    "where of one number": {"where": [1]},
    "conditions a number": {"conditions": 5},
}


@pytest.mark.parametrize("case", list(MALFORMED))
def test_a_malformed_rule_entry(tmp_path, learned, case):
    data = valid_json(learned)
    change = MALFORMED[case]
    bad = change[0] if isinstance(change, list) else entry(learned, **change)
    data["rules"] = data["rules"][:2] + [bad] + data["rules"][2:]
    error = assert_refused(write(tmp_path / "k.json", data), "rules entry 3")
    assert "malformed" in error.message


@pytest.mark.parametrize("change, words", [
    ({"rules": {"a": 1}}, ['"rules"']),
    ({"forgotten": 7}, ['"forgotten"']),
    ({"focus": [1, 2]}, ['"focus"']),
    ({"focus": {"members": {"x": "many"}}}, ['"focus"']),
    ({"config": "fast"}, ['"config"']),
    ({"steps": -4}, ['"steps"']),
    ({"steps": "ten"}, ['"steps"']),
    ({"level": 5}, ['"level"']),
    ({"losses_end_episodes": "yes"}, ['"losses_end_episodes"']),
])
def test_other_malformed_fields(tmp_path, learned, change, words):
    data = valid_json(learned)
    data.update(change)
    assert_refused(write(tmp_path / "k.json", data), *words)


@pytest.mark.parametrize("conditions", [[[100, 0, "x"], [0, 0, " "]],
                                        [[0, -9, "x"], [0, 0, " "]]])
def test_a_rule_with_an_offset_out_of_reach_is_refused(tmp_path, learned, conditions):
    data = valid_json(learned)
    data["rules"].append(entry(learned, conditions=conditions))
    assert_refused(write(tmp_path / "k.json", data), "rules entry")
