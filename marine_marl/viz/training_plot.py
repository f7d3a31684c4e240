"""Fig. 8: average episode reward during training, one curve per algorithm, mean and spread over seeds.

The x axis is environment steps, not iterations: a PPO iteration here is 32,768 steps and a DDPG one 1,024, so only
steps put the algorithms' equal budgets on one axis; the summary gives both where each curve settles."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from marine_marl.errors import InputError
from marine_marl.learning.checkpoint import load_checkpoint
from marine_marl.learning.convergence import WINDOW, settle_point, trailing_mean


def read_run(run_dir: Path) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    """(algorithm, iterations, env steps, mean episode reward) of a training run folder; InputError naming the file
    when the checkpoint or the progress log is missing or unreadable."""
    algo = load_checkpoint(run_dir / "checkpoint.pt")["algo"]  # tensors and plain data only: never unpickles code
    progress = run_dir / "progress.csv"
    try:
        with open(progress, newline="") as f:
            rows = list(csv.DictReader(f))
        it = np.array([int(r["iteration"]) for r in rows])
        steps = np.array([int(r["env_steps"]) for r in rows])
        reward = np.array([float(r["episode_reward_mean"]) for r in rows])
    except OSError as e:
        raise InputError(f"cannot read the progress log: {e.strerror}", file=str(progress)) from None
    except (KeyError, TypeError, ValueError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(f"not a training progress log ({type(e).__name__}: {e})", file=str(progress)) from None
    return algo, it, steps, reward


def plot_training(run_dirs: list[Path], out_path) -> dict:
    """Fig. 8 of the runs in ``run_dirs``, grouped by algorithm: each run's curve smoothed and where the mean curve
    settles, by the one criterion of ``learning.convergence`` (the Table 7 experiment's), so that both report the
    same point; writes ``out_path`` and its summary beside it as JSON."""
    groups: dict[str, list] = {}
    for d in run_dirs:
        algo, it, steps, reward = read_run(d)
        groups.setdefault(algo, []).append((it, steps, reward))
    fig, ax = plt.subplots(figsize=(9, 5))
    summary = {}
    for algo, runs in sorted(groups.items()):
        n = min(len(it) for it, _, _ in runs)
        it, steps = runs[0][0][:n], runs[0][1][:n]
        span = float(steps[-1]) if n else 0.0
        r = np.array([trailing_mean(steps, rw[:n], WINDOW * span) for _, _, rw in runs])
        mean, lo, hi = r.mean(axis=0), r.min(axis=0), r.max(axis=0)
        ax.plot(steps, mean, label=f"{algo} ({len(runs)} seed{'s' if len(runs) > 1 else ''})")
        ax.fill_between(steps, lo, hi, alpha=0.2)
        point = settle_point(steps, mean)
        summary[algo] = {
            "runs": len(runs),
            "iterations": int(it[-1]) if n else 0,
            "env_steps": int(steps[-1]) if n else 0,
            "converged_at": int(it[point["index"]]) if point["settled"] else None,
            "converged_at_env_steps": point["env_steps"],
            "not_converged_because": point["reason"],
        }
    ax.set_xlabel("environment steps")
    ax.set_ylabel(f"average episode reward (trailing mean over {WINDOW:.0%} of the steps)")
    ax.set_title("Training curves (cf. Fig. 8)")
    ax.legend()
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    Path(out_path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_path, dpi=110)
    plt.close(fig)
    Path(out_path).with_suffix(".json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary
