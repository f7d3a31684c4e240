"""Micro-benchmark of one step of sensing and rewards (radar, domain, encounters, Eq. 18-23) in a synthetic channel.

For ``marine-marl bench``: figures are per call and per agent-step (one ship's sensing and reward in one step).
"""

from __future__ import annotations

import time

import numpy as np

from marine_marl.geo.segment_index import SegmentGrid
from marine_marl.rewards.terms import RewardConfig, compute_rewards, obstacle_distance
from marine_marl.sensing.action_area import ActionAreaConfig
from marine_marl.sensing.encounter import EncounterConfig, EncounterReport, EncounterState, assess_encounters
from marine_marl.sensing.radar import RadarConfig, cast_radar
from marine_marl.sensing.ship_domain import DomainConfig, domain_radii


def synthetic_channel(n_segments: int, length_nm: float = 40.0, width_nm: float = 1.0, seed: int = 0):
    """A meandering channel of about ``n_segments`` segments (two wiggly banks and the chart's box), and a function
    ``centre(x) -> (y, half_width)`` of its water. Returns (segments (S, 4) nm, centre)."""
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2.0 * np.pi, 3)

    def centre(x):
        y = 1.2 * np.sin(2.0 * np.pi * x / 7.0 + phase[0]) + 0.4 * np.sin(2.0 * np.pi * x / 2.3 + phase[1])
        return y, 0.5 * width_nm * (1.0 + 0.3 * np.sin(2.0 * np.pi * x / 3.1 + phase[2]))

    n_bank = max(2, (n_segments - 4) // 2 + 1)
    x = np.linspace(0.0, length_nm, n_bank)
    y, half = centre(x)
    jitter = 0.02 * width_nm * rng.standard_normal((2, n_bank))  # small-scale coastline roughness
    banks = [np.column_stack([x, y + s * half + jitter[k]]) for k, s in enumerate((1.0, -1.0))]
    lo, hi = min(b[:, 1].min() for b in banks) - 0.5, max(b[:, 1].max() for b in banks) + 0.5
    corners = np.array([[0.0, lo], [length_nm, lo], [length_nm, hi], [0.0, hi], [0.0, lo]])
    polylines = [*banks, corners]
    segments = np.vstack([np.hstack([p[:-1], p[1:]]) for p in polylines])
    return segments, centre


def _random_ships(rng, centre, n_envs, n_ships, length_nm):
    x = rng.uniform(0.5, length_nm - 0.5, (n_envs, n_ships))
    y, half = centre(x)
    pos = np.stack([x, y + rng.uniform(-0.6, 0.6, x.shape) * half], axis=-1)
    heading = rng.uniform(0.0, 2.0 * np.pi, x.shape)
    speed = rng.uniform(3.0, 20.0, x.shape)
    vel = np.stack([np.sin(heading), np.cos(heading)], axis=-1) * speed[..., None]
    return pos, heading, vel, speed


def bench_sensing(
    n_envs: int = 256,
    n_ships: int = 5,
    n_segments: int = 4000,
    length_nm: float = 40.0,
    cell_nm: float = 0.2,
    parallel: bool = False,
    n_states: int = 16,
    repeats: int = 20,
    seed: int = 0,
) -> dict:
    """Time radar, domain, encounters and rewards over ``n_states`` random fleets in a synthetic channel, each
    ``repeats`` times. Returns microseconds per call of each part, per agent-step, and agent-steps per second.

    The default channel, 4000 segments along 40 nm, has a bank vertex every 0.02 nm: ten times denser than the
    GSHHG Nanjing-Zhenjiang chart (1138 segments, median 0.3 nm), so the figures are on the safe side."""
    segments, centre = synthetic_channel(n_segments, length_nm, seed=seed)
    grid = SegmentGrid.build(segments, cell_nm)
    radar, domain, enc_cfg, area, rewards = (
        RadarConfig(),
        DomainConfig(),
        EncounterConfig(),
        ActionAreaConfig(),
        RewardConfig(),
    )
    bearings = radar.bearings()
    rng = np.random.default_rng(seed)
    fleets = [_random_ships(rng, centre, n_envs, n_ships, length_nm) for _ in range(n_states)]
    chart_id = np.zeros(n_envs, dtype=np.int64)
    active = np.ones((n_envs, n_ships), dtype=bool)
    steps = np.full((n_envs, n_ships), 100)
    state, report = EncounterState.zeros(n_envs, n_ships), EncounterReport.empty(n_envs, n_ships)
    radar_out = (
        np.empty((n_envs, n_ships, radar.n_lines)),
        np.empty((n_envs, n_ships, radar.n_lines), np.int8),
        np.empty((n_envs, n_ships, radar.n_lines), np.int32),
    )
    land = np.empty((n_envs, n_ships))
    d_goal = np.full((n_envs, n_ships), 2.0)
    heading_error = np.full((n_envs, n_ships), 0.3)

    def step(fleet, clock):
        pos, heading, vel, speed = fleet
        t0 = time.perf_counter()
        lengths, _, _ = cast_radar(grid, chart_id, pos, heading, active, radar, out=radar_out, parallel=parallel)
        t1 = time.perf_counter()
        radii = domain_radii(speed, 7.0, bearings, domain)
        t2 = time.perf_counter()
        assess_encounters(pos, vel, heading, active, radii, state, enc_cfg, area, out=report)
        t3 = time.perf_counter()
        grid.nearest_distance(chart_id, pos, active, rewards.d_collision_nm, out=land)
        compute_rewards(
            obstacle_distance(land, report.range_nm, active),
            land,
            d_goal,
            d_goal + 0.01,
            steps,
            lengths,
            radii,
            report.compliance,
            active,
            heading_error,
            rewards,
        )
        t4 = time.perf_counter()
        clock += np.array([t1 - t0, t2 - t1, t3 - t2, t4 - t3])

    step(fleets[0], np.zeros(4))  # compile or load the cached kernels
    clock = np.zeros(4)
    for _ in range(repeats):
        for fleet in fleets:
            step(fleet, clock)
    per_call = clock / (repeats * n_states) * 1e6
    agent_steps = n_envs * n_ships
    total = per_call.sum()
    return {
        "n_envs": n_envs,
        "n_ships": n_ships,
        "n_segments": len(segments),
        "cell_nm": cell_nm,
        "parallel": parallel,
        "radar_us": per_call[0],
        "domain_us": per_call[1],
        "encounter_us": per_call[2],
        "rewards_us": per_call[3],
        "total_us": total,
        "per_agent_step_us": total / agent_steps,
        "agent_steps_per_s": agent_steps / total * 1e6,
    }
