"""Bit-identical rollouts across processes: the same config, seed and actions give the same bytes."""

import subprocess
import sys

import pytest

SCRIPT = """
import hashlib, sys
import numpy as np
from pathtrack.envs import PathTrackingEnv

robot, mode, noise = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
env = PathTrackingEnv(robot=robot, control_mode=mode, observation_noise=noise)
rng = np.random.default_rng(7)
h = hashlib.sha256()
obs, _ = env.reset(seed=3)
h.update(obs.tobytes())
for _ in range(60):
    obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
    h.update(obs.tobytes()); h.update(np.float64(reward).tobytes()); h.update(info["ee_pos"].tobytes())
    if terminated or truncated:
        obs, _ = env.reset(seed=4)
print(h.hexdigest())
"""


@pytest.mark.parametrize("robot, mode, noise", [("ur5", "velocity", "1"), ("iiwa7", "position", "0"), ("two_link", "position", "1")])
def test_rollouts_hash_identically_in_separate_processes(robot, mode, noise):
    digests = {
        subprocess.run([sys.executable, "-c", SCRIPT, robot, mode, noise], capture_output=True, text=True, check=True).stdout.strip()
        for _ in range(2)
    }
    assert len(digests) == 1 and len(digests.pop()) == 64
