"""The shipped policies load against the environment's layout and drive ships."""

from pathlib import Path

import numpy as np
import pytest
import shapely

from marine_marl.controllers.autopilot import Autopilot
from marine_marl.env import World
from marine_marl.env.config import EnvConfig, read_env_config
from marine_marl.evaluation.runner import episode_metrics, run_episode, with_controllers
from marine_marl.geo.chart import Chart
from marine_marl.geo.projection import LocalProjection
from marine_marl.learning.checkpoint import Policy
from marine_marl.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted((ROOT / "policies").glob("*.pt"))


def _script(name: str):
    """The module of the probe script policies/NAME.py."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, ROOT / f"policies/{name}.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    return script


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_policy_fits_the_layout_and_acts_in_the_box(path):
    world = World([load_scenario(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml")])
    world.reset(0)
    contacts = Policy.load(path).contacts
    policy = Policy.load(path, expect=world.layout(contacts))
    act = policy.act(world.observations(contacts)[0])
    assert act.shape == (5, 2) and np.all(act[:, 0] >= -25) and np.all(act[:, 0] <= 25)
    assert np.all(act[:, 1] >= 0) and np.all(act[:, 1] <= 20)


def test_shipped_ppo_gru_crosses_the_narrow_channel():
    ep = run_episode(
        load_scenario(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml"),
        {"os": f"policy:{ROOT / 'policies/ppo_gru.pt'}"},
    )
    assert ep.outcome[0] == "goal"


def _policy_world(scenario, config: EnvConfig | None = None):
    sc = with_controllers(scenario, {"os": f"policy:{ROOT / 'policies/ppo_gru.pt'}"})
    w = World([sc], config)
    w.reset(0)
    return w


def _autopilot_rudder(w):
    """The autopilot's rudder (deg) toward the OS's goal from the state before a step."""
    return Autopilot(w.vessels).rudder_deg(w.heading, w.heading + w.heading_error, w.sog_kn, w.max_rudder_deg, w.dt_s)[
        0, 0
    ]


def test_the_transit_autopilot_steers_a_policy_until_a_ts_enters_its_action_area():
    head_on = load_scenario(ROOT / "scenarios/table3_head_on.yaml")
    raw = _policy_world(head_on, read_env_config(ROOT / "policies/policy_rudder.yaml"))  # the autopilot off
    raw.step()
    assert raw.command[0, 0, 0] > 2.0  # the policy's own first command bears away (docs/benchmarks.md)
    w = _policy_world(head_on)
    assert abs(np.degrees(w.heading_error[0, 0])) < 1e-6  # it starts on its goal's bearing: no rudder wanted
    steps = 0
    while not w.report.n_in_action_area[0, 0]:
        want = _autopilot_rudder(w)
        w.step()
        assert w.command[0, 0, 0] == want
        steps += 1
    assert steps > 50 and abs(np.degrees(w.heading_error[0, 0])) < 2.0  # on its course at the entry
    # from the entry on the policy steers (Rule 14: it alters to starboard)
    rudders = []
    while w.report.n_in_action_area[0, 0]:
        want = _autopilot_rudder(w)
        w.step()
        rudders.append(w.command[0, 0, 0] - want)
    assert max(np.abs(rudders)) > 0.5
    # the episode's record: every step before the entry steered by the autopilot
    ep = run_episode(head_on, {"os": f"policy:{ROOT / 'policies/ppo_gru.pt'}"})
    m = episode_metrics(ep)["ships"]["os"]
    assert ep.on_autopilot[1 : steps + 1, 0].all() and m["autopilot_s"] >= steps * head_on.dt_s
    assert m["ships"]["ts1"]["encounter"]["entered_action_area_s"] == steps * head_on.dt_s


def test_the_transit_autopilot_leaves_the_policy_to_steer_round_land():
    # alone in open water but for an island 2 nm ahead, across the track to the goal: the policy steers
    sc = load_scenario(ROOT / "scenarios/table3_head_on.yaml")
    sc = sc.model_copy(update={"ships": sc.ships[:1]})
    box = shapely.box(-10.0, -10.0, 10.0, 10.0)
    sc = sc.with_chart(
        Chart(
            "island",
            water=box.difference(shapely.box(-0.5, -0.5, 0.5, 0.5)),
            box=box,
            projection=LocalProjection(0.0, 0.0),
        )
    )
    w = _policy_world(sc)
    want = _autopilot_rudder(w)
    w.step()
    assert w.command[0, 0, 0] != want and w.command[0, 0, 0] > 2.0


def test_speed_mean_script_reads_the_mean_that_drives_the_own_ship():
    script = _script("speed_mean")
    scenario = ROOT / "scenarios/table3_head_on.yaml"
    means, inside = script.speed_means(ROOT / "policies/ppo_gru.pt", [scenario])
    ep = run_episode(
        load_scenario(scenario), {"os": f"policy:{ROOT / 'policies/ppo_gru.pt'}"}, config=script.EVERY_ACTION_AREA
    )
    assert inside.any() and not inside.all()
    # inside the action area the commanded speed is the mean mapped onto 0-20 kn (outside it is the free 14 kn)
    commanded = ep.command[1 : len(means) + 1, 0, 1]  # record k + 1 holds the command of step k
    np.testing.assert_allclose(commanded[inside], np.clip((means[inside] + 1.0) * 10.0, 0.0, 20.0), atol=1e-4)


def test_add_initial_state_starts_from_the_cruising_state_and_keeps_the_optimizer_in_step(tmp_path):
    import torch

    from marine_marl.learning.checkpoint import build_net, load_checkpoint, saved_config

    script = _script("add_initial_state")
    src, dst = ROOT / "policies/ppo_gru.pt", tmp_path / "checkpoint.pt"
    scenario = ROOT / "scenarios/table3_head_on.yaml"
    script.add_initial_state(src, dst, scenario, steps=5)
    # the original policy carried through 5 steps of the own ship alone, then its 6th action...
    carried = Policy.load(src)
    _, rudder, _ = script.sail_alone(carried, scenario, 5)
    w = script.own_ship_alone(scenario)
    for r in rudder:
        w.step(np.array([[[r, 14.0]]]), np.ones((1, 1), bool))  # outside the action area the speed is 14 kn
    obs = w.observations(carried.contacts)[0]
    # ...is the new policy's first action from a fresh episode start
    fresh = Policy.load(dst)
    np.testing.assert_array_equal(fresh.act(obs), carried.act(obs))
    assert not np.array_equal(Policy.load(src).act(obs), fresh.act(obs))  # zeros would act otherwise
    # Adam's moments follow their parameters, and the learner steps with them
    ck_src, ck_dst = load_checkpoint(src), load_checkpoint(dst)
    assert ck_dst["config"]["learn_initial_state"] is True
    net = build_net("ppo-gru", saved_config(ck_dst, dst), ck_dst["layout"])
    net.load_state_dict(ck_dst["weights"])
    names = [n for n, _ in net.named_parameters()]
    old = [n for n, _ in build_net("ppo-gru", saved_config(ck_src, src), ck_src["layout"]).named_parameters()]
    for i, name in enumerate(old):
        torch.testing.assert_close(
            ck_dst["train_state"]["optimizer"]["state"][names.index(name)]["exp_avg"],
            ck_src["train_state"]["optimizer"]["state"][i]["exp_avg"],
            rtol=0,
            atol=0,
        )
    adam = torch.optim.Adam(net.parameters())
    adam.load_state_dict(ck_dst["train_state"]["optimizer"])
    for p in net.parameters():
        p.grad = torch.ones_like(p)
    adam.step()  # a moment of the wrong shape would raise here


def test_shift_speed_moves_only_the_speed_mean_and_spread(tmp_path):
    from marine_marl.learning.checkpoint import load_checkpoint

    src, dst = ROOT / "policies/ppo_gru.pt", tmp_path / "checkpoint.pt"
    _script("shift_speed").shift_speed(src, dst, shift=-0.6, std=0.25)
    world = World([load_scenario(ROOT / "scenarios/table3_head_on.yaml")])
    world.reset(0)
    obs = world.observations(Policy.load(src).contacts)[0]
    before, after = Policy.load(src).mean(obs), Policy.load(dst).mean(obs)
    np.testing.assert_array_equal(after[:, 0], before[:, 0])
    np.testing.assert_allclose(after[:, 1], before[:, 1] - 0.6, atol=1e-6)
    ck_src, ck_dst = load_checkpoint(src), load_checkpoint(dst)
    np.testing.assert_allclose(
        ck_dst["weights"]["log_std"].exp().numpy(), [ck_src["weights"]["log_std"].exp()[0].item(), 0.25], rtol=1e-6
    )
    assert ck_dst["train_state"]["optimizer"]["state"].keys() == ck_src["train_state"]["optimizer"]["state"].keys()


def test_add_contacts_widens_the_network_without_changing_its_actions(tmp_path):
    import torch

    from marine_marl.learning.checkpoint import build_net, load_checkpoint, saved_config

    script = _script("add_contacts")
    src, dst = ROOT / "policies/ppo_lstm.pt", tmp_path / "checkpoint.pt"  # the paper's layout; recurrent
    scenario = ROOT / "scenarios/table3_head_on.yaml"
    script.add_contacts(src, dst, scenario)
    ck = load_checkpoint(dst)
    assert ck["layout"].name == "marine_marl.obs.v1+contacts:37" and ck["layout"].obs_dim == 42 + 3 * 37
    # zero weights from the contacts: the same actions but for float32 rounding, over a whole run
    assert script.largest_difference(src, dst, scenario) < 1e-4
    # both drive as `policy:` in an env without contacts (the world adds them to the view for the wide one) and in
    # one with them (the narrow one reads its leading columns)
    for config in ({}, {"contacts": True}):
        for path in (src, dst):
            ep = run_episode(load_scenario(scenario), {"os": f"policy:{path}"}, config=EnvConfig(**config))
            assert ep.outcome[0] == "goal"
    # Adam's moments widened with the weights: the learner steps with them
    net = build_net("ppo-lstm", saved_config(ck, dst), ck["layout"])
    net.load_state_dict(ck["weights"])
    adam = torch.optim.Adam(net.parameters())
    adam.load_state_dict(ck["train_state"]["optimizer"])
    for p in net.parameters():
        p.grad = torch.ones_like(p)
    adam.step()  # a moment of the wrong shape would raise here
    with pytest.raises(SystemExit, match="already sees the radar contacts"):
        script.add_contacts(dst, tmp_path / "again.pt", scenario)
