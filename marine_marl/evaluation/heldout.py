"""Held-out evaluation in generated waters (§4.4's setup): an own-ship controller against 2, 4 and 6 TSs in waters no
training run has seen, every scenario of one TS count stepped together in one batch."""

from __future__ import annotations

from marine_marl.env.config import EnvConfig
from marine_marl.env.world import Outcome
from marine_marl.evaluation.batch import run_batch
from marine_marl.scenario.generate import Purpose, generate_scenario


def tally(records: list[dict]) -> dict:
    """Counts of each ending, and the success rate, of a list of episode records."""
    counts = {name: sum(r["outcome"] == name for r in records) for name in Outcome.NAMES[1:]}
    return {"episodes": len(records), **counts, "success_rate": counts["goal"] / max(len(records), 1)}


def heldout_scenarios(n_waters: int, n_ts: int, seed0: int = 0, purpose: Purpose = "eval") -> list:
    """The generated scenarios of one TS count: waters seeds seed0.. of ``purpose`` ("eval": never trained on;
    "train": the first training waters, to tell overfitting from a policy that has not learnt)."""
    return [generate_scenario(seed0 + i, n_ts, purpose) for i in range(n_waters)]


def evaluate_heldout(
    controller: str,
    n_waters: int = 100,
    ts_counts=(2, 4, 6),
    seed0: int = 0,
    seed: int = 0,
    config: EnvConfig | None = None,
    purpose: Purpose = "eval",
) -> dict:
    """Per TS count: how the own ship's episodes ended (goal, collision, grounding, timeout) over ``n_waters``
    generated waters (``heldout_scenarios``), with the own ship run by ``controller``."""
    return {
        n_ts: tally(run_batch(heldout_scenarios(n_waters, n_ts, seed0, purpose), controller, seed, config))
        for n_ts in ts_counts
    }
