"""Kill a real training process at a random moment (SIGINT, SIGTERM, SIGKILL): the run directory stays
readable and ``pathtrack train --resume`` finishes the run from the last checkpoint."""

import json
import os
import random
import signal
import subprocess
import sys
import time

import pytest

from pathtrack.training import RunDirectory, load_policy
from pathtrack.training.replay import load_replay
from pathtrack.training.trainer import read_curve

STEPS = 1200
ARGS = [
    f"train.total_steps={STEPS}",
    "train.eval_every=200",
    "train.checkpoint_every=200",
    "sac.learning_starts=100",
    "sac.buffer_size=5000",
    "sac.batch_size=32",
]


def pathtrack(*argv, **kwargs):
    return subprocess.Popen(
        [sys.executable, "-m", "pathtrack.cli", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs
    )


def assert_run_dir_readable(run: RunDirectory) -> int:
    """Everything a later command reads must load; returns the checkpointed step count."""
    config = run.load_config()
    latest = run.latest_checkpoint()
    assert latest is not None
    state = json.loads((latest / "state.json").read_text())
    model = load_policy(latest / "model.zip", config.algorithm)
    load_replay(model.replay_buffer if model.replay_buffer is not None else _fresh_buffer(model), latest / "replay.npz")
    rows = read_curve(run.curve_file)
    assert [r["steps"] for r in rows] == sorted(r["steps"] for r in rows)
    return int(state["steps"])


def _fresh_buffer(model):
    from stable_baselines3.common.buffers import ReplayBuffer

    return ReplayBuffer(5000, model.observation_space, model.action_space, device="cpu")


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL], ids=["SIGINT", "SIGTERM", "SIGKILL"])
def test_killed_training_resumes_from_its_last_checkpoint(tmp_path, sig):
    run_dir = tmp_path / "run"
    run = RunDirectory(run_dir)
    proc = pathtrack("train", "ur5_velocity", *ARGS, "--run-dir", str(run_dir), "--quiet", cwd=tmp_path)
    deadline = time.monotonic() + 120
    while not run.latest_pointer.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no checkpoint within 120 s"
        time.sleep(0.05)
    time.sleep(random.Random(sig).uniform(0.0, 1.5))  # a random moment, reproducible per signal
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    if proc.returncode == 0:
        pytest.skip("the run finished before the signal arrived")
    if sig == signal.SIGKILL:
        assert proc.returncode == -signal.SIGKILL
    else:
        assert proc.returncode == 130, err
        assert "--resume" in err and "Traceback" not in err

    checkpointed = assert_run_dir_readable(run)
    assert 0 < checkpointed < STEPS

    resumed = pathtrack("train", "--resume", str(run_dir), "--quiet", cwd=tmp_path)
    out, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err
    assert run.model_file.is_file()
    assert json.loads(run.latest_pointer.read_text())["steps"] == STEPS
    steps = [r["steps"] for r in read_curve(run.curve_file)]
    assert steps == list(range(200, STEPS + 1, 200))
    leftovers = [p.name for p in run_dir.rglob(".*") if p.is_file()]
    assert leftovers == [], f"temporary files left behind: {leftovers}"
