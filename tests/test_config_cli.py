"""``marine-marl config show``: the commented YAML of every setting reads back as the defaults, and every config
field in the tree has a description."""

import pytest
import yaml
from click.testing import CliRunner
from pydantic import BaseModel

from marine_marl.cli import main
from marine_marl.cli.train import ALGOS, read_training_config
from marine_marl.controllers.apf import ApfConfig
from marine_marl.controllers.dwa import DwaConfig
from marine_marl.controllers.scripted import ColregsConfig
from marine_marl.controllers.vo import VoConfig
from marine_marl.env.config import EnvConfig, read_env_config
from marine_marl.env.training import TrainingWatersConfig
from marine_marl.learning.checkpoint import make_config
from marine_marl.learning.ddpg import DDPGConfig
from marine_marl.learning.ppo import PPOConfig


def _show(*args) -> str:
    res = CliRunner().invoke(main, ["config", "show", *args])
    assert res.exit_code == 0, res.output
    return res.output


def _assert_every_setting_commented(text: str):
    lines = text.splitlines()
    for before, line in zip(lines, lines[1:]):
        if not line.lstrip().startswith("#") and not line.endswith(":"):  # a leaf setting
            assert before.lstrip().startswith("#"), f"no description above {line.strip()!r}"
    assert max(len(line) for line in lines if line.lstrip().startswith("#")) <= 100


@pytest.mark.parametrize("algo", ALGOS)
def test_show_reads_back_as_the_defaults(tmp_path, algo):
    text = _show("--algo", algo)
    _assert_every_setting_commented(text)
    doc = yaml.safe_load(text)
    assert set(doc) == {"waters", "learner"}
    assert set(doc["learner"]) == set((DDPGConfig if algo == "ddpg" else PPOConfig).model_fields)
    path = tmp_path / "train.yaml"
    path.write_text(text)
    waters, learner = read_training_config(str(path), algo)  # a starting file for train --config
    assert waters.model_dump() == TrainingWatersConfig().model_dump()
    assert make_config(algo, learner).model_dump() == make_config(algo, {}).model_dump()


def test_show_defaults_to_ppo_gru():
    assert yaml.safe_load(_show())["learner"]["torso"] == "gru"
    assert yaml.safe_load(_show("--algo", "ppo-mlp"))["learner"]["torso"] == "mlp"


def test_show_env_is_an_env_file(tmp_path):
    text = _show("--env")
    _assert_every_setting_commented(text)
    path = tmp_path / "env.yaml"
    path.write_text(text)
    assert set(yaml.safe_load(text)) == set(EnvConfig.model_fields)
    assert read_env_config(path).model_dump() == EnvConfig().model_dump()
    assert "# Unit of V_relative in Eq. 2. One of: m/s, kn." in text
    assert "free_speed_kn: 14.0" in text


def _undescribed(model: type[BaseModel], path: str) -> list[str]:
    missing = []
    for name, field in model.model_fields.items():
        if not field.description:
            missing.append(f"{path}.{name}")
        if isinstance(field.annotation, type) and issubclass(field.annotation, BaseModel):
            missing += _undescribed(field.annotation, f"{path}.{name}")
    return missing


@pytest.mark.parametrize("model", [PPOConfig, DDPGConfig, ApfConfig, DwaConfig, VoConfig, ColregsConfig])
def test_every_learner_and_controller_field_is_described(model):
    assert _undescribed(model, model.__name__) == []


def test_every_config_field_is_described():
    assert _undescribed(TrainingWatersConfig, "waters") == []
