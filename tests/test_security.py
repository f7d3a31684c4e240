"""Hostile inputs: a checkpoint carrying a pickled payload never runs it, and YAML files that would exhaust memory,
time or the stack (alias bombs, endless or oversized files, deep nesting) or are not UTF-8 are clear InputErrors."""

import ast
import builtins
import pickle
import time
import tracemalloc
from pathlib import Path

import pytest
import torch
from click.testing import CliRunner

from marine_marl.cli import main
from marine_marl.cli.train import read_training_config
from marine_marl.env.config import read_env_config
from marine_marl.errors import MAX_FILE_BYTES, InputError, ScenarioError
from marine_marl.learning.checkpoint import FORMAT
from marine_marl.scenario import load_scenario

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


# A billion laughs: 9 levels of 9 aliases each, 9**9 (387 million) strings from a few hundred bytes.
BOMB = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(8)
)


def _scenario(path):
    try:
        load_scenario(path)
    except ScenarioError as e:
        assert len(e.errors) == 1
        raise e.errors[0] from None


READERS = {
    "scenario": _scenario,
    "env config": read_env_config,
    "training config": lambda path: read_training_config(path, "ppo-gru"),
}
HOSTILE = {
    "billion laughs": (BOMB, "the aliases expand to more than 100,000 nodes"),
    "oversized": ("name: big\n" + "#" * MAX_FILE_BYTES, f"is larger than {MAX_FILE_BYTES:,} bytes"),
    "deep flow nesting": ("a: " + "[" * 50_000 + "]" * 50_000, "nest"),
    "deep block nesting": ("a:\n  " + "- " * 50_000 + "x\n", "nested more than 100 deep"),
    "deep mapping nesting": ("{a: " * 50_000 + "}" * 50_000, "nested more than 100 deep"),
    "deep through an alias": ("a: &a " + "[" * 60 + "]" * 60 + "\nb: " + "[" * 50 + "*a" + "]" * 50, "once alias *a"),
    "recursive alias": ("a: &a [1, *a]\n", "alias *a is inside the node it names"),
    "non-UTF-8": (b"name: caf\xe9\n", "is not UTF-8 text (byte 0xe9 at offset 9)"),
}


@pytest.mark.parametrize("case", HOSTILE)
@pytest.mark.parametrize("reader", READERS)
def test_a_hostile_yaml_file_is_refused_fast_and_small(tmp_path, reader, case):
    text, problem = HOSTILE[case]
    path = tmp_path / "hostile.yaml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    tracemalloc.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(InputError) as e:
            READERS[reader](path)
        seconds, peak = time.perf_counter() - t0, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert e.value.file == str(path)
    assert problem in e.value.problem
    assert seconds < 5
    assert peak < 64 * 2**20  # bytes; the file itself is up to 5 MB


@pytest.mark.parametrize("reader", READERS)
def test_an_endless_file_is_refused_at_once(reader):
    with pytest.raises(InputError, match=f"is larger than {MAX_FILE_BYTES:,} bytes") as e:
        READERS[reader]("/dev/zero")
    assert e.value.file == "/dev/zero"


def test_the_line_of_a_byte_that_is_not_utf8(tmp_path):
    path = tmp_path / "env.yaml"
    path.write_bytes(b"speed_authority: action_area\n# \xff\n")
    with pytest.raises(InputError) as e:
        read_env_config(path)
    assert e.value.line == 2


def test_aliases_within_the_bounds_still_load(tmp_path):
    path = tmp_path / "train.yaml"
    path.write_text("waters: &w {n_envs: 8}\nlearner: {n_steps: 32}\n")
    assert read_training_config(path, "ppo-gru")[0].n_envs == 8


def test_the_cli_reports_a_hostile_scenario_without_a_traceback(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(BOMB)
    res = CliRunner().invoke(main, ["scenario", "validate", str(path)])
    assert res.exit_code == 1
    assert f"error: {path}:6: the aliases expand to more than 100,000 nodes" in res.output
    assert "Traceback" not in res.output
