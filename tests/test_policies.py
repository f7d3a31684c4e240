"""The shipped policies load against the environment's layout and drive ships."""

from pathlib import Path

import numpy as np
import pytest

from marine_marl.env import World
from marine_marl.evaluation.runner import run_episode
from marine_marl.learning.checkpoint import Policy
from marine_marl.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted((ROOT / "policies").glob("*.pt"))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_policy_fits_the_layout_and_acts_in_the_box(path):
    world = World([load_scenario(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml")])
    obs = world.reset(0)[0]
    policy = Policy.load(path, expect=world.layout())
    act = policy.act(obs)
    assert act.shape == (5, 2) and np.all(act[:, 0] >= -25) and np.all(act[:, 0] <= 25)
    assert np.all(act[:, 1] >= 0) and np.all(act[:, 1] <= 20)


def test_shipped_ppo_gru_crosses_the_narrow_channel():
    ep = run_episode(load_scenario(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml"),
                     {"os": f"policy:{ROOT / 'policies/ppo_gru.pt'}"})
    assert ep.outcome[0] == "goal"


def test_speed_mean_script_reads_the_mean_that_drives_the_own_ship():
    import importlib.util

    spec = importlib.util.spec_from_file_location("speed_mean", ROOT / "policies/speed_mean.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    scenario = ROOT / "scenarios/table3_head_on.yaml"
    means, inside = script.speed_means(ROOT / "policies/ppo_gru.pt", [scenario])
    ep = run_episode(load_scenario(scenario), {"os": f"policy:{ROOT / 'policies/ppo_gru.pt'}"})
    assert inside.any() and not inside.all()
    # inside the action area the commanded speed is the mean mapped onto 0-20 kn (outside it is the free 14 kn)
    commanded = ep.command[1:len(means) + 1, 0, 1]  # record k + 1 holds the command of step k
    np.testing.assert_allclose(commanded[inside], np.clip((means[inside] + 1.0) * 10.0, 0.0, 20.0), atol=1e-4)
