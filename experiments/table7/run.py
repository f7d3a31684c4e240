"""Table 7 and Fig. 8 at equal budgets (issue #22): PPO-MLP, PPO-LSTM, PPO-GRU and DDPG each trained with one recipe
(experiments/table7/recipe.yaml) for the same number of environment steps, three seeds each, every checkpoint and DWA,
APF and VO (once each) on the benchmark scenarios; then table7.md, fig8.png and convergence.md/json from the results.

    python experiments/table7/run.py [--out runs/table7] [--budget-steps N] [--seeds 0 1 2] [--algos ...]
                                     [--until SECONDS] [--waters 50] [--workers 2]

Resumable: each stage (one training run, one benchmark) is recorded in OUT/stages.json as it starts and as it
finishes, and a finished one is skipped by the next call; a training run stopped part-way (--until, SIGTERM, Ctrl-C)
saves its checkpoint and goes on with `marine-marl train --resume`, a benchmark keeps its finished jobs. Exit status:
0 when every stage is done and the outputs are written, 75 when stopped by --until (run the same command again),
130/143 on SIGINT/SIGTERM, 1 on a bad input (the message names the file).
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml
from pydantic import ValidationError
from tqdm import tqdm

from marine_marl import files
from marine_marl.env.training import TrainingWatersConfig
from marine_marl.errors import InputError, read_yaml_mapping
from marine_marl.evaluation.benchmark import LABELS, PAPER_TABLE7, run_benchmark, summarise, write_results
from marine_marl.learning.checkpoint import ALGOS, located, make_config
from marine_marl.learning.convergence import HOLD, PLATEAU, TOLERANCE, WINDOW, settle_point, trailing_mean
from marine_marl.viz.training_plot import read_run

REPO = Path(__file__).resolve().parents[2]

# ---- settings: the command line (the recipe file holds the training settings, each described there) ----
parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
parser.add_argument(
    "--out", type=Path, default=Path("runs/table7"), metavar="DIR", help="results folder (default: runs/table7)"
)
parser.add_argument(
    "--recipe",
    type=Path,
    default=REPO / "experiments/table7/recipe.yaml",
    metavar="FILE",
    help="the training recipe (YAML)",
)
parser.add_argument(
    "--budget-steps", type=int, metavar="N", help="environment steps per run (default: the recipe's budget_steps)"
)
parser.add_argument(
    "--seeds", type=int, nargs="+", default=[0, 1, 2], metavar="S", help="training seeds (default: 0 1 2)"
)
parser.add_argument("--algos", nargs="+", choices=ALGOS, default=list(ALGOS), help="learners (default: all four)")
parser.add_argument(
    "--classical",
    nargs="*",
    choices=("dwa", "apf", "vo"),
    default=["dwa", "apf", "vo"],
    help="classical controllers, benchmarked once each (default: dwa apf vo)",
)
parser.add_argument(
    "--waters",
    type=int,
    default=50,
    metavar="N",
    help="benchmark waters, each with its 2, 4 and 6-TS scenario (default: all 50)",
)
parser.add_argument("--workers", type=int, default=2, metavar="N", help="benchmark worker processes (default: 2)")
parser.add_argument(
    "--threads",
    type=int,
    metavar="N",
    help="torch threads of each training run from this call on (speed alone, so no part of the recipe; default: "
    "the learner's, 2); 1 with NUMBA_NUM_THREADS=1 and --workers 1 leaves a core to other work",
)
parser.add_argument(
    "--until",
    type=float,
    metavar="SECONDS",
    help="stop this call after SECONDS of wall time, resumably (default: run to the end)",
)

# the benchmark's name of each learner (its row label in marine_marl.evaluation.benchmark)
BENCH_NAME = {"ppo-mlp": "ppo", "ppo-lstm": "ppo-lstm", "ppo-gru": "ppo-gru", "ddpg": "ddpg"}
COLUMNS = ["ddpg", "ppo-mlp", "ppo-lstm", "ppo-gru", "dwa", "apf", "vo"]  # Table 7's order, VO added
PAPER_CONVERGENCE = {  # §4.2, Fig. 8: iterations (of a size the paper does not give)
    "ppo-gru": "≈ 600",
    "ppo-lstm": "≈ 1,100",
    "ppo-mlp": "≈ 1,400",
    "ddpg": "suboptimal convergence within 2,000",
}
EX_TEMPFAIL = 75  # sysexits.h: a temporary failure, to be retried
# Learners whose checkpoint does not hold all their state (DDPG's replay buffer, which a resumed run refills): under
# --until, their training starts only if the sitting has the time to finish it.
ONE_SITTING = ("ddpg",)


class Stage(NamedTuple):
    """One step of the experiment, recorded in OUT/stages.json when it finishes."""

    name: str
    key: Callable[[], dict]  # what its record must hold to count as done, evaluated when the stage is reached
    output: Path  # the file it must have left to count as done
    work: Path  # its folder
    run: Callable[[], None]


class Stop(BaseException):
    """This call is to stop now, resumably (--until, SIGTERM); a BaseException, as KeyboardInterrupt, so that the
    benchmark's pool takes its workers down on it."""

    def __init__(self, reason: str, status: int):
        super().__init__(reason)
        self.reason, self.status = reason, status


def stop_on(reason: str, status: int):
    """A signal handler that raises Stop."""

    def handler(signum, frame):
        raise Stop(reason, status)

    return handler


def shown(path: Path) -> Path:
    """``path`` as the repository's own (relative), where it lies inside it."""
    return path.resolve().relative_to(REPO) if path.resolve().is_relative_to(REPO) else path


def label(name: str) -> str:
    return LABELS.get(BENCH_NAME.get(name, name), name)


def write_atomic(path: Path, text: str) -> None:
    """``marine_marl.files.write_atomic`` with the stopping signals held off meanwhile, so that no stage's record is
    lost to them."""
    held = {signal.SIGALRM, signal.SIGTERM, signal.SIGINT}
    signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        files.write_atomic(path, text)
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, held)


def read_recipe(path: Path) -> tuple[int, dict, dict]:
    """(budget_steps, the waters section, the learner overrides of each algorithm), checked; an InputError names the
    recipe file and the key."""
    doc = read_yaml_mapping(path, "recipe")
    unknown = set(doc) - {"budget_steps", "waters", "learner"}
    if unknown:
        raise InputError(f"unknown section(s) {sorted(unknown)}; a recipe has budget_steps, waters, learner", str(path))
    budget = doc.get("budget_steps")
    if not isinstance(budget, int) or isinstance(budget, bool) or budget < 1:
        raise InputError(f"a positive whole number of environment steps, got {budget!r}", str(path), "budget_steps")
    waters = doc.get("waters") or {}
    try:
        TrainingWatersConfig.model_validate(waters)
    except ValidationError as e:
        raise located(e, TrainingWatersConfig, path, "waters") from None
    learners = doc.get("learner") or {}
    if not isinstance(learners, dict) or set(learners) - set(ALGOS):
        raise InputError(f"a mapping of algorithm ({', '.join(ALGOS)}) to its settings", str(path), "learner")
    for algo, settings in learners.items():
        try:
            make_config(algo, settings)
        except InputError as e:
            raise InputError(e.problem, str(path), f"learner.{algo}" + (f".{e.key}" if e.key else "")) from None
    return budget, waters, learners


def benchmark_scenarios(n_waters: int) -> list[Path]:
    """The scenarios of the first ``n_waters`` benchmark waters (each water's 2, 4 and 6-TS scenario)."""
    paths = sorted((REPO / "scenarios/benchmark").glob("*.yaml"))
    waters = list(dict.fromkeys(p.stem.rsplit("_ts", 1)[0] for p in paths))
    if not 1 <= n_waters <= len(waters):
        raise InputError(f"--waters {n_waters}: there are {len(waters)} benchmark waters", "scenarios/benchmark")
    keep = set(waters[:n_waters])
    return [p for p in paths if p.stem.rsplit("_ts", 1)[0] in keep]


def marine_marl_command() -> str:
    """The ``marine-marl`` entry point of this interpreter's environment (or the one on PATH)."""
    found = shutil.which("marine-marl", path=str(Path(sys.executable).parent)) or shutil.which("marine-marl")
    if found is None:
        raise InputError("no marine-marl command beside this Python or on PATH; install the project (pip install -e .)")
    return found


def run_child(cmd: list[str], log_path: Path, deadline: float | None) -> int:
    """Run ``cmd`` (a training run), its output appended to ``log_path``. On the deadline, SIGTERM or Ctrl-C the
    child gets one SIGTERM, saves its checkpoint after the iteration under way and exits; then Stop (or the
    KeyboardInterrupt) is raised here. Its own session, so that a Ctrl-C reaches it only through here: a second
    signal would stop it without saving."""
    with open(log_path, "a") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            return proc.wait(timeout=None if deadline is None else max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            stop = Stop("--until", EX_TEMPFAIL)
        except BaseException as e:  # Stop on SIGTERM, KeyboardInterrupt on Ctrl-C
            stop = e
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait()
        except BaseException:  # a second interrupt: at once, unsaved
            proc.kill()
            proc.wait()
            raise
        raise stop


def last_env_steps(run_dir: Path) -> int:
    with open(run_dir / "progress.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return int(rows[-1]["env_steps"]) if rows else 0


def one_sitting_wall(log: dict, algo: str) -> float:
    """The time to set aside for training ``algo`` in one sitting: 1.2 times the longest finished run of it in
    ``log``, 0 before any (the first one shows it)."""
    walls = [r["wall_s"] for n, r in log.items() if n.startswith(f"train {algo} ") and r.get("done")]
    return 1.2 * max(walls, default=0.0)


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


# ---- the outputs, from what the stages left on disk ----


def table7(out: Path, args, budget: int, n_waters: int) -> dict:
    """Per learner and TS count: each seed's successes, their mean, min and max; each classical controller's."""

    def read(name):
        return json.loads((out / "bench" / name / "table7.json").read_text())

    learned = {}
    for algo in args.algos:
        per_seed = {s: read(f"{algo}_s{s}")[BENCH_NAME[algo]] for s in args.seeds}
        counts = sorted(per_seed[args.seeds[0]], key=int)
        learned[algo] = {
            "per_seed": {s: {n: t[n] for n in counts} for s, t in per_seed.items()},
            **{
                stat: {n: float(f([per_seed[s][n]["successes"] for s in args.seeds])) for n in counts}
                for stat, f in (("mean", np.mean), ("min", np.min), ("max", np.max))
            },
        }
    classical = read("+".join(args.classical)) if args.classical else {}
    return {
        "budget_steps": budget,
        "seeds": args.seeds,
        "waters": n_waters,
        "learned": learned,
        "classical": classical,
        "paper": {
            a: dict(zip(("2", "4", "6"), PAPER_TABLE7[BENCH_NAME.get(a, a)]))
            for a in COLUMNS
            if BENCH_NAME.get(a, a) in PAPER_TABLE7
        },
    }


def table7_markdown(t: dict, args) -> str:
    cols = [a for a in COLUMNS if a in t["learned"] or a in t["classical"]]
    counts = sorted(
        {n for a in t["learned"].values() for n in a["mean"]} | {n for c in t["classical"].values() for n in c}, key=int
    )

    def cell(a, n):
        if a in t["learned"]:
            m, lo, hi = (t["learned"][a][k].get(n) for k in ("mean", "min", "max"))
            return "—" if m is None else f"{m:.1f} ({lo:.0f}–{hi:.0f})"
        s = t["classical"][a].get(n)
        return "—" if s is None else f"{s['successes']}"

    head = "| TS number | " + " | ".join(label(a) for a in cols) + " |\n|---|" + "---|" * len(cols) + "\n"
    lines = [
        "# Table 7 at equal budgets",
        "",
        f"Each learner trained with `{shown(args.recipe)}` for {t['budget_steps']:,} environment steps, seeds "
        f"{', '.join(map(str, t['seeds']))}; every checkpoint and each classical controller (once) on "
        f"{3 * t['waters']} benchmark scenarios ({t['waters']} waters, each with 2, 4 and 6 TSs). Successes of "
        f"{t['waters']} per TS count; learners: mean over seeds (min–max).",
        "",
        head + "\n".join(f"| {n} | " + " | ".join(cell(a, n) for a in cols) + " |" for n in counts),
        "",
        "The paper's Table 7 (successes of 50; no VO):",
        "",
        head
        + "\n".join(
            f"| {n} | " + " | ".join(str(t["paper"][a][n]) if a in t["paper"] else "—" for a in cols) + " |"
            for n in ("2", "4", "6")
        ),
        "",
        "Each seed (successes at each TS count; collisions, groundings and timeouts over all of them):",
        "",
        "| algorithm | seed | " + " | ".join(f"{n} TSs" for n in counts) + " | collisions | groundings | timeouts |",
        "|---|---|" + "---|" * (len(counts) + 3),
    ]
    for a in cols:
        rows = t["learned"][a]["per_seed"].items() if a in t["learned"] else [("—", t["classical"][a])]
        for seed, per in rows:
            ends = {
                e: sum(round(s[f"{e}_rate"] * s["episodes"]) for s in per.values())
                for e in ("collision", "grounding", "timeout")
            }
            lines.append(
                f"| {label(a)} | {seed} | "
                + " | ".join(str(per[n]["successes"]) if n in per else "—" for n in counts)
                + f" | {ends['collision']} | {ends['grounding']} | {ends['timeout']} |"
            )
    return "\n".join(lines) + "\n"


def fig8_and_convergence(out: Path, args, budget: int, log: dict) -> dict:
    """fig8.png (mean and min-max over seeds of the smoothed mean episode reward, against environment steps and
    against iterations) and the convergence criterion applied to each learner's mean curve and to each seed's."""
    import matplotlib.pyplot as plt

    fig, (by_steps, by_it) = plt.subplots(1, 2, figsize=(13, 4.8))
    result = {}
    for algo in args.algos:
        runs = [read_run(out / "train" / f"{algo}_s{s}")[1:] for s in args.seeds]  # (iterations, steps, reward)
        n = min(len(it) for it, _, _ in runs)  # the seeds share one grid: whole iterations of one size
        it, steps = runs[0][0][:n], runs[0][1][:n]
        curves = np.array([trailing_mean(steps, r[:n], WINDOW * steps[-1]) for _, _, r in runs])
        mean = curves.mean(axis=0)
        settled = settle_point(steps, mean)
        seeds = {s: settle_point(steps, c) for s, c in zip(args.seeds, curves)}
        result[algo] = {
            "steps_per_iteration": int(steps[0]),
            "iterations": int(it[-1]),
            "env_steps": int(steps[-1]),
            "mean": {**settled, "iteration": None if not settled["settled"] else int(it[settled["index"]])},
            "per_seed": {
                s: {**r, "iteration": None if not r["settled"] else int(it[r["index"]])} for s, r in seeds.items()
            },
            "final_reward_mean": float(mean[-1]),
            "wall_s_per_run": float(np.mean([log[f"train {algo} s{s}"]["wall_s"] for s in args.seeds])),
            "paper": PAPER_CONVERGENCE[algo],
        }
        for ax, x in ((by_steps, steps), (by_it, it)):
            name = f"{label(algo)} ({len(runs)} seed{'s' * (len(runs) > 1)}, {int(steps[0]):,} steps per iteration)"
            (line,) = ax.plot(x, mean, marker="." if n < 20 else None, label=name)  # a short run's points seen
            ax.fill_between(x, curves.min(axis=0), curves.max(axis=0), color=line.get_color(), alpha=0.2)
            if settled["settled"]:
                ax.axvline(x[settled["index"]], color=line.get_color(), ls=":", lw=1)
    by_steps.set_xlabel("environment steps")
    by_it.set_xlabel("iterations")
    by_it.set_xscale("log")
    for ax in (by_steps, by_it):
        ax.set_ylabel("average episode reward")
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(
        f"Fig. 8 at equal budgets: {budget:,} steps per run; trailing mean over {WINDOW:.0%} of the steps, mean and "
        "min-max over seeds; dotted: where it settled",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(out / "fig8.png", dpi=110)
    plt.close(fig)
    return result


def convergence_markdown(conv: dict, args, budget: int) -> str:
    def where(r):
        return (
            f"iteration {r['iteration']:,} ({r['env_steps']:,} steps)"
            if r["settled"]
            else f"not settled: {r['reason']}"
        )

    lines = [
        "# Convergence at equal budgets (Fig. 8)",
        "",
        f"Criterion (`marine_marl.learning.convergence`, the same for every learner, in environment steps since a PPO "
        f"iteration is 32 times a DDPG one): the mean episode reward per iteration, smoothed by a trailing mean over "
        f"{WINDOW:.0%} of the run's {budget:,} steps; its final plateau is the smoothed curve's mean over the last "
        f"{PLATEAU:.0%} of the steps; the curve has settled at the first iteration from which it stays within "
        f"{TOLERANCE:.0%} of its range of that plateau to the end, provided it has stayed there for at least the last "
        f"{HOLD:.0%} of the run; otherwise it has not settled within the budget. Applied to the mean over the seeds "
        "(the curve of fig8.png) and to each seed's.",
        "",
        "| algorithm | steps per iteration | iterations in the budget | settled, mean of the seeds | each seed | "
        "final smoothed reward | wall time per run | paper (iterations) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for algo, c in conv.items():
        each = "; ".join(
            f"{s}: {r['iteration']:,}" if r["settled"] else f"{s}: not settled" for s, r in c["per_seed"].items()
        )
        lines.append(
            f"| {label(algo)} | {c['steps_per_iteration']:,} | {c['iterations']:,} | {where(c['mean'])} | {each} | "
            f"{c['final_reward_mean']:,.0f} | {c['wall_s_per_run'] / 60:,.1f} min | {c['paper']} |"
        )
    lines += [
        "",
        "The paper gives neither its batch nor its rollout size, so its iteration counts do not map to these.",
    ]
    return "\n".join(lines) + "\n"


# ---- the experiment ----


def main(args) -> int:
    budget, waters, learners = read_recipe(args.recipe)
    if args.budget_steps is not None:
        if args.budget_steps < 1:
            raise InputError(f"a positive number of environment steps, got {args.budget_steps}", key="--budget-steps")
        budget = args.budget_steps
    out = args.out
    for d in ("configs", "train", "bench"):
        (out / d).mkdir(parents=True, exist_ok=True)
    # one experiment per folder: the budget may be raised later (the runs go on), nothing else may change
    settings = {"recipe_waters": waters, "recipe_learner": learners, "waters": args.waters}
    exp = out / "experiment.json"
    if exp.is_file() and json.loads(exp.read_text()) != settings:
        raise InputError("this folder holds an experiment with another recipe or --waters; use another --out", str(exp))
    write_atomic(exp, json.dumps(settings, indent=2) + "\n")
    for algo in args.algos:  # what `marine-marl train --config` reads: the shared waters, the algorithm's learner
        learner = {**(learners.get(algo) or {}), **({} if args.threads is None else {"threads": args.threads})}
        cfg = {"waters": waters, "learner": learner}
        write_atomic(out / "configs" / f"{algo}.yaml", yaml.safe_dump(cfg, sort_keys=False))
    scenarios = benchmark_scenarios(args.waters)
    env = TrainingWatersConfig.model_validate(waters).env  # the benchmark's environment is the training one
    marine_marl = marine_marl_command()
    deadline = None if args.until is None else time.monotonic() + args.until

    log_path = out / "stages.json"
    log = json.loads(log_path.read_text()) if log_path.is_file() else {}

    def train(algo, seed, run):
        cmd = [marine_marl, "train", "--algo", algo, "--steps", str(budget), "--seed", str(seed), "--out", str(run)]
        cmd += ["--config", str(out / "configs" / f"{algo}.yaml")]
        if (run / "checkpoint.pt").is_file():
            cmd.append("--resume")
        run.mkdir(exist_ok=True)
        rc = run_child(cmd, run / "train.log", deadline)
        if rc != 0 or last_env_steps(run) < budget:
            raise InputError(f"`{' '.join(cmd)}` ended with status {rc} short of the budget", str(run / "train.log"))

    def benchmark(folder, algos, policy=None):
        """``algos`` (benchmark names) on the scenarios, resumably, in ``folder``; ``policy``: the checkpoint that
        plays the one learned algorithm."""
        controllers = None if policy is None else {algos[0]: f"policy:{Path(policy).resolve()}"}
        if deadline is not None:  # the benchmark runs in this process: an alarm stops it, its pool takes the workers
            signal.setitimer(signal.ITIMER_REAL, max(1e-3, deadline - time.monotonic()))
        try:
            with tqdm(total=len(scenarios) * len(algos), desc=f"benchmark {folder.name}", unit="episode") as bar:
                records = run_benchmark(
                    scenarios,
                    algos,
                    folder,
                    workers=args.workers,
                    progress=bar.update,
                    config=env,
                    controllers=controllers,
                )
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        write_results(summarise(records), folder)

    # ---- the stages, in order: the classical controllers, then per seed each learner's training and benchmark ----
    stages = []
    if args.classical:
        folder = out / "bench" / "+".join(args.classical)
        key = {"controllers": sorted(args.classical)}
        stages.append(
            Stage(
                f"bench {folder.name}",
                lambda k=key: k,
                folder / "table7.json",
                folder,
                lambda f=folder: benchmark(f, args.classical),
            )
        )
    for seed in args.seeds:
        for algo in args.algos:
            run, folder = out / "train" / f"{algo}_s{seed}", out / "bench" / f"{algo}_s{seed}"
            ckpt = run / "checkpoint.pt"
            stages.append(
                Stage(
                    f"train {algo} s{seed}",
                    lambda: {"budget_steps": budget},
                    ckpt,
                    run,
                    lambda a=algo, s=seed, r=run: train(a, s, r),
                )
            )
            stages.append(
                Stage(
                    f"bench {folder.name}",
                    lambda c=ckpt: {"checkpoint_sha256": sha256(c)},
                    folder / "table7.json",
                    folder,
                    lambda a=algo, f=folder, c=ckpt: benchmark(f, [BENCH_NAME[a]], c),
                )
            )

    for name, key_of, output, work, run_stage in stages:
        key, rec = key_of(), log.get(name, {})
        if rec.get("done") and rec.get("key") == key and output.is_file():
            print(f"skip {name} (done)", flush=True)
            continue
        if rec.get("key", {}).get("budget_steps", 0) > budget:
            raise InputError(
                f"{name} was trained to {rec['key']['budget_steps']:,} steps; a smaller budget needs another --out",
                str(log_path),
            )
        if rec.get("key") != key and "checkpoint_sha256" in key and work.exists():
            shutil.rmtree(work)  # its episodes were of an earlier checkpoint (before the budget was raised)
        if deadline is not None and time.monotonic() >= deadline:
            raise Stop("--until", EX_TEMPFAIL)
        kind, algo = name.split()[:2]
        if deadline is not None and kind == "train" and algo in ONE_SITTING and not rec:
            need = one_sitting_wall(log, algo)
            if deadline - time.monotonic() < need:
                raise Stop(f"--until: {name} needs one sitting, about {need:,.0f} s, and less is left", EX_TEMPFAIL)
        t0 = time.monotonic()
        log[name] = rec = {**rec, "key": key, "done": False}  # the key first: a stopped stage goes on, not over
        try:
            print(f"run  {name}", flush=True)
            run_stage()
            rec["done"] = True
        finally:
            rec["wall_s"] = rec.get("wall_s", 0.0) + time.monotonic() - t0  # summed over the calls it took
            rec["calls"] = rec.get("calls", 0) + 1
            write_atomic(log_path, json.dumps(log, indent=2) + "\n")

    # ---- the outputs ----
    table = table7(out, args, budget, len(scenarios) // 3)
    write_atomic(out / "table7.json", json.dumps(table, indent=2) + "\n")
    write_atomic(out / "table7.md", table7_markdown(table, args))
    conv = fig8_and_convergence(out, args, budget, log)
    write_atomic(out / "convergence.json", json.dumps(conv, indent=2) + "\n")
    write_atomic(out / "convergence.md", convergence_markdown(conv, args, budget))
    print((out / "table7.md").read_text())
    print((out / "convergence.md").read_text())
    print(f"wrote {out}/table7.md, table7.json, fig8.png, convergence.md, convergence.json")
    return 0


if __name__ == "__main__":
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, stop_on("SIGTERM", 143))
    signal.signal(signal.SIGALRM, stop_on("--until", EX_TEMPFAIL))
    try:
        sys.exit(main(args))
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(1)
    except (Stop, KeyboardInterrupt) as e:
        reason, status = (e.reason, e.status) if isinstance(e, Stop) else ("SIGINT", 130)
        print(
            f"stopped ({reason}); the finished stages and the checkpoints are kept in {args.out}: run the same "
            "command again to go on",
            file=sys.stderr,
        )
        sys.exit(status)
