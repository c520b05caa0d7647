"""`nace run` and `nace rules` through the command line, each test in its own directory so that
.nace/ is written there."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from nace_cli.agent import knowledge_file
from nace_cli.agent.config import AgentConfig
from cli_errors import assert_one_line_error

SUMMARY_KEYS = {"level", "seed", "steps", "score", "inventory", "rules", "seconds",
                "steps_per_second", "behaviours"}
BEHAVIOURS = {"ACHIEVE", "CURIOUS", "EXPLORE", "BABBLE"}
RULE_LINE = re.compile(
    r"^<\(v=\[[-0-9,]*\], (c\[[- ]\d,[- ]\d\]='.', )+\^(\w+)\) => "
    r"\(v=\[[-0-9,]*\], c\[ 0, 0\]='.', R\(r\)=-?\d+\)> "
    r"\((\d\.\d\d), (\d\.\d\d)\) w\+=(\d+) w-=(\d+)$")




def run_json(nace, *args: str) -> dict:
    result = nace("run", "food", "--json", *args)
    assert result.exit_code == 0, result.output
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 1, result.stdout  # exactly one JSON object, nothing else on stdout
    figures = json.loads(lines[0])
    assert isinstance(figures, dict)
    return figures




# --- nace run ------------------------------------------------------------------------------


def test_run_json_prints_one_object_and_saves(nace, tmp_path):
    figures = run_json(nace, "--steps", "20", "--seed", "1")
    assert SUMMARY_KEYS <= set(figures)
    assert figures["level"] == "food" and figures["seed"] == 1 and figures["steps"] == 20
    assert isinstance(figures["score"], int) and figures["inventory"] == {}
    assert set(figures["behaviours"]) == BEHAVIOURS
    assert sum(figures["behaviours"].values()) == 20
    assert figures["rules"] >= 8
    assert figures["seconds"] >= 0 and figures["steps_per_second"] >= 0
    saved = tmp_path / ".nace" / "food.json"
    assert saved.is_file()
    loaded = knowledge_file.load(saved, "food")
    assert loaded.steps == 20
    assert len(loaded.knowledge.rules) == figures["rules"]


def test_the_same_run_twice_gives_the_same_figures(nace):
    first = run_json(nace, "--steps", "20", "--seed", "1")
    second = run_json(nace, "--steps", "20", "--seed", "1")  # over the file of the first
    for key in ("score", "steps", "behaviours", "rules", "first_reward_step"):
        assert first[key] == second[key], key


def test_run_headless_prints_a_summary(nace, tmp_path):
    result = nace("run", "food", "--steps", "10", "--headless")
    assert result.exit_code == 0, result.output
    assert "summary" in result.stdout
    for word in ("level", "food", "score", "rules", "behaviours", "ACHIEVE", ".nace/food.json"):
        assert word in result.stdout
    assert "step 1 " not in result.stdout  # no map frames
    assert (tmp_path / ".nace" / "food.json").is_file()


def test_no_save_writes_nothing(nace, tmp_path):
    assert run_json(nace, "--steps", "5", "--no-save")["steps"] == 5
    result = nace("run", "food", "--steps", "5", "--headless", "--no-save")
    assert result.exit_code == 0
    assert list(tmp_path.iterdir()) == []


def test_load_goes_on_from_saved_knowledge(nace, tmp_path):
    first = run_json(nace, "--steps", "30", "--seed", "2")
    path = tmp_path / ".nace" / "food.json"
    saved = knowledge_file.load(path)
    assert len(saved.knowledge.rules) == first["rules"]
    second = run_json(nace, "--steps", "10", "--seed", "5", "--load", str(path))
    assert second["rules"] >= len(saved.knowledge.rules)
    assert second["behaviours"]["BABBLE"] <= first["behaviours"]["BABBLE"]
    again = knowledge_file.load(path)  # saved back where it came from
    assert again.steps == 40
    assert set(saved.knowledge.rules) - set(again.knowledge.rules) <= set(again.knowledge.forgotten)


def test_save_path_writes_there(nace, tmp_path):
    figures = run_json(nace, "--steps", "5", "--save", "out/mine.json")
    target = tmp_path / "out" / "mine.json"
    assert target.is_file()
    assert knowledge_file.load(target, "food").steps == 5
    assert not (tmp_path / ".nace").exists()
    assert Path(figures["knowledge"]) == Path("out/mine.json")
    # loading from one file and saving to another leaves the first as it was
    before = target.read_bytes()
    run_json(nace, "--steps", "5", "--load", "out/mine.json", "--save", "out/next.json")
    assert target.read_bytes() == before
    assert knowledge_file.load(tmp_path / "out" / "next.json").steps == 10


def test_plain_output_has_no_escape_codes(nace):
    result = nace("run", "food", "--steps", "3")
    assert result.exit_code == 0, result.output
    assert "\x1b" not in result.output
    assert "step 1 " in result.stdout and "step 3 " in result.stdout  # a text frame per step
    assert "summary" in result.stdout


def test_an_interrupted_run_saves_what_was_learned_and_exits_130(nace, tmp_path, monkeypatch):
    from nace_cli.world.simulator import GridWorld

    real_step = GridWorld.step
    calls = []

    def step(self, action):
        calls.append(action)
        if len(calls) == 6:
            raise KeyboardInterrupt
        return real_step(self, action)

    monkeypatch.setattr(GridWorld, "step", step)
    result = nace("run", "food", "--steps", "50", "--json")
    assert result.exit_code == 130, result.output
    figures = json.loads(result.stdout.strip())
    assert figures["interrupted"] is True and figures["steps"] == 5
    saved = knowledge_file.load(tmp_path / ".nace" / "food.json", "food")
    assert saved.steps == 5 and len(saved.knowledge.rules) == figures["rules"]


# --- bad knowledge files -------------------------------------------------------------------


@pytest.fixture
def saved_file(nace, tmp_path) -> Path:
    run_json(nace, "--steps", "15", "--save", "good.json")
    return tmp_path / "good.json"


def corrupt(path: Path, how: str) -> Path:
    bad = path.with_name(f"{how}.json")
    text = path.read_text()
    data = json.loads(text)
    if how == "corrupt":
        bad.write_text(text.replace('"rules"', '"rules" :: [', 1))
    elif how == "truncated":
        bad.write_text(text[: len(text) // 2])
    elif how == "wrong-version":
        data["version"] = 99
        bad.write_text(json.dumps(data))
    elif how == "wrong-level":
        data["level"] = "maze"
        bad.write_text(json.dumps(data))
    elif how == "wrong-format":
        bad.write_text(json.dumps({"name": "not knowledge"}))
    elif how == "malformed-rule":
        data["rules"][0]["conditions"] = [[0, 0]]
        bad.write_text(json.dumps(data))
    return bad


@pytest.mark.parametrize("how, word", [
    ("corrupt", "JSON"), ("truncated", "JSON"), ("wrong-version", "version"),
    ("wrong-level", "maze"), ("wrong-format", "knowledge file"), ("malformed-rule", "rules"),
])
def test_a_bad_file_to_load_is_refused_and_left_alone(nace, saved_file, how, word):
    bad = corrupt(saved_file, how)
    before = bad.read_bytes()
    result = nace("run", "food", "--steps", "5", "--load", bad.name)
    line = assert_one_line_error(result, bad.name, word)
    assert line.startswith("nace: error:")
    assert bad.read_bytes() == before
    assert not Path(".nace").exists()
    # the same file through `nace rules` (except a level mismatch, which rules cannot see)
    if how != "wrong-level":
        assert_one_line_error(nace("rules", bad.name), bad.name)
        assert bad.read_bytes() == before


@pytest.mark.parametrize("content", ["my notes, not knowledge\n", '{"some": "json"}\n', ""])
def test_save_over_a_file_that_is_not_knowledge_is_refused(nace, tmp_path, content):
    other = tmp_path / "notes.json"
    other.write_text(content)
    result = nace("run", "food", "--steps", "5", "--save", "notes.json")
    assert_one_line_error(result, "notes.json", "refusing")
    assert other.read_text() == content


def test_save_into_a_directory_is_refused(nace, tmp_path):
    (tmp_path / "somewhere").mkdir()
    result = nace("run", "food", "--steps", "5", "--save", "somewhere")
    assert_one_line_error(result, "somewhere", "directory")
    assert list((tmp_path / "somewhere").iterdir()) == []


def test_a_corrupt_default_file_is_not_overwritten(nace, tmp_path):
    (tmp_path / ".nace").mkdir()
    default = tmp_path / ".nace" / "food.json"
    default.write_text('{"format": "nace-knowledge", "version": 1, "level": "food", "rul')
    before = default.read_bytes()
    assert_one_line_error(nace("run", "food", "--steps", "5", "--json"), "food.json")
    assert default.read_bytes() == before


def test_a_missing_file_to_load(nace):
    assert_one_line_error(nace("run", "food", "--steps", "5", "--load", "nowhere.json"),
                          "nowhere.json")


def test_a_rule_out_of_reach_in_a_loaded_file_is_an_error_not_a_crash(nace, saved_file):
    data = json.loads(saved_file.read_text())
    data["rules"][0]["conditions"] = [[100, 0, "x"], [0, 0, " "]]
    bad = saved_file.with_name("far.json")
    bad.write_text(json.dumps(data))
    result = nace("run", "food", "--steps", "30", "--load", bad.name, "--no-save")
    assert_one_line_error(result, bad.name)


# --- nace rules ----------------------------------------------------------------------------


@pytest.fixture
def learned(nace, tmp_path) -> dict:
    """A run whose rules are in .nace/, some confirmed often and some not."""
    return run_json(nace, "--steps", "40", "--seed", "0")


def test_rules_dump_prints_the_latest_file_in_the_papers_notation(nace, learned):
    result = nace("rules", "--dump")
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[0].startswith("# ") and ".nace/food.json" in lines[0]
    assert f"of {learned['rules']} rules of level 'food' after 40 steps" in lines[0]
    headers = [line for line in lines if line.startswith("## ")]
    assert headers == sorted(headers) and len(headers) == len(set(headers))
    assert set(headers) <= {"## ^left", "## ^right", "## ^up", "## ^down"}
    rule_lines = [line for line in lines[1:] if line and not line.startswith("## ")]
    assert len(rule_lines) == learned["rules"]
    current = None
    expectations: dict[str, list[float]] = {}
    for line in lines[1:]:
        if line.startswith("## ^"):
            current = line[4:]
            continue
        if not line:
            continue
        match = RULE_LINE.match(line)
        assert match, line
        assert match.group(2) == current  # grouped under the header of its action
        f, c, wplus, wminus = (float(match.group(3)), float(match.group(4)),
                               int(match.group(5)), int(match.group(6)))
        half = 0.005 + 1e-9  # printed to two decimals: 7/8 shows as 0.88
        assert c == pytest.approx((wplus + wminus) / (wplus + wminus + 1), abs=half)
        assert f == pytest.approx(wplus / (wplus + wminus), abs=half)
        expectations.setdefault(current, []).append((f - 0.5) * c + 0.5)
    for values in expectations.values():  # best first
        assert values == sorted(values, reverse=True) or \
            all(abs(a - b) < 0.01 for a, b in zip(values, sorted(values, reverse=True)))


def test_rules_json(nace, learned):
    result = nace("rules", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["level"] == "food" and data["steps"] == 40
    assert Path(data["file"]) == Path(".nace/food.json")
    assert len(data["rules"]) == learned["rules"]
    for entry in data["rules"]:
        assert entry["notation"].startswith("<(v=[")
        total = entry["positive"] + entry["negative"]
        assert entry["confidence"] == pytest.approx(total / (total + 1), abs=1e-4)
        assert entry["expectation"] == pytest.approx(
            (entry["frequency"] - 0.5) * entry["confidence"] + 0.5, abs=1e-3)


def test_rules_of_one_action(nace, learned):
    result = nace("rules", "--action", "right")
    assert result.exit_code == 0
    lines = [line for line in result.stdout.splitlines()[1:] if line]
    assert lines[0] == "## ^right"
    assert all("^right)" in line for line in lines[1:]) and len(lines) > 1
    data = json.loads(nace("rules", "--json", "--action", "right").stdout)
    assert data["rules"] and {entry["action"] for entry in data["rules"]} == {"right"}
    assert json.loads(nace("rules", "--json", "--action", "jump").stdout)["rules"] == []


def test_rules_with_a_least_expectation(nace, learned):
    everything = json.loads(nace("rules", "--json").stdout)["rules"]
    assert any(entry["expectation"] < 0.9 for entry in everything)
    strong = json.loads(nace("rules", "--json", "--min-expectation", "0.9").stdout)["rules"]
    assert strong and len(strong) < len(everything)
    assert all(entry["expectation"] >= 0.9 for entry in strong)
    assert len(strong) == sum(entry["expectation"] >= 0.9 for entry in everything)
    text = nace("rules", "--dump", "--min-expectation", "0.9").stdout
    assert text.splitlines()[0].startswith(f"# {len(strong)} of {len(everything)} rules")


def test_rules_of_a_given_file(nace, tmp_path, learned):
    run_json(nace, "--steps", "5", "--save", "other.json")
    result = nace("rules", "other.json", "--json")
    assert json.loads(result.stdout)["steps"] == 5
    latest = json.loads(nace("rules", "--json").stdout)  # still the one in .nace/
    assert Path(latest["file"]) == Path(".nace/food.json") and latest["steps"] == 40


def test_rules_without_any_saved_knowledge(nace):
    result = nace("rules", "--dump")
    line = assert_one_line_error(result, ".nace")
    assert "nace run" in line
    assert not Path(".nace").exists()


def test_the_agent_options_reach_its_config(nace, tmp_path):
    run_json(nace, "--steps", "3", "--horizon", "7", "--threshold", "0.6",
             "--no-spatial-equivariance", "--no-rotations", "--no-encounter-curiosity",
             "--no-paid-shortcuts", "--no-stale-after-gain", "--save", tmp_path / "k.json")
    config = json.loads((tmp_path / "k.json").read_text())["config"]
    assert config["horizon"] == 7 and config["threshold"] == 0.6
    assert config["spatial_equivariance"] is False and config["rotations"] is False
    assert config["encounter_curiosity"] is False and config["paid_shortcuts"] is False
    assert config["stale_after_gain"] is False


def test_every_agent_option_defaults_to_the_config_default(nace, tmp_path):
    run_json(nace, "--steps", "1", "--save", tmp_path / "k.json")
    config = json.loads((tmp_path / "k.json").read_text())["config"]
    assert config == AgentConfig().as_dict()


@pytest.mark.parametrize("args, words", [
    (["run"], ["Missing argument", "nace run --help"]),
    (["run", "food", "--bogus"], ["No such option: --bogus"]),
    (["run", "food", "--steps", "0"], ["--steps"]),
    (["run", "food", "--seed", "-1"], ["--seed"]),
    (["eval", "food", "--seed", "-1"], ["--seed"]),
    (["nonsense"], ["nonsense"]),
])
def test_misused_options_are_one_line_and_exit_2(args, words, capsys):
    from nace_cli.cli import main

    with pytest.raises(SystemExit) as stopped:
        main(args)
    assert stopped.value.code == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("nace: error: "), captured.err
    assert all(word in lines[0] for word in words)
    assert captured.out == ""


def test_nace_alone_prints_the_help(capsys):
    from nace_cli.cli import main

    with pytest.raises(SystemExit) as stopped:
        main([])
    assert stopped.value.code == 0
    assert "Usage: nace" in capsys.readouterr().out


def test_paper_runs_the_papers_agent(nace, tmp_path):
    """`--paper` turns off every addition that has a switch, whatever else is given, and the
    knowledge file says so; the run is then another run than the default's."""
    from nace_cli.agent.config import PAPER_SETTINGS, AgentConfig

    result = nace("run", "food", "--steps", "120", "--seed", "1", "--json", "--paper",
                  "--horizon", "60", "--save", "paper.json")
    assert result.exit_code == 0, result.output
    config = json.loads((tmp_path / "paper.json").read_text())["config"]
    assert {name: config[name] for name in PAPER_SETTINGS} == PAPER_SETTINGS
    assert config["horizon"] == 60  # other options still count
    assert AgentConfig().as_paper() != AgentConfig()
    default = nace("run", "food", "--steps", "120", "--seed", "1", "--json", "--horizon", "60",
                   "--no-save")
    assert json.loads(default.stdout)["behaviours"] != json.loads(result.stdout)["behaviours"]


def test_levels_lists_every_shipped_level_in_aligned_columns(nace):
    lines = nace("levels").stdout.splitlines()
    header = lines[0]
    assert header.split() == ["name", "size", "objects", "description"]
    assert set(lines[1]) == {"-"}
    row = next(line for line in lines if line.startswith("food-with-cat "))
    assert row.index("12 x 7") == header.index("size")
    assert row.index("wall") == header.index("objects")
    names = {line.split()[0] for line in lines[2:] if line and not line.startswith(" ")}
    assert {"food", "soccer", "sokoban", "orchard", "maze"} <= names


def test_a_text_table_wraps_long_cells_within_their_columns():
    from nace_cli.cli import text_table

    lines = text_table([("a", "b"), ("one two three four", "x " * 15)], width=30, widest=8)
    assert lines[0] == "a         b"
    assert lines[2] == "one two   x x x x x x x x x x"  # the last column gets what is left
    assert lines[3] == "three     x x x x x"
    assert lines[4] == "four"
    assert all(len(line) <= 30 for line in lines)
