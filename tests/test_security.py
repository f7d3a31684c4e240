"""Hostile inputs: a checkpoint carrying a pickled payload never runs it, and YAML files that would exhaust memory,
time or the stack (alias bombs, endless or oversized files, deep nesting) or are not UTF-8 are clear InputErrors."""

import ast
import builtins
import pickle
from pathlib import Path

import pytest
import torch
from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.learning.checkpoint import FORMAT

PACKAGE = Path(__file__).resolve().parents[1] / "marine_marl"


class _Payload:
    """Unpickling it creates ``marker``: what a crafted checkpoint could do with any code."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return builtins.open, (self.marker, "w")


def _run_dir(tmp_path, write):
    run = tmp_path / "run"
    run.mkdir()
    (run / "progress.csv").write_text("iteration,env_steps,episode_reward_mean\n1,100,0.5\n")
    write(run / "checkpoint.pt")
    return run


@pytest.mark.parametrize("form", ["torch.save", "plain pickle"])
def test_plot_training_refuses_a_pickled_payload_and_never_runs_it(tmp_path, form):
    marker = tmp_path / "pwned"
    payload = {"format": FORMAT, "algo": _Payload(marker)}
    pickle.loads(pickle.dumps(payload))  # the payload is live: unpickled unsafely, it runs
    assert marker.exists()
    marker.unlink()
    if form == "torch.save":
        run = _run_dir(tmp_path, lambda p: torch.save(payload, p))
    else:
        run = _run_dir(tmp_path, lambda p: p.write_bytes(pickle.dumps(payload)))
    res = CliRunner().invoke(main, ["plot-training", str(run), "-o", str(tmp_path / "fig.png")])
    assert res.exit_code == 1
    assert f"error: {run / 'checkpoint.pt'}: not a readable checkpoint" in res.output
    assert "never unpickled" in res.output
    assert "Traceback" not in res.output
    assert not marker.exists()


def test_every_torch_load_in_the_package_is_weights_only():
    calls = []
    for py in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(py.read_text())):
            if isinstance(node, ast.Call) and ast.unparse(node.func) == "torch.load":
                safe = any(k.arg == "weights_only" and ast.unparse(k.value) == "True" for k in node.keywords)
                calls.append((py.relative_to(PACKAGE).as_posix(), safe))
    assert calls  # the check looks at something
    assert all(safe for _, safe in calls), calls


def test_plot_training_without_a_progress_log_is_a_clear_error(tmp_path):
    policy = PACKAGE.parent / "policies" / "ppo_mlp.pt"
    run = _run_dir(tmp_path, lambda p: p.write_bytes(policy.read_bytes()))
    (run / "progress.csv").unlink()
    res = CliRunner().invoke(main, ["plot-training", str(run), "-o", str(tmp_path / "fig.png")])
    assert res.exit_code == 1
    assert f"error: {run / 'progress.csv'}: cannot read the progress log" in res.output
