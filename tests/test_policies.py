"""The shipped policies load against the environment's layout and drive ships."""

from pathlib import Path

import numpy as np
import pytest
import shapely

from marine_marl.controllers.autopilot import Autopilot
from marine_marl.env import World
from marine_marl.env.config import EnvConfig, read_env_config
from marine_marl.evaluation.runner import episode_metrics, run_episode
from marine_marl.geo.chart import Chart
from marine_marl.geo.projection import LocalProjection
from marine_marl.learning.checkpoint import Policy, load_checkpoint
from marine_marl.learning.surgery import add_contacts
from marine_marl.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted((ROOT / "policies").glob("*.pt"))


@pytest.mark.policy
@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_policy_fits_the_layout_and_acts_in_the_box(path):
    world = World([load_scenario(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml")])
    world.reset(0)
    contacts = Policy.load(path).contacts
    policy = Policy.load(path, expect=world.layout(contacts))
    act = policy.act(world.observations(contacts)[0])
    assert act.shape == (5, 2)
    assert np.all(act[:, 0] >= -25)
    assert np.all(act[:, 0] <= 25)
    assert np.all(act[:, 1] >= 0)
    assert np.all(act[:, 1] <= 20)


@pytest.mark.policy
def test_shipped_ppo_gru_crosses_the_narrow_channel():
    ep = run_episode(
        load_scenario(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml"),
        {"os": f"policy:{ROOT / 'policies/ppo_gru.pt'}"},
    )
    assert ep.outcome[0] == "goal"


def _policy_world(scenario, config: EnvConfig | None = None):
    sc = scenario.with_controllers({"os": f"policy:{ROOT / 'policies/ppo_gru.pt'}"})
    w = World([sc], config)
    w.reset(0)
    return w


def _autopilot_rudder(w):
    """The autopilot's rudder (deg) toward the OS's goal from the state before a step."""
    return Autopilot(w.vessels).rudder_deg(w.heading, w.heading + w.heading_error, w.sog_kn, w.max_rudder_deg, w.dt_s)[
        0, 0
    ]


@pytest.mark.policy
def test_the_transit_autopilot_steers_a_policy_until_a_ts_enters_its_action_area():
    head_on = load_scenario(ROOT / "scenarios/table3_head_on.yaml")
    raw = _policy_world(head_on, read_env_config(ROOT / "configs/policy_rudder.yaml"))  # the autopilot off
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
    assert steps > 50
    assert abs(np.degrees(w.heading_error[0, 0])) < 2.0  # on its course at the entry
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
    assert ep.on_autopilot[1 : steps + 1, 0].all()
    assert m["autopilot_s"] >= steps * head_on.dt_s
    assert m["ships"]["ts1"]["encounter"]["entered_action_area_s"] == steps * head_on.dt_s


@pytest.mark.policy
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
    assert w.command[0, 0, 0] != want
    assert w.command[0, 0, 0] > 2.0


def _largest_difference(src, dst, scenario_path) -> float:
    """The largest difference (action units) between the two policies' actions over the scenario's run by SRC, the
    wide DST fed the observation with the radar contacts."""
    world = World([load_scenario(scenario_path).with_controllers({"os": "external"})], EnvConfig(contacts=True))
    old, new = Policy.load(src), Policy.load(dst)
    own = world.own[0]
    driven = np.arange(world.n_ships)[None] == own
    obs, worst = world.reset(0), 0.0
    while world.active[0, own]:
        a_old, a_new = old.act(obs[0, own : own + 1, : old.layout.obs_dim]), new.act(obs[0, own : own + 1])
        worst = max(worst, float(np.abs(a_old - a_new).max()))
        actions = np.zeros((1, world.n_ships, 2))
        actions[0, own] = a_old[0]
        obs = world.step(actions, driven).obs
    return worst


@pytest.mark.policy
def test_add_contacts_widens_the_network_without_changing_its_actions(tmp_path):
    src, dst = ROOT / "policies/ppo_lstm.pt", tmp_path / "checkpoint.pt"  # the paper's layout; recurrent
    scenario = ROOT / "scenarios/table3_head_on.yaml"
    add_contacts(src, dst)
    ck = load_checkpoint(dst)
    assert ck["layout"].name == "marine_marl.obs.v1+contacts:37"
    assert ck["layout"].obs_dim == 42 + 3 * 37
    # zero weights from the contacts: the same actions but for float32 rounding, over a whole run
    assert _largest_difference(src, dst, scenario) < 1e-4
    # both drive as `policy:` in an env without contacts (the world adds them to the view for the wide one) and in
    # one with them (the narrow one reads its leading columns)
    for config in ({}, {"contacts": True}):
        for path in (src, dst):
            ep = run_episode(load_scenario(scenario), {"os": f"policy:{path}"}, config=EnvConfig(**config))
            assert ep.outcome[0] == "goal"
