"""nace levels as Gymnasium environments, and deep-RL baselines measured as `nace eval`
measures the agent."""

from __future__ import annotations

import csv
import json
import sys
import warnings

import pytest

from cli_errors import assert_one_line_error
from nace_cli.world.level import shipped_level_names

gymnasium = pytest.importorskip("gymnasium")


@pytest.mark.parametrize("name", shipped_level_names())
def test_every_shipped_level_is_a_gymnasium_environment_that_passes_its_checker(name):
    from gymnasium.utils.env_checker import check_env
    env = gymnasium.make(f"nace_cli.adapters.gym:nace/{name}-v0", render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []
    observation, _ = env.reset(seed=4)
    assert observation["view"].shape == env.unwrapped.window_shape
    frame = env.render()
    assert frame.dtype.name == "uint8" and frame.shape[2] == 3


def test_the_same_seed_gives_the_episode_of_nace_runs_world():
    from nace_cli.adapters import gym as nace_gym
    from nace_cli.world.level import resolve_level
    from nace_cli.world.simulator import GridWorld
    env = nace_gym.make("soccer")
    world = GridWorld(resolve_level("soccer"))
    observation, _ = env.reset(seed=9)
    seen = world.reset(9)
    actions = [0, 3, 3, 1, 2, 1, 1, 1, 0, 2] * 6
    scores = []
    for action in actions:
        assert (observation["view"] == env.unwrapped._encode(seen)["view"]).all()
        observation, reward, terminated, truncated, _ = env.step(action)
        seen = world.step(world.spec.actions[action])
        assert reward == seen.reward and not (terminated or truncated)
        scores.append(int(observation["values"][0]))
    assert scores[-1] == seen.values[0]
    ansi = gymnasium.make("nace/soccer-v0", render_mode="ansi")
    ansi.reset(seed=9)
    fresh = GridWorld(resolve_level("soccer"))
    fresh.reset(9)
    assert ansi.render() == "\n".join(fresh.render_rows()) + "\n"


def test_the_view_is_the_agents_window_centred_on_it():
    from nace_cli.adapters import gym as nace_gym
    from nace_cli.world.generate import generate
    from nace_cli.world.level import parse_level
    env = nace_gym.make(parse_level(generate("food", 9, 6, 2)))
    observation, info = env.reset(seed=1)
    rows, cols = env.unwrapped.window_shape
    agent = env.unwrapped.codes[env.unwrapped.level.glyph_of("agent")]
    assert observation["view"][rows // 2, cols // 2] == agent
    assert (observation["view"] == 0).any() == (
        info["agent"][0] < rows // 2 or info["agent"][1] < cols // 2
        or info["agent"][0] + rows // 2 >= env.unwrapped.level.height
        or info["agent"][1] + cols // 2 >= env.unwrapped.level.width)


def test_an_episode_ends_as_the_level_says():
    from nace_cli.adapters import gym as nace_gym
    from nace_cli.world.generate import generate
    from nace_cli.world.level import parse_level
    env = nace_gym.make(parse_level(generate("sokoban", 10, 7, 1)))  # 300 steps an episode
    env.reset(seed=1)
    length = env.unwrapped.level.episode_length
    ends = [env.step(0)[2:4] for _ in range(length)]
    assert ends[-1] == (False, True) and all(end == (False, False) for end in ends[:-1])


# --- baselines ------------------------------------------------------------------------------
def rows_of(path):
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def test_a_ppo_run_writes_the_csv_of_nace_eval_that_nace_plot_reads(nace, tmp_path):
    pytest.importorskip("stable_baselines3")
    result = nace("baseline", "ppo", "minigrid:MiniGrid-Empty-5x5-v0", "--timesteps", "2048",
                  "--out", "ppo.csv", "--json")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["algorithm"] == "ppo" and summary["runs"] == 1 and summary["episodic"]
    rows = rows_of(tmp_path / "ppo.csv")
    assert list(rows[0]) == ["run", "seed", "timestep", "episode", "length", "reward"]
    assert [int(r["episode"]) for r in rows] == list(range(1, len(rows) + 1))
    ends = [int(r["timestep"]) for r in rows]
    assert ends == sorted(ends) and ends[-1] <= 2048
    assert all(int(r["length"]) <= 100 for r in rows)  # Empty-5x5 times out at 100 steps
    assert sum(int(r["length"]) for r in rows) == ends[-1]
    assert nace("eval", "minigrid:MiniGrid-Empty-5x5-v0", "--timesteps", "300", "--runs", "1",
                "--out", "nace.csv").exit_code == 0
    plotted = nace("plot", "nace.csv", "ppo.csv")
    assert plotted.exit_code == 0, plotted.output
    assert "nace" in plotted.stdout and "ppo" in plotted.stdout


def test_the_same_seed_trains_the_same_run(tmp_path):
    pytest.importorskip("stable_baselines3")
    from nace_cli.study.baselines import BaselineSettings, train_run
    settings = BaselineSettings("a2c", "food", timesteps=400, seed=3)
    first, second = (train_run(settings, 1, lambda done: None) for _ in range(2))
    assert first.episodes == second.episodes
    assert [e.timestep for e in first.episodes] == [100, 200, 300, 400]
    assert {e.episode for e in first.episodes} == {0}  # windows: food's episodes never end


def test_a_training_run_leaves_no_log_folder_in_the_temporary_directory(tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3")
    import tempfile
    from nace_cli.study.baselines import BaselineSettings, train_run
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    monkeypatch.setattr(tempfile, "tempdir", None)  # read TMPDIR again
    train_run(BaselineSettings("ppo", "food", timesteps=100, seed=1), 1, lambda done: None)
    made = [path.name for path in tmp_path.iterdir()]
    assert [name for name in made if name.startswith("SB3")] == []  # torch's one cache stays


def test_a_bad_baseline_is_one_line(nace):
    assert_one_line_error(nace("baseline", "sac", "food"), "no algorithm 'sac'",
                          "ppo, a2c, dqn, trpo")
    assert_one_line_error(nace("baseline", "ppo", "no-such-level"), "no-such-level")


def test_without_the_extra_a_baseline_is_one_line_naming_it(nace, monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)
    assert_one_line_error(nace("baseline", "ppo", "food"), "'baselines' extra")


def test_a_log_timestep_axis_where_the_budgets_differ_tenfold():
    from nace_cli.study.evaluation import CurvePoint
    from nace_cli.study.plotting import log_timesteps

    def curve(end):
        return [CurvePoint(end, 0.5, 0.4, 0.6, 3)]
    assert log_timesteps({"nace": curve(1000), "ppo": curve(100_000)})
    assert not log_timesteps({"nace": curve(1000), "other": curve(2000)})


def test_stopped_a_baseline_writes_the_runs_that_had_finished(nace, tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3")
    from nace_cli.study import baselines
    real = baselines.train_run

    def second_run_interrupted(settings, run, report):
        if run == 2:
            raise KeyboardInterrupt
        return real(settings, run, report)
    monkeypatch.setattr(baselines, "train_run", second_run_interrupted)
    result = nace("baseline", "a2c", "food", "--timesteps", "200", "--runs", "3", "--out",
                  "a2c.csv")
    assert result.exit_code == 130
    assert "the 1 finished runs are in a2c.csv" in result.stderr
    assert {row["run"] for row in rows_of(tmp_path / "a2c.csv")} == {"1"}
