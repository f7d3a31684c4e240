"""Bad input to the envs, the World and checkpoints is a clear error of the project's own (never a bare traceback);
valid input behaves as before. Seeds: explicit ones fix the sea state, reset() without one continues a stream."""

from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.env import World
from marine_marl.env.gym import MarineGymEnv
from marine_marl.env.parallel import MarineParallelEnv
from marine_marl.errors import InputError, MarineMarlError
from marine_marl.evaluation.runner import run_episode
from marine_marl.learning.checkpoint import Policy, load_checkpoint, save_checkpoint
from marine_marl.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "table3_head_on.yaml"
PPO_MLP = ROOT / "policies" / "ppo_mlp.pt"

BAD_SEEDS = [-1, np.int64(-2), "abc", 1.5, np.float64(2.0), True, [1]]


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(SCENARIO)


def test_parallel_step_before_reset_and_actions_not_a_dict(scenario):
    env = MarineParallelEnv(scenario)
    with pytest.raises(InputError, match=r"step\(\) before reset\(\)"):
        env.step({})
    env.reset(seed=0)
    for actions in (None, [[0, 1]], "os", 3.0):
        with pytest.raises(InputError, match="actions: must be a dict of agent"):
            env.step(actions)
    with pytest.raises(InputError, match=r"unknown agent\(s\)"):
        env.step({1: [0, 1], "zz": [0, 1]})  # keys of mixed types are listed, not sorted into a TypeError


@pytest.mark.parametrize("action", ["ab", "12", ["1", "2"], {"rudder": 0}, None, [1, 2, 3], [[1, 2], [3]], 1 + 2j])
def test_an_action_that_is_not_two_numbers_names_the_agent(scenario, action):
    env = MarineParallelEnv(scenario)
    env.reset(seed=0)
    with pytest.raises(InputError, match=r"actions\['os'\]: must be \[rudder_deg, speed_kn\]"):
        env.step({"os": action})


def test_non_finite_actions_name_the_agent(scenario):
    env = MarineParallelEnv(scenario)
    env.reset(seed=0)
    for bad in ([np.nan, 1.0], [0.0, np.inf]):
        with pytest.raises(InputError, match="for agent 'os' is not finite"):
            env.step({"os": bad})
    env.step({"os": [1e300, -1e300]})  # huge finite values are clipped into the box
    assert env.world.command[0, 0, 0] == env.world.max_rudder_deg[0, 0]


def test_a_non_finite_action_in_a_batch_names_its_ship_and_changes_no_command(scenario):
    world = World([scenario, scenario])
    world.reset(0)
    actions = np.zeros((2, world.n_ships, 2)) + [5.0, 10.0]
    actions[1, 1] = [np.nan, 10.0]
    before = world.command.copy()
    with pytest.raises(InputError, match=f"for agent {world.ids[1][1]!r} is not finite"):
        world.step(actions, np.ones((2, world.n_ships), bool))
    assert np.array_equal(world.command, before)
    world.step(actions[:1].repeat(2, axis=0), np.ones((2, world.n_ships), bool))  # the same world steps on
    assert np.array_equal(world.command[..., 0], np.full((2, world.n_ships), 5.0))


def test_gym_step_before_reset_after_the_end_and_bad_actions(scenario):
    env = MarineGymEnv(scenario.model_copy(update={"max_steps": 3}))
    with pytest.raises(InputError, match=r"step\(\) before reset\(\)"):
        env.step([0.0, 5.0])
    env.reset(seed=0)
    for bad in (None, "ab", {"a": 1}):
        with pytest.raises(InputError, match=r"actions\['os'\]"):
            env.step(bad)
    # a (1, 2) array holds one [rudder, speed] action, as before
    wrapped = env.step([[0.0, 5.0]])
    again = MarineGymEnv(scenario)
    again.reset(seed=0)
    assert np.array_equal(wrapped[0], again.step([0.0, 5.0])[0])
    while not any(env.step([0.0, 5.0])[2:4]):
        pass
    with pytest.raises(InputError, match="after the episode ended"):
        env.step([0.0, 5.0])
    env.reset()
    env.step([0.0, 5.0])


@pytest.mark.parametrize("seed", BAD_SEEDS)
def test_a_seed_must_be_a_non_negative_integer(scenario, seed):
    with pytest.raises(InputError, match="a seed must be a non-negative integer"):
        MarineParallelEnv(scenario).reset(seed=seed)
    with pytest.raises(InputError, match="a seed must be a non-negative integer"):
        MarineGymEnv(scenario).reset(seed=seed)
    with pytest.raises(InputError, match="a seed must be a non-negative integer"):
        MarineParallelEnv(scenario).world.reset(seed)


def test_numpy_integer_seeds_are_seeds(scenario):
    a, b = MarineGymEnv(scenario), MarineGymEnv(scenario)
    a.reset(seed=np.int64(4))
    b.reset(seed=4)
    assert np.array_equal(a.parallel.world.weather, b.parallel.world.weather)


def test_run_refuses_a_negative_seed(tmp_path):
    res = CliRunner().invoke(main, ["run", str(SCENARIO), "--seed", "-1", "--out", str(tmp_path / "out")])
    assert res.exit_code == 2 and "-1 is not in the range x>=0" in res.output
    assert not (tmp_path / "out").exists()


def _seas(env, seeds):
    """The sea state after each reset(seed) of ``seeds`` (None: without one)."""
    out = []
    for s in seeds:
        env.reset(seed=s)
        out.append((env.parallel if isinstance(env, MarineGymEnv) else env).world.weather.copy())
    return out


@pytest.mark.parametrize("make", [MarineParallelEnv, MarineGymEnv])
def test_reset_without_a_seed_continues_the_stream_of_the_last_seed(scenario, make):
    first = _seas(make(scenario), [3, None, None])
    assert np.array_equal(first, _seas(make(scenario), [3, None, None]))  # reproducible
    assert not np.array_equal(first[0], first[1]) and not np.array_equal(first[1], first[2])  # new seas
    assert np.array_equal(first[0], _seas(make(scenario), [None, 3])[1])  # an explicit seed means what it did
    assert not np.array_equal(_seas(make(scenario), [None])[0], _seas(make(scenario), [None])[0])  # fresh entropy


def test_world_step_refuses_wrongly_shaped_actions_and_masks(scenario):
    w = MarineParallelEnv(scenario).world
    w.reset(0)
    B, N = w.n_envs, w.n_ships
    for actions in (np.zeros(2), np.zeros((N, 2)), np.zeros((B, N, 3)), np.full((B, N, 2), "a")):
        with pytest.raises(InputError, match=r"actions must be \(B, N, 2\)"):
            w.step(actions, np.ones((B, N), bool))
    with pytest.raises(InputError, match=r"driven must be a \(B, N\)"):
        w.step(np.zeros((B, N, 2)), np.ones(N, bool))
    with pytest.raises(InputError, match="driven ships need actions"):
        w.step(None, np.ones((B, N), bool))
    w.step(np.zeros((B, N, 2)), np.ones((B, N), bool))


def test_a_policy_giving_nan_is_refused_naming_its_checkpoint_and_the_ship(tmp_path, scenario):
    ck = load_checkpoint(PPO_MLP)
    nan = tmp_path / "nan.pt"
    weights = {k: torch.full_like(v, float("nan")) for k, v in ck["weights"].items()}
    save_checkpoint(nan, ck["algo"], ck["config"], ck["layout"], weights)
    with pytest.raises(InputError, match=r"controller 'policy' \(.*nan\.pt\) gave the non-finite command .* ship 'os'"):
        run_episode(scenario, {"os": f"policy:{nan}"}, seed=0)


def _malformed(ck):
    """Each malformed checkpoint: (what it is, the key the error names, the change to the plain payload)."""

    def without(d, key):
        return {k: v for k, v in d.items() if k != key}

    layout, config = ck["layout"], ck["config"]
    return [
        ("layout missing a key", "layout.act_dim", {"layout": without(layout, "act_dim")}),
        ("layout with an extra key", "layout.colour", {"layout": {**layout, "colour": "red"}}),
        ("layout a list", "layout", {"layout": list(layout.values())}),
        ("layout bounds of the wrong length", "layout.obs_low", {"layout": {**layout, "obs_low": (0.0,)}}),
        ("layout name not text", "layout.name", {"layout": {**layout, "name": 3}}),
        ("no algo", "algo", {"algo": None}),
        ("config a list", "config", {"config": list(config)}),
        ("config value of the wrong type", "config.hidden", {"config": {**config, "hidden": "wide"}}),
        ("weights a list", "weights", {"weights": list(ck["weights"].values())}),
        ("train_state a list", "train_state", {"train_state": [1, 2]}),
    ]


def test_malformed_checkpoints_name_the_file_and_the_key(tmp_path):
    ck = torch.load(PPO_MLP, map_location="cpu", weights_only=True)
    ck["train_state"] = None  # a small file
    for what, key, change in _malformed(ck):
        payload = {k: v for k, v in {**ck, **change}.items() if v is not None or k == "train_state"}
        path = tmp_path / f"{key}.pt"
        torch.save(payload, path)
        with pytest.raises(InputError) as e:
            Policy.load(path)
        assert (e.value.file, e.value.key) == (str(path), key), what


def _random_action(rng):
    kind = rng.integers(12)
    if kind == 0:
        return None
    if kind == 1:
        return rng.choice(["", "a", "1.5", "nan"])
    if kind == 2:
        return {"rudder": 1.0, "speed": 2.0}
    if kind == 3:
        return [float(x) for x in rng.normal(0, 10, rng.integers(0, 5))]
    if kind == 4:
        return [[1.0, 2.0], [3.0]] if rng.random() < 0.5 else [[1.0], [2.0]]
    if kind == 5:
        return [rng.choice([np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0]) for _ in range(2)]
    if kind == 6:
        shape = tuple(rng.integers(0, 4, rng.integers(0, 4)))
        return rng.normal(0, 20, shape).astype(rng.choice([np.float32, np.float64, np.int8, np.int64]))
    if kind == 7:
        return np.array(["a", "b"]) if rng.random() < 0.5 else np.array([object(), 1.0], dtype=object)
    if kind == 8:
        return [10**400, 1]
    return rng.uniform([-40.0, -5.0], [40.0, 30.0])  # mostly in and about the box


@pytest.mark.parametrize("make", [MarineParallelEnv, MarineGymEnv])
def test_fuzzed_actions_step_or_raise_the_projects_error(scenario, make):
    rng = np.random.default_rng(0)
    env = make(scenario.model_copy(update={"max_steps": 50}))
    parallel = isinstance(env, MarineParallelEnv)
    env.reset(seed=0)
    steps = 0
    for _ in range(2500):
        action = _random_action(rng)
        if parallel:
            roll = rng.random()
            action = {"os": action} if roll < 0.8 else {"ts1": action, "os": [0, 5]} if roll < 0.9 else action
        try:
            out = env.step(action)
        except MarineMarlError:
            continue
        steps += 1
        if (not env.agents) if parallel else (out[2] or out[3]):
            env.reset()
    assert steps > 200  # the valid ones stepped


def test_the_action_space_of_an_unknown_agent_is_the_projects_error():
    env = MarineParallelEnv(SCENARIO)
    with pytest.raises(InputError, match="unknown agent 'ts9'"):
        env.action_space("ts9")
