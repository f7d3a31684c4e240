"""The learner's vectorised view: own ship driven, next-step autoreset, episode statistics, new goals on arrival."""

from pathlib import Path

import numpy as np

from marine_marl.controllers.autopilot import Autopilot
from marine_marl.env.config import EnvConfig
from marine_marl.env.hooks import WorldHooks
from marine_marl.env.vector import OwnShipVecEnv
from marine_marl.scenario import load_scenario, load_scenario_text
from marine_marl.units import kn_to_ms

ROOT = Path(__file__).resolve().parent.parent

SHORT = """name: s
max_steps: 40
ships:
  - {id: ts1, role: target, start: [2, 2], goal: [2, -2], speed_kn: 5}
  - {id: os, role: own, start: [0, 0], goal: [0, 0.5], speed_kn: 14, controller: external}
"""


def test_own_ship_is_driven_and_episodes_restart():
    env = OwnShipVecEnv([load_scenario_text(SHORT)] * 3)
    obs = env.reset(0)
    assert obs.shape == (3, 42)
    assert obs.dtype == np.float32
    assert env.layout == "marine_marl.obs.v1:37"
    assert (obs >= env.obs_low).all()
    assert (obs <= env.obs_high).all()
    returns, restarted = [], []
    for _ in range(30):
        obs, rew, term, trunc, reset, info = env.step(np.array([[0.0, 14.0], [25.0, 14.0], [0.0, 14.0]]))
        returns.append(info["episode_return"])
        restarted.append(reset)
    returns, restarted = np.array(returns), np.array(restarted)
    # env 0 and 2 sail straight to the goal 0.5 nm ahead (~26 steps at 14 kn) and end with the goal reward
    done0 = np.flatnonzero(~np.isnan(returns[:, 0]))
    assert len(done0) == 1
    assert returns[done0[0], 0] > 5000.0
    assert restarted[done0[0] + 1, 0]
    assert not restarted[done0[0], 0]
    assert np.isnan(returns[:, 1]).all()  # env 1 circles at full rudder: still sailing


def test_truncation_at_the_step_cap():
    env = OwnShipVecEnv([load_scenario_text(SHORT)])
    env.reset(0)
    for _ in range(40):
        _, _, term, trunc, _, info = env.step(np.array([[25.0, 14.0]]))
    assert trunc[0]
    assert not term[0]
    assert info["success"][0] == 0.0
    assert info["episode_length"][0] == 40


def test_new_goal_on_arrival_keeps_the_episode_going():
    goals = []

    def sampler(b, i, pos, rng):
        goals.append((b, i))
        return pos + np.array([0.0, 0.5])

    env = OwnShipVecEnv([load_scenario_text(SHORT)], hooks=WorldHooks(goal_sampler=sampler))
    env.reset(0)
    rewards = []
    for _ in range(38):
        _, rew, term, trunc, _, _ = env.step(np.array([[0.0, 14.0]]))
        rewards.append(rew[0])
        assert not term[0]
    assert (0, 1) in goals  # the OS drew a new goal and sailed on
    assert max(rewards) > 4000.0  # with the goal reward of its first arrival
    assert env.world.goals_reached[0, 1] >= 1


def test_with_leg_returns_an_arrival_ends_the_return_and_the_ship_sails_on():
    from marine_marl.env.vector import FleetVecEnv

    def sampler(b, i, pos, rng):
        return pos + np.array([0.0, 0.5])

    for vec_env in (OwnShipVecEnv, FleetVecEnv):
        env = vec_env([load_scenario_text(SHORT)], hooks=WorldHooks(goal_sampler=sampler), leg_returns=True)
        env.reset(0)
        row = env.n_envs - 1  # the OS: the last ship of SHORT
        ends, rewards = [], []
        for t in range(38):
            obs, rew, term, trunc, restarted, info = env.step(np.tile([0.0, 14.0], (env.n_envs, 1)))
            rewards.append(rew[row])
            if term[row]:
                ends.append(t)
                assert not restarted[row] and np.isnan(info["episode_return"][row])  # the episode goes on
        assert len(ends) == env.world.goals_reached[0, 1] >= 1  # one return per goal reached
        assert rewards[ends[0]] > 4000.0  # the leg's last step pays its goal reward
        assert not restarted[row] and env.world.active[0, 1]  # and the ship sailed on


def test_real_scenario_runs_batched():
    env = OwnShipVecEnv([load_scenario(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml")] * 4)
    obs = env.reset(1)
    rng = np.random.default_rng(0)
    for _ in range(50):
        obs, *_ = env.step(rng.uniform(env.act_low, env.act_high, (4, 2)))
    assert np.isfinite(obs).all()


def test_traffic_enters_when_given_a_track_and_leaves_past_its_goal_or_its_encounter():
    tracks = {
        5: ([2.0, 2.0], [2.0, 1.6], 6.0),  # south, its goal 0.4 nm on (within d_goal after 0.28 nm)
        "next": ([3.0, -6.0], [3.0, -9.0], 6.0),
    }  # behind the OS, going away: its encounter is over at once
    calls = []

    def placer(b, i, w):  # the training waters draw the track from meet_again
        calls.append((int(w.steps[b]), int(i)))
        key = "next" if len(calls) > 6 else int(w.steps[b])
        track = tracks.pop(key, None)
        return None if track is None else (np.array(track[0]), np.array(track[1]), track[2])

    text = SHORT.replace("max_steps: 40", "max_steps: 60").replace("[0, 0.5]", "[0, 9]")
    env = OwnShipVecEnv([load_scenario_text(text)], hooks=WorldHooks(ts_placer=placer))
    w = env.world
    env.reset(0)
    assert not w.active[0, 0]  # the TS starts offstage
    assert w.active[0, 1]
    for _ in range(4):
        env.step(np.array([[0.0, 14.0]]))
    assert not w.active[0, 0]
    assert [c for c, _ in calls] == [1, 2, 3, 4]  # asked every step, given nothing
    env.step(np.array([[0.0, 14.0]]))
    assert w.active[0, 0]
    assert (w.pos[0, 0] == [2.0, 2.0]).all()  # entered on the track at step 5
    assert w.heading[0, 0] == -np.pi
    assert w.hold_heading[0, 0] == np.pi  # due south, compass rad
    assert w.hold_speed_kn[0, 0] == 6.0
    assert w.state.u[0, 0] == kn_to_ms(6.0)
    assert (w.goal[0, 0] == [2.0, 1.6]).all()
    assert len(calls) == 5
    while len(calls) == 5:  # 0.28 nm at 6 kn: 34 steps, then it leaves and is asked again at once
        env.step(np.array([[0.0, 14.0]]))
        assert w.steps[0] < 45
    assert 38 <= w.steps[0] <= 40
    assert not w.active[0, 0]
    env.step(np.array([[0.0, 14.0]]))
    assert w.active[0, 0]
    assert (w.pos[0, 0] == [3.0, -6.0]).all()
    env.step(np.array([[0.0, 14.0]]))  # opening and outside the OS's action area: it leaves
    assert not w.active[0, 0]
    assert all(i == 0 for _, i in calls)  # and the OS is never placed


FLEET = """name: f
max_steps: 60
ships:
  - {id: os, role: own, start: [-3, 0], goal: [3, 0], speed_kn: 10}
  - {id: ts1, role: target, start: [0, -0.5], goal: [0, 3], speed_kn: 10}
  - {id: ts2, role: target, start: [0, 0.5], goal: [0, -3], speed_kn: 10}
"""


def test_fleet_rows_are_every_ship_and_a_collision_ends_only_the_ships_involved():
    from marine_marl.env.vector import FleetVecEnv

    env = FleetVecEnv([load_scenario_text(FLEET), load_scenario_text(SHORT)])
    obs = env.reset(0)
    assert env.n_envs == 5 and obs.shape == (5, 42)  # 3 + 2 real ships, no padded slot
    assert list(zip(env.env, env.ship)) == [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1)]
    straight = np.tile([0.0, 10.0], (5, 1))  # every ship holds her course: ts1 and ts2 meet head-on
    ends = {}
    for t in range(50):
        obs, rew, term, trunc, restarted, info = env.step(straight)
        for r in np.flatnonzero(term | trunc):
            ends.setdefault(r, (t, info["collision"][r]))
        if 1 in ends and t > ends[1][0]:  # the ended ship's row waits: no reward, no learning signal
            assert restarted[1] and rew[1] == 0.0
    assert ends[1][1] == ends[2][1] == 1.0 and ends[1][0] == ends[2][0]  # the two TSs collide together
    assert 0 not in ends or ends[0][0] > ends[1][0]  # the OS sails on after their collision
    assert env.world.active[0, 0]


def test_a_mixed_population_draws_the_learned_ships_at_each_episode_start():
    from marine_marl.env.vector import FleetVecEnv

    env = FleetVecEnv([load_scenario_text(FLEET)] * 4, learned_share=0.5, scripted="constant")
    env.reset(3)
    draws, waited = [], []
    full_rudder = np.tile([25.0, 10.0], (env.n_envs, 1))
    heading0 = env.world.heading.copy()
    for t in range(200):
        if t == 0 or env.world.steps.min() == 0:
            draws.append(env.learned.copy())
        learned = env._rows(env.learned).copy()
        _, rew, term, trunc, restarted, info = env.step(full_rudder)
        if t == 3:  # the scripted ships hold their course; the policy's turn at full rudder
            turned = np.abs(env.world.heading - heading0) > 0.2
            assert (turned == env.learned).all()
        waited.append(restarted[~learned].all() and (rew[~learned] == 0).all() and not term[~learned].any())
        assert np.isnan(info["episode_return"][~learned]).all()  # no episode of theirs is the learner's
    assert all(waited)
    assert len(draws) >= 3 and all(d.any(axis=1).all() for d in draws)  # at least one learned ship per env
    assert any((a != b).any() for a, b in zip(draws, draws[1:]))  # drawn afresh
    assert 0.3 < np.mean([d.mean() for d in draws]) < 0.8
    again = FleetVecEnv([load_scenario_text(FLEET)] * 4, learned_share=0.5)
    again.reset(3)
    assert (again.learned == draws[0]).all()  # the same seed, the same draw


def test_training_every_ship_counts_agent_steps(tmp_path):
    from click.testing import CliRunner

    from marine_marl.cli import main

    cfg = tmp_path / "small.yaml"
    cfg.write_text("waters:\n  n_envs: 4\n  ts_counts: [1, 2]\nlearner:\n  n_steps: 16\n")
    out = tmp_path / "run"
    res = CliRunner().invoke(
        main,
        ["train", "--algo", "ppo-gru", "--agents", "all", "--config", str(cfg), "--steps", "10", "--out", str(out)],
    )
    assert res.exit_code == 0, res.output
    rows = (out / "progress.csv").read_text().splitlines()
    env_steps = int(rows[1].split(",")[1])
    from marine_marl.env.training import TrainingWatersConfig, training_env

    ships = training_env(TrainingWatersConfig(n_envs=4, ts_counts=(1, 2), agents="all"), seed=0).n_envs
    assert ships > 4 and env_steps == 16 * ships  # one sample per ship per env step
    bad = CliRunner().invoke(
        main, ["train", "--algo", "ppo-gru", "--agents", "all", "--config", str(_traffic(tmp_path)), "--out", str(out)]
    )
    assert bad.exit_code != 0 and "ts_arrival_s" in bad.output


def _traffic(tmp_path):
    cfg = tmp_path / "traffic.yaml"
    cfg.write_text("waters:\n  n_envs: 4\n  ts_arrival_s: 300\n")
    return cfg


CROSSING = """name: c
max_steps: 100
ships:
  - {id: os, role: own, start: [0, 0], goal: [0, 3], heading_deg: 0, speed_kn: 10}
  - {id: ts1, role: target, start: [0, 1], goal: [0, -3], heading_deg: 180, speed_kn: 10}
  - {id: ts2, role: target, start: [2, 0], goal: [-3, 0], heading_deg: 270, speed_kn: 10}
"""


def test_the_critic_state_holds_the_other_ships_nearest_first_in_the_ships_frame():
    from marine_marl.env.vector import FleetVecEnv
    from marine_marl.layout import CRITIC_SHIP_FEATURES, critic_state_dim

    env = FleetVecEnv([load_scenario_text(CROSSING)])
    env.reset(0)
    state = env.critic_state(3)
    assert state.shape == (3, critic_state_dim(3)) and state.dtype == np.float32
    assert (state[:, 0] == -1.0).all()  # no step taken yet
    ships = state[:, 1:].reshape(3, 3, CRITIC_SHIP_FEATURES)
    r, v = env.world.cfg.radar.range_nm, 2.0 * env.world.observer.max_speed
    own = ships[0]  # the own ship (row 0) heads north at 10 kn
    # ts1: 1 nm dead ahead on the opposite course, closing at 20 kn, a head-on encounter
    np.testing.assert_allclose(own[0, :7], [1, 1 / r, 0, -20 / v, 0, -1, 0], atol=1e-6)
    assert own[0, 8:].tolist() == [1, 0, 0, 0, 0]
    # ts2: 2 nm on the starboard beam, heading west: a crossing in which the own ship gives way (Rule 15)
    np.testing.assert_allclose(own[1, :7], [1, 0, 2 / r, -10 / v, -10 / v, 0, -1], atol=1e-6)
    assert own[1, 8:].tolist() == [0, 0, 0, 1, 0]
    assert (own[2] == 0).all()  # a third slot, no third ship: absent
    np.testing.assert_allclose(ships[2, 0, 1:3], [2 / r, 0], atol=1e-6)  # ts2 sees the own ship 2 nm ahead
    env.world.active[0, 1] = False  # ts1 ended: ts2 is the own ship's nearest now
    np.testing.assert_allclose(env.critic_state(3)[0, 1:14], state[0, 14:27])
    env.world.active[0, 1] = True
    env.step(np.tile([[0.0, 10.0]], (3, 1)))
    assert env.critic_state(3)[0, 0] == 2.0 / 100 - 1.0  # one step of 100


def test_a_centralised_critic_trains_every_ship_and_its_checkpoint_drives(tmp_path):
    from click.testing import CliRunner

    from marine_marl.cli import main
    from marine_marl.learning.checkpoint import Policy, load_checkpoint

    cfg = tmp_path / "mappo.yaml"
    cfg.write_text("waters:\n  n_envs: 4\n  ts_counts: [1, 2]\nlearner:\n  n_steps: 16\n  critic: central\n")
    out = tmp_path / "run"
    args = ["train", "--algo", "ppo-gru", "--agents", "all", "--config", str(cfg), "--out", str(out)]
    res = CliRunner().invoke(main, [*args, "--steps", "10"])
    assert res.exit_code == 0, res.output
    ck = load_checkpoint(out / "checkpoint.pt")
    assert ck["config"]["critic"] == "central"
    assert ck["weights"]["critic.0.weight"].shape[1] == 128 + 1 + 13 * 6  # the torso's features and the state
    policy = Policy.of(ck, out / "checkpoint.pt")  # acting needs the observation alone
    obs = np.zeros((3, ck["layout"].obs_dim), np.float32)
    assert policy.act(obs).shape == (3, 2)
    res = CliRunner().invoke(main, [*args, "--steps", "200", "--resume"])
    assert res.exit_code == 0, res.output
    assert len((out / "progress.csv").read_text().splitlines()) == 3  # a header and two iterations


TRANSIT = """name: transit
max_steps: 100
ships:
  - {id: os, role: own, start: [0, 0], goal: [1, 3], heading_deg: 0, speed_kn: 14, controller: external}
  - {id: ts1, role: target, start: [TSX, TSY], goal: [TSX, -9.5], heading_deg: 180, speed_kn: 10}
"""


def test_with_the_autopilot_learning_its_rudder_in_transit_is_reported_and_with_steer_applied():
    far = load_scenario_text(TRANSIT.replace("TSX", "-9").replace("TSY", "-8"))  # never in the action area
    near = load_scenario_text(TRANSIT.replace("TSX", "0").replace("TSY", "2.5"))  # head-on, in it from the start
    action = np.array([[25.0, 14.0], [25.0, 14.0]])
    plain = OwnShipVecEnv([far, near])
    plain.reset(0)
    assert "override" not in plain.step(action)[-1]
    assert (plain.world.command[:, 0, 0] == 25.0).all()  # a caller-driven ship keeps its rudder by default
    for learning in ("steer", "teach"):
        env = OwnShipVecEnv([far, near], EnvConfig(transit_autopilot_learning=learning))
        env.reset(0)
        w = env.world
        assert w.report.n_in_action_area[:, 0].tolist() == [0, 1]
        want = Autopilot(w.vessels).rudder_deg(w.heading, w.heading + w.heading_error, w.sog_kn, w.max_rudder_deg, 5.0)
        assert 1.0 < want[0, 0] < 25.0  # the goal lies 18° to starboard
        info = env.step(action)[-1]
        teacher = info["teacher"]
        assert teacher[0, 0] == want[0, 0]
        assert np.isnan(teacher[0, 1]) and np.isnan(teacher[1]).all()  # the speed, and the ship in an encounter
        assert w.command[1, 0, 0] == 25.0
        if learning == "steer":  # the autopilot's rudder stood in place of the action
            assert w.command[0, 0, 0] == want[0, 0] and w.on_autopilot[0, 0]
            assert np.array_equal(info["override"], teacher, equal_nan=True)
        else:  # DAgger: the ship keeps its rudder, the autopilot says what it would give
            assert w.command[0, 0, 0] == 25.0 and not w.on_autopilot[0, 0]
            assert "override" not in info
