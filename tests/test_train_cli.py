"""Training from the command line, the trained policy as a controller, and the training plot."""

from pathlib import Path

import pytest
from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.cli.train import read_training_config
from marine_marl.env import World
from marine_marl.errors import InputError
from marine_marl.learning.train import train
from marine_marl.learning.vec_env import PointGoalVecEnv
from marine_marl.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    cfg = out / "small.yaml"
    cfg.write_text("waters:\n  n_envs: 8\n  ts_counts: [1, 2]\nlearner:\n  n_steps: 32\n")
    res = CliRunner().invoke(
        main, ["train", "--algo", "ppo-gru", "--config", str(cfg), "--steps", "500", "--seed", "3", "--out", str(out)]
    )
    assert res.exit_code == 0, res.output
    return out


def test_train_writes_logs_and_checkpoint(run_dir):
    rows = (run_dir / "progress.csv").read_text().splitlines()
    assert rows[0].startswith("iteration,env_steps")
    assert len(rows) == 1 + 2  # 2 iterations of 8 x 32 steps
    assert (run_dir / "checkpoint.pt").is_file()
    assert any((run_dir / "tb").iterdir())


def test_resume_continues_the_count(run_dir, tmp_path):
    cfg = tmp_path / "small.yaml"
    cfg.write_text("waters:\n  n_envs: 8\n  ts_counts: [1, 2]\nlearner:\n  n_steps: 32\n")
    res = CliRunner().invoke(
        main,
        [
            "train",
            "--algo",
            "ppo-gru",
            "--config",
            str(cfg),
            "--steps",
            "768",
            "--seed",
            "3",
            "--out",
            str(run_dir),
            "--resume",
        ],
    )
    assert res.exit_code == 0, res.output
    assert (run_dir / "progress.csv").read_text().splitlines()[-1].startswith("3,768,")


def test_trained_policy_drives_a_scenario(run_dir, tmp_path):
    res = CliRunner().invoke(
        main,
        [
            "run",
            str(SCENARIOS / "table3_head_on.yaml"),
            "--agent",
            f"os=policy:{run_dir / 'checkpoint.pt'}",
            "--out",
            str(tmp_path),
        ],
    )
    assert res.exit_code == 0, res.output
    assert '"controller": "policy:' in (tmp_path / "metrics.json").read_text()


def test_checkpoint_from_another_layout_is_refused(tmp_path):
    toy = train(
        "ppo-mlp", lambda: PointGoalVecEnv(4), steps=64, out_dir=tmp_path, config={"n_steps": 16}, progress=False
    )
    sc = load_scenario(SCENARIOS / "table3_head_on.yaml")
    ships = [
        s.model_copy(update={"controller": f"policy:{toy['checkpoint']}"}) if s.id == "os" else s for s in sc.ships
    ]
    bad = sc.model_copy(update={"ships": ships})
    with pytest.raises(InputError) as e:
        World([bad])
    assert "checkpoint.pt" in str(e.value)
    assert "42" in str(e.value)


def test_bad_training_config_is_located(tmp_path):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("waters:\n  n_envs: 0\n")
    res = CliRunner().invoke(main, ["train", "--algo", "ppo-mlp", "--config", str(cfg), "--out", str(tmp_path)])
    assert res.exit_code == 1
    assert "waters.n_envs" in res.output


def test_plot_training(run_dir, tmp_path):
    out = tmp_path / "fig8.png"
    res = CliRunner().invoke(main, ["plot-training", str(run_dir), "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "ppo-gru: 1 run(s)" in res.output
    assert "converged at none: too few iterations" in res.output  # the Table 7 experiment's criterion
    assert out.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    "text,key,problem",
    [
        ("waters: {}\nlarner: {}\n", "larner", "unknown section; a training config has waters and learner"),
        ("waters: 3\n", "waters", "valid dictionary"),
        ("waters: {n_envs: many}\n", "waters.n_envs", "valid integer"),
        ("waters: {env: {radar: {lines: 9}}}\n", "waters.env.radar.lines", "unknown setting 'lines'; known: n_lines"),
        ("waters: {generator: {waters: {isles: 2}}}\n", "waters.generator.waters.isles", "unknown setting 'isles'"),
        ("waters: {goal: {max_nm: -1}}\n", "waters.goal.max_nm", "greater than 0"),
        ("learner: [1]\n", "learner", "must be a mapping"),
        ("learner: {gama: 0.9}\n", "learner.gama", "unknown setting 'gama'; known: torso,"),
        ("learner: {gamma: high}\n", "learner.gamma", "valid number"),
        ("learner: {head_sizes: [64, wide]}\n", "learner.head_sizes[1]", "valid integer"),
        ("learner: {torso: lstm}\n", "learner.torso", "ppo-gru has a gru torso, not 'lstm'"),
        ("learner: {lr_anneal_steps: [9, 3]}\n", "learner.lr_anneal_steps", "0 <= from < to"),
    ],
)
def test_every_bad_training_setting_is_located(tmp_path, text, key, problem):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(text)
    with pytest.raises(InputError) as e:
        read_training_config(str(cfg), "ppo-gru")
    assert (e.value.file, e.value.key) == (str(cfg), key)
    assert problem in e.value.problem
    res = CliRunner().invoke(main, ["train", "--algo", "ppo-gru", "--config", str(cfg), "--out", str(tmp_path / "o")])
    assert res.exit_code == 1
    assert f"{cfg}: {key}: " in res.output
    assert not (tmp_path / "o").exists()


def test_a_ddpg_setting_is_checked_against_ddpg(tmp_path):
    cfg = tmp_path / "ddpg.yaml"
    cfg.write_text("learner: {tau: 0.01, learning_rate: 0.001}\n")
    with pytest.raises(InputError, match="unknown setting 'learning_rate'; known: hidden_sizes") as e:
        read_training_config(str(cfg), "ddpg")
    assert e.value.key == "learner.learning_rate"
