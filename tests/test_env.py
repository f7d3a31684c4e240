"""The PettingZoo and Gymnasium environments: API conformance, determinism, endings and bad input."""

import csv
from pathlib import Path

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test
from pettingzoo.utils.conversions import parallel_to_aec
from scenario_text import own_ship_and_crossing_ts

import marine_marl
from marine_marl.env import MarineGymEnv, MarineParallelEnv, Outcome, World
from marine_marl.env.config import env_config
from marine_marl.errors import InputError
from marine_marl.scenario import load_scenario, load_scenario_text
from marine_marl.sensing.encounter import Compliance, Encounter

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted((ROOT / "scenarios").glob("*.yaml"))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_parallel_api(path):
    parallel_api_test(marine_marl.parallel_env(path), num_cycles=200)


def test_aec_api_observations_in_their_spaces():
    api_test(
        parallel_to_aec(marine_marl.parallel_env(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml")), num_cycles=200
    )


def test_gymnasium_wrapper_passes_check_env():
    check_env(MarineGymEnv(ROOT / "scenarios/table3_head_on.yaml"), skip_render_check=True)


def test_gymnasium_make_finds_the_registered_env_and_normalised_actions_span_the_box():
    import gymnasium

    env = gymnasium.make(
        "marine_marl/MarineGym-v0", scenario=ROOT / "scenarios/table3_head_on.yaml", normalize_actions=True
    )
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space.low.tolist() == [-1.0, -1.0]
    assert env.action_space.high.tolist() == [1.0, 1.0]
    env.reset(seed=0)
    world = env.unwrapped.parallel.world
    for action, rudder in (([1.0, 0.0], 25.0), ([-1.0, 0.0], -25.0), ([0.0, 0.0], 0.0), ([3.0, 0.0], 25.0)):
        env.step(np.array(action, np.float32))
        assert world.command[0, 0, 0] == rudder  # [-1, 1] onto [-25, 25] deg, clipped


def _episode(seed, scenario="table5_quanzhou.yaml"):
    """A whole episode with random actions for the OS and scripted TSs; every ship's positions each step."""
    env = marine_marl.parallel_env(ROOT / "scenarios" / scenario)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    track = []
    while env.agents:
        act = {"os": rng.uniform([-25, 0], [25, 20])} if "os" in env.agents else {}
        env.step(act)
        track.append(env.world.state.data.copy())
    return np.stack(track)


def test_same_seed_same_episode_bit_for_bit():
    a, b = _episode(3), _episode(3)
    assert a.shape == b.shape
    assert a.shape[0] > 10
    assert np.array_equal(a, b)


def test_wave_phase_follows_the_seed():
    a, b = _episode(3, "table3_head_on.yaml"), _episode(4, "table3_head_on.yaml")
    assert not np.array_equal(a[:5], b[:5])


def test_ended_agents_leave_and_empty_step_is_harmless():
    env = marine_marl.parallel_env(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml")
    env.reset(seed=0)
    seen_end = set()
    while env.agents:
        _, _, term, trunc, _ = env.step({})
        ended = {a for a in term if term[a] or trunc[a]}
        assert not ended & set(env.agents)
        seen_end |= ended
    assert seen_end == set(env.possible_agents)
    assert env.step({}) == ({}, {}, {}, {}, {})


def test_actions_for_ended_agents_are_ignored():
    env = marine_marl.parallel_env(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml")
    env.reset(seed=0)
    while "ts1" in env.agents:
        env.step({})
    before = env.world.command[0, 1].copy()
    env.step({"ts1": [25.0, 20.0]})
    assert np.array_equal(env.world.command[0, 1], before)


def test_nan_action_names_the_agent():
    env = marine_marl.parallel_env(ROOT / "scenarios/table3_head_on.yaml")
    env.reset(seed=0)
    with pytest.raises(InputError, match="'os'.*not finite"):
        env.step({"os": [np.nan, 10.0]})


def test_a_land_clearance_inside_the_collision_distance_is_refused():
    from marine_marl.env.config import env_config

    head_on = [load_scenario(ROOT / "scenarios/table3_head_on.yaml")]
    World(head_on, env_config(rewards={"land_clearance_nm": 0.25}))  # beyond d_collision 0.136 nm: accepted
    with pytest.raises(InputError, match="rewards.land_clearance_nm: 0.1 nm must exceed the collision distance"):
        World(head_on, env_config(rewards={"land_clearance_nm": 0.1}))


def test_unknown_agent_raises():
    env = marine_marl.parallel_env(ROOT / "scenarios/table3_head_on.yaml")
    env.reset(seed=0)
    with pytest.raises(InputError, match="unknown agent"):
        env.step({"ts9": [0.0, 10.0]})


def test_out_of_box_action_is_clipped():
    env = marine_marl.parallel_env(ROOT / "scenarios/table3_overtaking.yaml")  # TS in the action area from t = 0
    env.reset(seed=0)
    env.step({"os": [90.0, 99.0]})
    assert env.world.command[0, 0].tolist() == [25.0, 20.0]


def test_free_speed_outside_the_action_area():
    # §3.3.2: far from every TS the commanded speed is 14 kn whatever the action says
    env = marine_marl.parallel_env(ROOT / "scenarios/table3_crossing_stand_on.yaml")
    env.reset(seed=0)
    assert env.world.report.n_in_action_area[0, 0] == 0
    env.step({"os": [0.0, 5.0]})
    assert env.world.command[0, 0, 1] == 14.0


@pytest.mark.parametrize(
    "ts_heading, want_closing, want_across", [(180.0, 24.0, 0.0), (270.0, 14.0, -10.0), (90.0, 14.0, 10.0)]
)
def test_radar_contacts_give_the_ts_velocity_along_and_across_its_line(ts_heading, want_closing, want_across):
    # OS north at 14 kn, a 10 kn TS 2 nm dead ahead: head-on it closes at 24 kn; crossing it closes at the OS's
    # 14 kn and moves across the bow at 10 kn, to port (counter-clockwise, -) heading west, to starboard heading east
    sc = own_ship_and_crossing_ts(0.0, (0.0, 2.0), ts_heading)
    env = marine_marl.parallel_env(sc, contacts=True)
    obs = env.reset(seed=0)[0]["os"]
    n = env.world.n_lines
    assert obs.shape == (n + 5 + 3 * n,)
    assert env.observation_space("os").contains(obs)
    np.testing.assert_array_equal(obs[: n + 5], env.world.observations(contacts=False)[0, 0].astype(obs.dtype))
    flag, closing, across = obs[n + 5 :].reshape(3, n)
    assert flag.tolist() == [1.0] + [0.0] * (n - 1)  # line 0 alone sees the TS; the others see nothing
    assert closing[0] == pytest.approx(want_closing, abs=1e-3)
    assert across[0] == pytest.approx(want_across, abs=1e-3)
    assert not closing[1:].any()
    assert not across[1:].any()
    assert env.world.layout().name == "marine_marl.obs.v1+contacts:37"


@pytest.mark.parametrize(
    "ts_side, authority, ceiling, want",
    [
        (-1, "duty", "vessel", 14.0),
        (-1, "action_area", "vessel", 20.0),
        (1, "duty", "vessel", 20.0),
        (1, "duty", "free", 14.0),
        (-1, "action_area", "free", 14.0),
    ],
)
def test_speed_authority_in_the_action_area(ts_side, authority, ceiling, want):
    # "duty": a stand-on ship keeps her speed (Rule 17); one that must give way gets the speed she asks, up to the
    # free speed with the "free" ceiling
    sc = own_ship_and_crossing_ts(0.0, (2.0 * ts_side, 2.2), 90.0 if ts_side < 0 else 270.0)
    env = marine_marl.parallel_env(sc, speed_authority=authority, encounter_speed_max=ceiling)
    env.reset(seed=0)
    while env.world.report.n_in_action_area[0, 0] == 0:
        env.step({"os": [0.0, 20.0]})
        assert env.world.command[0, 0, 1] == 14.0
    assert env.world.enc_state.encounter[0, 0, 1] == (
        Encounter.CROSSING_STAND_ON if ts_side < 0 else Encounter.CROSSING_GIVE_WAY
    )
    assert not env.world.report.in_danger[0, 0]
    env.step({"os": [0.0, 20.0]})
    assert env.world.command[0, 0, 1] == want
    env.step({"os": [0.0, 5.0]})
    assert env.world.command[0, 0, 1] == (14.0 if authority == "duty" and ts_side < 0 else 5.0)  # slowing is free


def test_above_the_free_speed_only_in_immediate_danger():
    # the "free" ceiling: a TS closing head-on from 1 nm enters the action area at once and the domain later; the
    # own ship asking 20 kn gets 14 kn until then, 20 kn inside
    env = marine_marl.parallel_env(own_ship_and_crossing_ts(0.0, (0.0, 1.0), 180.0), encounter_speed_max="free")
    env.reset(seed=0)
    got = {False: set(), True: set()}
    for _ in range(40):
        report = env.world.report  # the command of a step follows what the step before it sensed
        crowded, danger = bool(report.n_in_action_area[0, 0]), bool(report.in_danger[0, 0])
        env.step({"os": [0.0, 20.0]})
        if env.agents and crowded:
            got[danger].add(float(env.world.command[0, 0, 1]))
    assert got == {False: {14.0}, True: {20.0}}, got
    with pytest.raises(InputError, match="free_speed_kn"):
        env_config(encounter_speed_max="free", free_speed_kn=None)


@pytest.mark.parametrize("window_s", [0.0, 20.0])
def test_a_ship_yawing_about_her_course_keeps_it(window_s):
    # Rule 17 judges the course: with the 20 s mean heading a stand-on ship swinging ±14° about 180° (across the
    # ±180° cut) every step keeps her course; judged by the heading itself she breaks it every other step.
    env = marine_marl.parallel_env(
        own_ship_and_crossing_ts(180.0, (2.0, -2.2), 270.0), encounter={"course_window_s": window_s}
    )
    env.reset(seed=0)
    judged, heading = [], []
    for k in range(60):
        env.step({"os": [3.0 if k == 0 else 6.0 * (-1) ** k, 14.0]})
        heading.append(np.degrees(env.world.heading[0, 0]) % 360.0)
        if env.world.enc_state.encounter[0, 0, 1] == Encounter.CROSSING_STAND_ON:
            judged.append(env.world.report.compliance[0, 0, 1])
    assert min(heading[-10:]) < 170.0
    assert max(heading[-10:]) > 190.0
    assert len(judged) > 20
    violations = sum(c == Compliance.VIOLATION for c in judged)
    assert (violations == 0) if window_s else (violations >= len(judged) // 3)


def test_external_ship_needs_an_action():
    text = (ROOT / "scenarios/table3_head_on.yaml").read_text().replace("controller: colregs", "controller: external")
    env = marine_marl.parallel_env(load_scenario_text(text, base_dir=ROOT / "scenarios"))
    env.reset(seed=0)
    with pytest.raises(InputError, match="'os'.*external"):
        env.step({})


def test_bad_override_is_located():
    with pytest.raises(InputError, match="radar.range_nm"):
        marine_marl.parallel_env(ROOT / "scenarios/table3_head_on.yaml", radar={"range_nm": -1})


def test_goal_ends_the_agent_with_the_goal_reward():
    sc = load_scenario_text(
        "name: g\nships:\n  - {id: os, role: own, start: [0, 0], goal: [0, 0.3], speed_kn: 14, controller: waypoints}\n"
    )
    env, full = marine_marl.parallel_env(sc), marine_marl.parallel_env(sc, infos="full")
    env.reset(seed=0)
    full.reset(seed=0)
    total, infos = 0.0, None
    while env.agents:
        _, rew, term, _, infos = env.step({})
        full_infos = full.step({})[4]
        total += rew["os"]
    assert term["os"]
    assert infos["os"]["outcome"] == Outcome.GOAL and full_infos["os"]["outcome"] == "goal"
    assert infos["os"]["reward_ending"] == full_infos["os"]["reward_terms"]["ending"] == 5000.0


def test_collision_ends_both_ships():
    sc = load_scenario_text("""name: c
ships:
  - {id: os, role: own, start: [0, 0], goal: [0, 3], speed_kn: 14, controller: constant}
  - {id: ts1, role: target, start: [0, 1.0], goal: [0, -3], speed_kn: 14, controller: constant}
""")
    w = World([sc])
    w.reset(0)
    while w.active.any():
        res = w.step()
    assert w.outcome[0].tolist() == [2, 2]  # Outcome.COLLISION
    assert res.rewards.ending[0].tolist() == [-2000.0, -2000.0]
    assert res.obs[0, :, -1].tolist() == [1.0, 1.0]  # Eq. 16's collision flag D_t


def test_grounding_on_the_chart_edge():
    sc = load_scenario_text(
        "name: e\nopen_water_half_width_nm: 1\nships:\n  - {id: os, role: own, start: [0, 0],"
        " goal: [0, 0.8], heading_deg: 90, speed_kn: 14, controller: constant}\n"
    )
    w = World([sc])
    w.reset(0)
    while w.active.any():
        w.step()
    assert w.outcome[0, 0] == 3  # Outcome.GROUNDING
    assert w.pos[0, 0, 0] == pytest.approx(1.0 - 0.136, abs=0.04)  # stopped at d_collision from the edge


def test_batched_world_equals_single_worlds():
    scs = [
        load_scenario(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml"),
        load_scenario(ROOT / "scenarios/table3_head_on.yaml"),
    ]
    both = World(scs)
    singles = [World([s]) for s in scs]
    both.reset(7)
    for w in singles:
        w.reset(7)
    both.weather[1] = singles[1].weather[0]  # seeds differ per env index; give both the same sea
    both.weather[0] = singles[0].weather[0]
    for _ in range(60):
        rb = both.step()
        rs = [w.step() for w in singles]
    assert np.array_equal(rb.obs[0, :5], rs[0].obs[0])
    assert np.array_equal(rb.obs[1, :2], rs[1].obs[0])


def test_rgb_render():
    env = marine_marl.parallel_env(ROOT / "scenarios/table3_head_on.yaml", render_mode="rgb_array")
    env.reset(seed=0)
    env.step({})
    img = env.render()
    assert img.ndim == 3
    assert img.shape[2] == 3
    assert img.dtype == np.uint8
    assert img.std() > 0
    env.close()


def test_autoreset_restarts_an_ended_environment_on_the_next_step():
    short = load_scenario_text(
        "name: s\nships:\n  - {id: os, role: own, start: [0, 0], goal: [0, 0.3], speed_kn: 14, controller: constant}\n"
    )
    long_ = load_scenario_text(
        "name: l\nships:\n  - {id: os, role: own, start: [0, 0], goal: [0, 5], speed_kn: 14, controller: constant}\n"
    )
    w = World([short, long_])
    first = w.reset(0)
    res = w.step(autoreset=True)
    while not res.ended[0, 0]:
        res = w.step(autoreset=True)
    assert res.rewards.ending[0, 0] == 5000.0
    assert not res.reset.any()
    res = w.step(autoreset=True)
    assert res.reset.tolist() == [True, False]
    assert np.array_equal(res.obs[0], first[0])
    assert res.rewards.total[0, 0] == 0.0
    assert not res.ended[0, 0]
    assert w.steps.tolist()[0] == 0
    assert w.active[0, 0]
    res = w.step(autoreset=True)
    assert not res.reset.any()
    assert w.steps[0] == 1


def test_env_benchmark_reports_both_paths():
    from marine_marl.evaluation.bench import bench_env

    rows = bench_env(min_time_s=0.05)
    assert [r["case"].split(",")[0] for r in rows] == ["ParallelEnv", "batched core"]
    assert all(r["agent_steps_per_s"] > 0 and r["target"] in (10_000, 100_000) for r in rows)


def test_the_benchmark_harness_gives_every_live_agent_an_action_in_its_box_and_counts_them():
    from marine_marl.evaluation.bench import _env_scenario, _parallel_stepper

    env = marine_marl.parallel_env(_env_scenario())
    seen, step = [], env.step

    def recording_step(actions):
        seen.append((list(env.agents), actions))
        return step(actions)

    env.step = recording_step
    parallel_step, count = _parallel_stepper(env)
    for _ in range(60):
        parallel_step()
    assert count[0] == sum(len(actions) for _, actions in seen) > 0
    for live, actions in seen:
        assert list(actions) == live
        assert all(env.action_space(a).contains(act) for a, act in actions.items())
    assert len({tuple(np.round(act, 3)) for _, actions in seen for act in actions.values()}) > 100  # drawn afresh


def test_env_config_file_is_read_and_its_errors_are_located(tmp_path):
    from marine_marl.env.config import read_env_config

    good = tmp_path / "env.yaml"
    good.write_text("speed_authority: action_area\nencounter: {course_window_s: 0}\n")
    cfg = read_env_config(good)
    assert cfg.speed_authority == "action_area"
    assert cfg.encounter.course_window_s == 0.0
    for text, key in (
        ("speed_authority: sometimes\n", "speed_authority"),
        ("radar: {range_nm: -1}\n", "radar.range_nm"),
        ("rewards: {d_collision_nm: 0.2}\n", "rewards.d_collision_nm"),  # the scenario's, never overwritten silently
        ("[1, 2]\n", None),
        ("a: [unclosed\n", None),
    ):
        good.write_text(text)
        with pytest.raises(InputError) as e:
            read_env_config(good)
        assert e.value.file == str(good)
        assert e.value.key == key


@pytest.mark.policy
def test_run_command_takes_an_env_file(tmp_path):
    from click.testing import CliRunner

    from marine_marl.cli import main

    env = tmp_path / "env.yaml"
    env.write_text("free_speed_kn: 10\n")
    out = tmp_path / "out"
    res = CliRunner().invoke(
        main,
        [
            "run",
            str(ROOT / "scenarios/table3_crossing_stand_on.yaml"),
            "--agent",
            f"os=policy:{ROOT / 'policies/ppo_gru.pt'}",
            "--env",
            str(env),
            "--out",
            str(out),
        ],
    )
    assert res.exit_code == 0, res.output
    rows = [r for r in csv.DictReader(open(out / "trajectory.csv")) if r["ship"] == "os"]
    assert float(rows[1]["speed_cmd"]) == 10.0  # the first command, far from the TS: the free speed of the file


def test_the_parallel_envs_doc_card_has_a_version_history_entry_for_its_version():
    from marine_marl.env import parallel

    version = MarineParallelEnv.metadata["name"].rpartition("_")[2]  # marine_marl_v0 -> v0
    history = parallel.__doc__.split("Version history")[1]
    assert f"\n- {version}:" in history


def test_parallel_env_takes_controllers_per_ship_and_render_takes_its_mode():
    env = marine_marl.parallel_env(
        ROOT / "scenarios/table3_head_on.yaml", controllers={"os": "external", "ts1": "external"}
    )
    env.reset(seed=0)
    with pytest.raises(InputError, match="'ts1' has controller 'external'"):
        env.step({"os": [0.0, 14.0]})  # every ship is the caller's now
    obs, *_ = env.step({"os": [0.0, 14.0], "ts1": [5.0, 10.0]})
    assert set(obs) == {"os", "ts1"}
    assert env.world.command[0, 1, 0] == 5.0
    with pytest.raises(InputError, match="no ship"):
        marine_marl.parallel_env(ROOT / "scenarios/table3_head_on.yaml", controllers={"ts9": "external"})
    assert env.render(None) is None  # no render_mode: nothing drawn, as PettingZoo says
    with pytest.raises(InputError, match="render_mode=None"):
        env.render("rgb_array")


def _two_ts_meeting(pass_through: bool, ts2_controller: str = "constant"):
    """Two TSs head-on on one line at 10 kn each, 1 nm apart (they meet after 3 min); the own ship sails far off."""
    return load_scenario_text(
        f"name: ghosts\nts_pass_through: {str(pass_through).lower()}\nships:\n"
        "  - {id: os, role: own, start: [-5, -5], goal: [-5, 5], speed_kn: 10, controller: constant}\n"
        "  - {id: ts1, role: target, start: [0, -0.5], goal: [0, 3], speed_kn: 10, controller: constant}\n"
        f"  - {{id: ts2, role: target, start: [0, 0.5], goal: [0, -3], speed_kn: 10, controller: {ts2_controller}}}\n"
    )


@pytest.mark.parametrize(
    "pass_through, ts2_controller, want", [(False, "constant", Outcome.COLLISION), (True, "constant", Outcome.RUNNING)]
)
def test_scripted_tss_pass_through_each_other_when_the_scenario_says_so(pass_through, ts2_controller, want):
    env = marine_marl.parallel_env(_two_ts_meeting(pass_through, ts2_controller))
    env.reset(seed=0)
    infos = {}
    for _ in range(60):  # 5 min: past the meeting
        _, _, _, _, step_infos = env.step({})
        infos.update(step_infos)
    assert infos["ts1"]["outcome"] == want and infos["ts2"]["outcome"] == want
    assert infos["os"]["outcome"] == Outcome.RUNNING


def test_a_caller_driven_ts_still_collides_with_a_scripted_one():
    env = marine_marl.parallel_env(_two_ts_meeting(True))
    env.reset(seed=0)
    infos = {}
    for _ in range(60):
        if "ts2" not in env.agents:
            break
        _, _, _, _, step_infos = env.step({"ts2": [0.0, 10.0]})  # the caller holds ts2 on the same line
        infos.update(step_infos)
    assert infos["ts2"]["outcome"] == Outcome.COLLISION


@pytest.mark.parametrize("infos", ["numeric", "full"])
def test_infos_keep_their_keys_from_reset_to_the_end(infos):
    env = marine_marl.parallel_env(ROOT / "scenarios/table3_head_on.yaml", infos=infos)
    _, first = env.reset(seed=0)
    keys = {a: set(i) for a, i in first.items()}
    for _ in range(5):
        step_infos = env.step({})[4]
        assert {a: set(i) for a, i in step_infos.items()} == {a: keys[a] for a in step_infos}
        if infos == "numeric":  # TorchRL and RLlib stack them into tensors
            assert all(isinstance(v, (int, float)) for i in step_infos.values() for v in i.values())


def test_full_infos_name_each_ts_in_the_action_area_and_unknown_kinds_are_refused():
    env = marine_marl.parallel_env(ROOT / "scenarios/table3_head_on.yaml", infos="full")
    env.reset(seed=0)
    seen: dict = {}
    while env.agents:
        for agent, info in env.step({})[4].items():
            for ts, e in info["encounters"].items():
                seen.setdefault((agent, ts), set()).add(e["encounter"])
    assert "head_on" in seen[("os", "ts1")]
    with pytest.raises(InputError, match="infos"):
        marine_marl.parallel_env(ROOT / "scenarios/table3_head_on.yaml", infos="strings")


def test_the_mpe2_comparison_measures_both_paths_in_rounds_and_is_skipped_without_mpe2(monkeypatch):
    from click.testing import CliRunner

    from marine_marl.cli import main
    from marine_marl.evaluation.bench import compare_mpe2

    pytest.importorskip("mpe2")
    rows = compare_mpe2(min_time_s=0.05, rounds=2)
    assert [r["case"].split(" /")[0] for r in rows] == ["ParallelEnv", "batched core"]
    for r in rows:
        assert r["rounds"] == 2 and 0 < r["ratio_min"] <= r["ratio_median"] <= r["ratio_max"]
        assert r["meets_target"] == (r["ratio_median"] >= r["target_ratio"])
    monkeypatch.setitem(__import__("sys").modules, "mpe2", None)  # as if not installed
    res = CliRunner().invoke(main, ["bench", "--compare", "mpe2", "--seconds", "0.05", "--rounds", "1"])
    assert res.exit_code == 0 and res.output.startswith("skipped: mpe2 is not installed")


def test_the_step_cap_truncates_the_ships_still_sailing_and_keeps_the_others_outcomes():
    sc = load_scenario(ROOT / "scenarios/table4_nanjing_zhenjiang.yaml").model_copy(update={"max_steps": 4})
    w = World([sc])
    w.reset(0)
    w.active[0, 1] = False  # as if ended before: no ending of her own this step
    w.outcome[0, 1] = Outcome.GROUNDING
    for _ in range(3):
        res = w.step()
        assert not res.truncated.any()
    res = w.step()
    assert res.truncated[0].tolist() == [i != 1 for i in range(len(sc.ships))]
    assert not res.terminated.any()
    assert w.outcome[0].tolist() == [Outcome.GROUNDING if i == 1 else Outcome.TIMEOUT for i in range(len(sc.ships))]
    assert not w.active.any()


@pytest.mark.parametrize("threads", [False, True])
@pytest.mark.parametrize("course_window_s", [0.0, 20.0])
def test_the_sense_pass_gives_the_numbers_of_each_modules_own_function(threads, course_window_s):
    import copy

    from marine_marl.env import route
    from marine_marl.sensing.encounter import assess_encounters
    from marine_marl.sensing.radar import cast_radar
    from marine_marl.vessel.dynamics import sensed_motion

    names = ("table4_nanjing_zhenjiang.yaml", "table5_quanzhou.yaml", "table3_head_on.yaml")
    cfg = env_config(threads_min_envs=1 if threads else 1000, encounter={"course_window_s": course_window_s})
    w = World([load_scenario(ROOT / "scenarios" / n) for n in names], cfg)
    w.reset(3)
    rng = np.random.default_rng(0)
    high = np.stack([w.max_rudder_deg, w.max_speed_kn], axis=-1)
    for _ in range(25):
        w.step(rng.uniform(high * [-1.0, 0.0], high), w.active.copy())
    log, enc_state = copy.deepcopy(w.course_log), copy.deepcopy(w.enc_state)
    w._sense()

    pos, heading, vel, sog = sensed_motion(w.state, w.weather)
    radar, hit, ship = cast_radar(w.grid, w.chart_id, pos, heading, w.active, cfg.radar)
    domain = w.domain_lines.radii(sog, w.length_m)
    reach = max(2.0 * w.d_collision_nm, cfg.rewards.land_clearance_nm)
    land = w.grid.nearest_distance(w.chart_id, pos, w.active, reach)
    course = log.course(heading)
    report = assess_encounters(pos, vel, course, w.active, domain, enc_state, cfg.encounter, cfg.action_area)
    goal = route.GoalGeometry.of(pos, heading, w.goal, w.route, w.route_idx)
    assert (hit == 1).any() and (hit == 2).any() and report.in_action_area.any()  # land and ships in sight
    want = {"pos": pos, "heading": heading, "vel_kn": vel, "sog_kn": sog, "radar": radar, "radar_hit": hit}
    want |= {"radar_ship": ship, "domain": domain, "land_nm": land, "course": course, "d_goal": goal.d_goal}
    want |= {"d_target": goal.d_target, "d_to_go": goal.d_to_go, "heading_error": goal.heading_error}
    for name, value in want.items():
        assert np.array_equal(getattr(w, name), value), name
    for name in ("range_nm", "tcpa_s", "domain_radius_nm", "compliance", "n_in_action_area", "in_danger"):
        assert np.array_equal(getattr(w.report, name), getattr(report, name)), name
    assert np.array_equal(w.enc_state.encounter, enc_state.encounter)
    assert np.array_equal(w.course_log.log, log.log)


@pytest.mark.parametrize("module", ["sense", "events"])
def test_a_compiled_pass_hashes_the_source_of_every_kernel_it_calls(module):
    # numba's cache checks only the pass's own file; a kernel of a module outside the hash would go stale in it
    import importlib

    from numba.core.registry import CPUDispatcher

    from marine_marl.env.compiled import sources_hash

    m = importlib.import_module(f"marine_marl.env.{module}")
    called = {v.py_func.__module__ for v in vars(m).values() if isinstance(v, CPUDispatcher)}
    assert len(called) >= 2 and called - {m.__name__} <= {k.__name__ for k in m.KERNEL_MODULES}
    stamp = sources_hash(m.KERNEL_MODULES)
    passes = [v for v in vars(m).values() if isinstance(v, CPUDispatcher) and v.py_func.__closure__]
    assert passes and all([c.cell_contents for c in p.py_func.__closure__] == [stamp] for p in passes)


def test_the_segment_cell_changes_no_reading():
    # segment_cell_nm is a speed setting: radar lines and land distances are exact at any cell
    sc = load_scenario(ROOT / "scenarios/table5_quanzhou.yaml")
    runs = []
    for cell in (0.2, 0.75, 2.0):
        w = World([sc, sc], env_config(segment_cell_nm=cell))
        w.reset(1)
        rng = np.random.default_rng(0)
        high = np.stack([w.max_rudder_deg, w.max_speed_kn], axis=-1)
        seen = [w.step(rng.uniform(high * [-1.0, 0.0], high), w.active.copy(), autoreset=True).obs for _ in range(40)]
        runs.append((np.stack(seen), w.land_nm.copy(), w.state.data.copy()))
    assert (runs[0][0][..., :37] < 5.0).any()  # land in sight
    for other in runs[1:]:
        assert all(np.array_equal(a, b) for a, b in zip(runs[0], other))


def test_threads_change_no_number_of_an_episode():
    # the dynamics, the sense pass and the Judge spread the envs over numba's threads in large batches
    scs = [load_scenario(ROOT / "scenarios" / n) for n in ("table4_nanjing_zhenjiang.yaml", "table5_quanzhou.yaml")]
    runs = []
    for threads_min_envs in (1, 1000):
        w = World(scs * 3, env_config(threads_min_envs=threads_min_envs))
        assert w._threads == (threads_min_envs == 1)
        w.reset(5)
        rng = np.random.default_rng(0)
        high = np.stack([w.max_rudder_deg, w.max_speed_kn], axis=-1)
        steps = [w.step(rng.uniform(high * [-1.0, 0.0], high), w.real.copy(), autoreset=True) for _ in range(100)]
        runs.append([np.stack([getattr(r, k) for r in steps]) for k in ("obs", "terminated", "reset")])
        runs[-1] += [np.stack([r.rewards.total for r in steps]), w.state.data, w.report.compliance]
    assert runs[0][1].any()  # ships ended
    assert all(np.array_equal(a, b) for a, b in zip(*runs))
