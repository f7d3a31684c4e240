"""Each reward term (Eq. 18-22) and the sum (Eq. 23) on constructed states, against hand-computed values."""

import numpy as np
import pytest

from marine_marl.rewards import RewardConfig, compute_rewards
from marine_marl.scenario import Scenario
from marine_marl.sensing.encounter import Compliance as C

CFG = RewardConfig()
D_COLLISION, D_GOAL = (
    Scenario.model_fields["collision_distance_nm"].default,
    Scenario.model_fields["goal_distance_nm"].default,
)
N_LINES = 37


def rewards(n, cfg=CFG, **given):
    """compute_rewards for one env of n ships: far from obstacles, 2 nm from the goal and not moving, no TS in the
    action area, nothing inside the domain, step 10, unless ``given`` says otherwise (arrays of the full shape)."""
    state = {
        "d_obstacle_nm": np.full((1, n), 1.0),
        "land_nm": np.full((1, n), 1.0),
        "d_to_go_nm": np.full((1, n), 2.0),
        "prev_d_to_go_nm": np.full((1, n), 2.0),
        "steps": np.full((1, n), 10),
        "radar_nm": np.full((1, n, N_LINES), 5.0),
        "domain_radii": np.full((1, n, N_LINES), 0.2),
        "compliance": np.zeros((1, n, n), np.int8),
        "active": np.ones((1, n), bool),
        "heading_error": np.zeros((1, n)),
    }
    state.update(given)
    if "prev_d_to_go_nm" not in given:
        state["prev_d_to_go_nm"] = state["d_to_go_nm"]
    return compute_rewards(**state, cfg=cfg, d_collision_nm=D_COLLISION, d_goal_nm=D_GOAL)


def test_table2_defaults():
    assert (CFG.beta, CFG.gamma, CFG.zeta, CFG.eta) == (-0.35, 6.0, -3.5, 0.008)
    assert (CFG.r_collision, CFG.r_goal, CFG.gamma_h, CFG.eta_h) == (-2000.0, 5000.0, 2.0, 5.0)
    assert (D_COLLISION, D_GOAL) == (0.136, 0.12)  # the scenario's, the one source of Eq. 18's distances


def test_ending_collision_first_then_goal():
    terms = rewards(
        5, d_obstacle_nm=np.array([[0.1, 0.136, 0.5, 0.5, 0.1]]), d_to_go_nm=np.array([[3.0, 3.0, 0.1, 3.0, 0.05]])
    )
    assert terms.ending.tolist() == [[-2000.0, -2000.0, 5000.0, 0.0, -2000.0]]


@pytest.mark.parametrize("unit, per_nm", [("m", 1852.0), ("nm", 1.0)])
def test_guided_rewards_closing_on_the_goal(unit, per_nm):
    step = 14 * 5 / 3600  # 14 kn for 5 s straight at the goal: 0.01944 nm, 36.01 m
    terms = rewards(
        2,
        d_to_go_nm=np.array([[2.0 - step, 2.0 + step]]),
        prev_d_to_go_nm=np.array([[2.0, 2.0]]),
        cfg=RewardConfig(guided_distance_unit=unit),
    )
    np.testing.assert_allclose(terms.guided, [[0.35 * step * per_nm, -0.35 * step * per_nm]])


def test_course_keeping_only_while_no_ts_is_in_the_action_area():
    # κ (cos ψ_e − 1): off by default; with κ = 10, 60° off the goal costs 5 a step, but not once a TS is in the area
    psi = np.array([[np.pi / 3, np.pi / 3, -np.pi, 0.0]])
    comp = np.zeros((1, 4, 4), np.int8)
    comp[0, 1, 0] = C.VIOLATION
    assert not rewards(4, heading_error=psi, compliance=comp).guided.any()
    terms = rewards(4, RewardConfig(course_keeping=10.0), heading_error=psi, compliance=comp)
    np.testing.assert_allclose(terms.guided, [[-5.0, 0.0, -20.0, 0.0]], atol=1e-12)
    np.testing.assert_allclose(terms.total - terms.guided, rewards(4, heading_error=psi, compliance=comp).total)


def test_colregs_cases():
    comp = np.zeros((7, 3, 3), np.int8)  # seven envs of three ships; ship 0 observes TSs 1 and 2
    comp[:, 0, 1:] = [
        [0, 0],
        [C.COMPLIANT, 0],
        [C.VIOLATION, 0],
        [C.COMPLIANT, C.VIOLATION],
        [C.COMPLIANT, C.COMPLIANT],
        [C.IMMEDIATE_DANGER, C.COMPLIANT],
        [0, 0],
    ]
    d_goal = np.full((7, 3), 2.0)
    d_goal[6, 0] = 0.05
    terms = compute_rewards(
        np.ones((7, 3)),
        np.ones((7, 3)),
        d_goal,
        d_goal,
        np.zeros((7, 3)),
        np.full((7, 3, N_LINES), 5.0),
        np.full((7, 3, N_LINES), 0.2),
        comp,
        np.ones((7, 3), bool),
        np.zeros((7, 3)),
        CFG,
        D_COLLISION,
        D_GOAL,
    )
    np.testing.assert_allclose(
        terms.colregs[:, 0],
        [
            2.0 / 2.0,  # no TS in the action area: γ_h / d
            6.0 * 2.0,  # compliant: +γ d
            -6.0 * 2.0,  # violating: −γ d
            0.0,  # one of each: their mean
            6.0 * 2.0,
            0.0,  # immediate danger overrides
            2.0 / 0.12,
        ],
    )  # γ_h / d floored at d_goal


def test_a_violation_weight_of_its_own_charges_breaches_alone_more():
    comp = np.zeros((1, 3, 3), np.int8)
    cfg = RewardConfig(gamma=1.0, gamma_violation=5.0)
    for row, want in (
        ([C.COMPLIANT, 0], 1.0 * 2.0),
        ([C.VIOLATION, 0], -5.0 * 2.0),
        ([C.COMPLIANT, C.VIOLATION], -2.0 * 2.0),
    ):
        comp[0, 0, 1:] = row
        assert rewards(3, cfg, compliance=comp).colregs[0, 0] == pytest.approx(want), row
        assert rewards(3, cfg.model_copy(update={"gamma_violation": None}), compliance=comp).colregs[0, 0] == (
            pytest.approx(1.0 * 2.0 * (row.count(C.COMPLIANT) - row.count(C.VIOLATION)) / len([r for r in row if r]))
        )


def test_domain_penalty_deepens_with_the_violation():
    radar = np.full((1, 2, N_LINES), 5.0)
    radar[0, 0, 0], radar[0, 0, 5] = 0.1, 0.15  # 0.1 and 0.05 nm inside the 0.2 nm domain
    terms = rewards(2, radar_nm=radar)
    assert terms.domain[0, 0] == pytest.approx(-3.5 * np.exp((0.1**2 + 0.05**2) / 4.0))
    assert terms.domain[0, 1] == 0.0
    radar[0, 1, 7] = 0.2 - 1e-12  # just inside: the penalty starts at ζ
    assert rewards(2, radar_nm=radar).domain[0, 1] == pytest.approx(-3.5)


def test_land_clearance_grows_linearly_to_zeta_land_at_d_collision():
    # c = 0.25 nm, d_collision 0.136: land 0.25 off costs nothing, 0.193 off half of ζ_land, 0.136 off all of it
    land = np.array([[1.0, 0.25, 0.193, 0.136, 0.1]])
    assert not rewards(5, land_nm=land).domain.any()  # off by default
    terms = rewards(5, RewardConfig(land_clearance_nm=0.25, zeta_land=-20.0), land_nm=land)
    np.testing.assert_allclose(terms.domain, [[0.0, 0.0, -10.0, -20.0, -20.0]])
    radar = np.full((1, 1, N_LINES), 5.0)
    radar[0, 0, 4] = 0.1  # added to Eq. 21's term
    both = rewards(1, RewardConfig(land_clearance_nm=0.25), land_nm=np.array([[0.193]]), radar_nm=radar)
    assert both.domain[0, 0] == pytest.approx(-3.5 * np.exp(0.01 / 4) - 10.0)


def test_path_penalty_grows_with_steps_and_stops_at_the_goal():
    terms = rewards(3, steps=np.array([[1, 50, 50]]), d_to_go_nm=np.array([[2.0, 2.0, 0.1]]))
    np.testing.assert_allclose(terms.path, [[-0.008 / 5, -0.008 * 50 / 5, 0.0]])


def test_sum_and_inactive_ships():
    radar = np.full((1, 2, N_LINES), 5.0)
    radar[0, 0, 3] = 0.1
    terms = rewards(
        2,
        d_to_go_nm=np.array([[1.5, 1.5]]),
        prev_d_to_go_nm=np.array([[1.52, 1.5]]),
        radar_nm=radar,
        compliance=np.array([[[0, C.VIOLATION], [C.COMPLIANT, 0]]], np.int8),
        active=np.array([[True, False]]),
    )
    want = {
        "ending": 0.0,
        "guided": -0.35 * -0.02 * 1852.0,
        "colregs": -6.0 * 1.5,
        "domain": -3.5 * np.exp(0.01 / 4),
        "path": -0.008 * 10 / 5,
    }
    for name, value in want.items():
        assert getattr(terms, name)[0, 0] == pytest.approx(value)
        assert getattr(terms, name)[0, 1] == 0.0
    assert terms.total[0, 0] == pytest.approx(sum(want.values()))
    assert terms.total[0, 1] == 0.0


def test_weights_are_config():
    cfg = RewardConfig(gamma=1.0, gamma_h=4.0, zeta=-1.0, domain_depth_scale_nm2=1.0, r_goal=1.0, eta=1.0)
    terms = rewards(
        2,
        cfg,
        d_to_go_nm=np.array([[3.0, 0.1]]),
        compliance=np.array([[[0, C.COMPLIANT], [0, 0]]]),
        radar_nm=np.concatenate([np.full((1, 1, N_LINES), 5.0), np.zeros((1, 1, N_LINES))], axis=1),
        domain_radii=np.full((1, 2, N_LINES), 0.5 / np.sqrt(N_LINES)),
    )
    np.testing.assert_allclose(terms.colregs, [[3.0, 4.0 / 0.12]])
    np.testing.assert_allclose(terms.domain, [[0.0, -np.exp(0.25)]])
    np.testing.assert_allclose(terms.ending, [[0.0, 1.0]])
    np.testing.assert_allclose(terms.path, [[-10 / 5, 0.0]])


def test_batched_equals_one_env_at_a_time():
    rng = np.random.default_rng(3)
    B, N = 5, 4
    state = {
        "d_obstacle_nm": rng.uniform(0, 1, (B, N)),
        "land_nm": rng.uniform(0, 1, (B, N)),
        "d_to_go_nm": rng.uniform(0, 3, (B, N)),
        "prev_d_to_go_nm": rng.uniform(0, 3, (B, N)),
        "steps": rng.integers(0, 1000, (B, N)),
        "radar_nm": rng.uniform(0, 5, (B, N, N_LINES)),
        "domain_radii": rng.uniform(0.15, 0.5, (B, N, N_LINES)),
        "compliance": rng.integers(0, 4, (B, N, N)).astype(np.int8),
        "active": rng.random((B, N)) > 0.2,
        "heading_error": rng.uniform(-np.pi, np.pi, (B, N)),
    }
    cfg = RewardConfig(land_clearance_nm=0.5)
    full = compute_rewards(**state, cfg=cfg, d_collision_nm=D_COLLISION, d_goal_nm=D_GOAL)
    for b in range(B):
        one = compute_rewards(
            **{k: v[b : b + 1] for k, v in state.items()}, cfg=cfg, d_collision_nm=D_COLLISION, d_goal_nm=D_GOAL
        )
        np.testing.assert_array_equal(one.total[0], full.total[b])
