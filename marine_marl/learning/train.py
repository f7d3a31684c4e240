"""``train``: run a learner (PPO with a GRU, LSTM or MLP torso, or DDPG) on a VecEnv, with a progress bar, a CSV log,
TensorBoard logs and an atomically written checkpoint that ``resume=True`` continues from."""

from __future__ import annotations

import csv
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

from marine_marl.errors import InputError
from marine_marl.layout import Layout
from marine_marl.learning.checkpoint import (
    load_checkpoint,
    load_weights,
    make_config,
    save_checkpoint,
    saved_config,
)
from marine_marl.learning.ddpg import DDPG
from marine_marl.learning.ppo import PPO
from marine_marl.learning.vec_env import VecEnv

# learner settings a resumed run may change (the next stage of a recipe; threads: speed alone); the rest are fixed
RESUME_SETTINGS = ("learning_rate", "lr_anneal_steps", "bound_coef", "imitation_coef", "gamma", "threads")


def train(
    algo: str,
    make_env: Callable[[], VecEnv],
    steps: int,
    seed: int = 0,
    out_dir="runs/train",
    config: dict | None = None,
    resume: bool = False,
    progress: bool = True,
    save_every: int = 10,
    save_every_s: float = 300.0,
) -> dict:
    """Train until ``steps`` env steps (all environments together, counted across resumes) have been taken.

    Writes ``out_dir/progress.csv`` (a row per iteration), ``out_dir/tb`` (TensorBoard) and ``out_dir/checkpoint.pt``
    (every ``save_every`` iterations, after an iteration ending ``save_every_s`` seconds or more after the last save,
    and at the end). SIGTERM or SIGINT (caught in the main thread only) stops the run after the iteration under way:
    it is saved, then ``train`` returns; a second signal acts as it would have without ``train``. ``resume=True``
    loads that checkpoint and continues its iteration count, weights, optimizer, reward scaler and random streams;
    the environments start fresh episodes (seeded by ``seed`` + iteration). Returns the checkpoint path, iteration,
    env steps, the last row and ``stopped_by``, the signal's name (None when the run went to ``steps``).
    """
    from torch.utils.tensorboard import SummaryWriter
    from tqdm import tqdm

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ckpt_path, csv_path = out / "checkpoint.pt", out / "progress.csv"
    cfg = make_config(algo, config)
    if progress:  # building hundreds of training waters takes a while before the first iteration
        print(f"{algo}: setting up the training environments", file=sys.stderr)
    env = make_env()
    layout = Layout.of(env)
    saved = None
    if resume:
        saved = load_checkpoint(ckpt_path, expect=layout)
        if saved["algo"] != algo:
            raise InputError(
                f"checkpoint was trained with {saved['algo']}, not {algo}", file=str(ckpt_path), key="algo"
            )
        cfg_saved = saved_config(saved, ckpt_path)
        differ = [k for k in (config or {}) if getattr(cfg, k) != getattr(cfg_saved, k) and k not in RESUME_SETTINGS]
        if differ:
            raise InputError(
                f"resuming keeps the checkpoint's config; these settings differ: {', '.join(differ)}",
                file=str(ckpt_path),
                key="config",
            )
        cfg = cfg_saved.model_copy(update={k: getattr(cfg, k) for k in RESUME_SETTINGS if k in (config or {})})
    learner = (DDPG if algo == "ddpg" else PPO)(env, cfg, seed)
    if saved is not None:
        load_weights(learner.net, saved["weights"], ckpt_path)
        learner.load_train_state(saved["train_state"])
    learner.start(seed + learner.iteration)

    def save():
        save_checkpoint(ckpt_path, algo, cfg.model_dump(), layout, learner.net.state_dict(), learner.train_state())

    if resume:
        _drop_rows_after(csv_path, learner.iteration)  # logged after the checkpoint was written (a crash between saves)
    else:
        csv_path.unlink(missing_ok=True)
    tb = SummaryWriter(str(out / "tb"), purge_step=learner.env_steps + 1 if resume else None)
    per_iteration = cfg.n_steps * env.n_envs
    final = learner.env_steps + max(0, -(-(steps - learner.env_steps) // per_iteration)) * per_iteration
    if final != max(steps, learner.env_steps):
        print(
            f"{algo}: whole iterations of {per_iteration:,} env steps: {steps:,} steps run to {final:,}",
            file=sys.stderr,
        )
    bar = tqdm(
        total=final,
        initial=learner.env_steps,
        disable=not progress,
        unit="step",
        dynamic_ncols=True,
        desc=algo,
    )
    row, saved_at, saved_time = None, learner.iteration, time.monotonic()
    try:
        with _stop_on_signals() as stopped_by:
            while learner.env_steps < steps and not stopped_by:
                t0, before = time.perf_counter(), learner.env_steps
                stats = learner.iterate()
                rate = (learner.env_steps - before) / (time.perf_counter() - t0)
                row = {"iteration": learner.iteration, "env_steps": learner.env_steps, **stats, "steps_per_s": rate}
                _append_row(csv_path, row)
                for k, v in row.items():
                    if k not in ("iteration", "env_steps") and not math.isnan(v):
                        tb.add_scalar(f"train/{k}", v, learner.env_steps)
                bar.update(learner.env_steps - bar.n)
                bar.set_postfix(
                    it=learner.iteration,
                    reward=f"{stats['episode_reward_mean']:.3g}",
                    success=f"{stats['success_rate']:.2f}",
                    refresh=False,
                )
                if learner.iteration % save_every == 0 or time.monotonic() - saved_time >= save_every_s:
                    save()
                    saved_at, saved_time = learner.iteration, time.monotonic()
            if saved_at != learner.iteration or not ckpt_path.is_file():
                save()
    finally:
        tb.close()
        bar.close()
    stopped = stopped_by[0] if stopped_by else None
    if stopped is not None and learner.env_steps < steps:
        print(
            f"{stopped}: stopped after iteration {learner.iteration} ({learner.env_steps:,} env steps), saved in "
            f"{ckpt_path}; --resume continues",
            file=sys.stderr,
        )
    return {
        "checkpoint": str(ckpt_path),
        "iteration": learner.iteration,
        "env_steps": learner.env_steps,
        "last": row,
        "stopped_by": stopped,
    }


@contextmanager
def _stop_on_signals():
    """A list that receives the name of the first SIGTERM or SIGINT caught meanwhile, so that the loop stops at an
    iteration's end, where the learner's state is whole. The first signal puts the previous handlers back (a second
    one then stops at once, as usual); they are back on leaving, too. Outside the main thread Python cannot catch
    signals, and nothing is caught."""
    caught: list[str] = []
    if threading.current_thread() is not threading.main_thread():
        yield caught
        return
    sigs = (signal.SIGTERM, signal.SIGINT)

    def restore():
        for s, h in previous.items():
            signal.signal(s, signal.SIG_DFL if h is None else h)  # None: a handler not set from Python

    def handler(signum, frame):
        caught.append(signal.Signals(signum).name)
        restore()
        # os.write, not print: a handler may run in the middle of another write to stderr
        os.write(2, f"\n{caught[0]}: saving after this iteration (again to stop at once)\n".encode())

    previous = {s: signal.getsignal(s) for s in sigs}  # known before a signal can come
    for s in sigs:
        signal.signal(s, handler)
    try:
        yield caught
    finally:
        restore()


def _append_row(path: Path, row: dict) -> None:
    names = None
    if path.is_file():
        with open(path, newline="") as f:
            names = next(csv.reader(f), None)
    if names is not None and not set(row) <= set(names):  # a resumed run logs a new column: widen the header
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        names = names + [k for k in row if k not in names]
        with open(path, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=names)
            writer.writeheader()
            writer.writerows(rows)
    with open(path, "a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=names or list(row))
        if names is None:
            writer.writeheader()
        writer.writerow(row)


def _drop_rows_after(path: Path, iteration: int) -> None:
    if not path.is_file():
        return
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        names, rows = reader.fieldnames, [r for r in reader if int(r["iteration"]) <= iteration]
    if names is None:
        return
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=names)
        writer.writeheader()
        writer.writerows(rows)
