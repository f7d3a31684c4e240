"""Held-out evaluation in generated waters (§4.4's setup): an own-ship controller against 2, 4 and 6 TSs in waters no
training run has seen (the TSs scripted, or run by the controllers given their role), every scenario of one TS count
stepped together in one batch."""

from __future__ import annotations

from pathlib import Path

from marine_marl.controllers import absolute_spec
from marine_marl.env.config import EnvConfig
from marine_marl.env.world import Outcome
from marine_marl.evaluation.batch import fleet_figures, run_batch
from marine_marl.evaluation.distributed import ray_tasks
from marine_marl.scenario.generate import Purpose, generate_scenario


def tally(records: list[dict]) -> dict:
    """Counts of the own ship's endings and her success rate over a list of episode records, and every ship's figures
    (``batch.fleet_figures``)."""
    counts = {name: sum(r["outcome"] == name for r in records) for name in Outcome.NAMES[1:]}
    return {
        "episodes": len(records),
        **counts,
        "success_rate": counts["goal"] / max(len(records), 1),
        **fleet_figures(records),
    }


def heldout_scenarios(n_waters: int, n_ts: int, seed0: int = 0, purpose: Purpose = "eval") -> list:
    """The generated scenarios of one TS count: waters seeds seed0.. of ``purpose`` ("eval": never trained on;
    "train": the first training waters, to tell overfitting from a policy that has not learnt)."""
    return [generate_scenario(seed0 + i, n_ts, purpose) for i in range(n_waters)]


def evaluate_heldout(
    agents: dict[str, str],
    n_waters: int = 100,
    ts_counts=(2, 4, 6),
    seed0: int = 0,
    seed: int = 0,
    config: EnvConfig | None = None,
    purpose: Purpose = "eval",
    ray: str | None = None,
) -> dict:
    """Per TS count: how the own ship's episodes ended (goal, collision, grounding, timeout) over ``n_waters``
    generated waters (``heldout_scenarios``), and every ship's figures (``tally``), with the ships run by the
    controllers ``agents`` gives their roles (``Scenario.with_roles``: ``os``, ``ts``, ``all``). ``ray``: a Ray
    cluster's address, to run each TS count's batch as a task there (``distributed.ray_tasks``); the same tallies."""
    if ray is None:
        return {n_ts: _tally_batch((agents, n_waters, n_ts, seed0, seed, config, purpose)) for n_ts in ts_counts}
    agents = {role: absolute_spec(spec, Path.cwd()) for role, spec in agents.items()}  # for the workers' own cwd
    jobs = [(agents, n_waters, n_ts, seed0, seed, config, purpose) for n_ts in ts_counts]
    with ray_tasks(_tally_batch, jobs, ray) as finished:
        tallies = dict(finished)
    return {n_ts: tallies[i] for i, n_ts in enumerate(ts_counts)}


def _tally_batch(job: tuple) -> dict:
    """The tally of one TS count's batch, kept whole: an episode's sea state is drawn by its place in the batch, so
    splitting the batch would change the episodes."""
    agents, n_waters, n_ts, seed0, seed, config, purpose = job
    return tally(run_batch(heldout_scenarios(n_waters, n_ts, seed0, purpose), agents, seed, config))
