"""Digests of the paper's experiments as they run today: the six registered environments under
random actions, the Jacobian baseline on each arm's default path, and short trainings of both
backends on shipped configs. ``tests/test_paper_golden.py`` recomputes them and compares them
with ``GOLDEN`` below, so a change that should not touch the paper's physics, MDP or learning
proves it does not.

Run ``python tests/golden_paper.py`` to print the current digests (only after a change that is
*meant* to alter the paper's results, and say so in the commit message).

A few digests depend on the CPU, not on the code: LAPACK's pseudo-inverse in the iiwa's
redundant IK and torch's float32 kernels sum in another order on another vector unit, so the
same code gives other bits on an AMD EPYC with AVX2 than on the Xeon with AVX-512 that recorded
``GOLDEN``. ``GOLDEN_BY_CPU`` holds those, per :func:`cpu_kind`, each recorded from a commit that
passed on a recorded kind (so it pins the same code); every other digest is the same everywhere.
"""

from __future__ import annotations

import hashlib
import json
import platform
import sys
import tempfile
from pathlib import Path

import numpy as np

ENV_IDS = (
    "pathtrack/TwoLink-discrete-v0",
    "pathtrack/TwoLink-position-v0",
    "pathtrack/UR5-position-v0",
    "pathtrack/UR5-velocity-v0",
    "pathtrack/IIWA7-position-v0",
    "pathtrack/IIWA7-velocity-v0",
)

TRAININGS = {
    # name: (shipped config, overrides)
    "ur5_velocity_fast": ("ur5_velocity", ["train.backend=fast"]),
    "ur5_position_sb3": ("ur5_position", []),
    "two_link_dqn_sb3": ("two_link_dqn", ["dqn.learning_starts=100"]),
}
TINY = [
    "train.total_steps=400",
    "train.eval_every=200",
    "train.checkpoint_every=400",
    "sac.learning_starts=100",
    "sac.buffer_size=5000",
    "sac.batch_size=32",
    "dqn.buffer_size=5000",
]


def _make(env_id: str, **kwargs):
    import gymnasium as gym

    import pathtrack.envs  # noqa: F401  (registers the IDs)

    return gym.make(env_id, **kwargs).unwrapped


def rollout_digest(env_id: str, noise: bool = False) -> str:
    """sha256 over observations, rewards, flags and info of 150 random-action steps (with resets)."""
    env = _make(env_id, observation_noise=noise)
    rng = np.random.default_rng(11)
    h = hashlib.sha256()
    obs, info = env.reset(seed=5)
    h.update(obs.tobytes())
    for _ in range(150):
        if hasattr(env.action_space, "n"):
            action = int(rng.integers(env.action_space.n))
        else:
            action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        h.update(obs.tobytes())
        h.update(np.float64(reward).tobytes())
        h.update(bytes([terminated, truncated]))
        for key in ("ee_pos", "target_pos", "judged_target", "torque"):
            h.update(np.asarray(info[key], dtype=np.float64).tobytes())
        h.update(np.float64([info["energy"], info["energy_abs"], info["contacts"]]).tobytes())
        if terminated or truncated:
            obs, info = env.reset(seed=6)
            h.update(obs.tobytes())
    return h.hexdigest()


def baseline_digest(env_id: str) -> str:
    """sha256 over the Jacobian baseline's recorded episode and metrics on the env's default path."""
    from pathtrack.baselines import JacobianIKTracker
    from pathtrack.evaluation import run_episode

    episode = run_episode(_make(env_id), JacobianIKTracker(), seed=0)
    h = hashlib.sha256()
    for array in (episode.achieved, episode.desired, episode.path_points, episode.rewards, episode.torques):
        h.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
    h.update(json.dumps(episode.metrics(), sort_keys=True).encode())
    return h.hexdigest()


def training_digest(name: str) -> str:
    """sha256 over the learning curve (without wall time) and the final model's actions on fixed observations."""
    from pathtrack.config import load_run_config
    from pathtrack.envs import PathTrackingEnv
    from pathtrack.training import load_policy, train
    from pathtrack.training.trainer import read_curve

    source, overrides = TRAININGS[name]
    config = load_run_config(source, TINY + overrides)
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / name
        train(config, run_dir, show_progress=False)
        rows = read_curve(run_dir / "learning_curve.csv")
        env = PathTrackingEnv(config.env)
        model = load_policy(run_dir / "model.zip", config.algorithm, env)
    h = hashlib.sha256()
    for row in rows:
        h.update(json.dumps({k: v for k, v in row.items() if k != "wall_time_s"}, sort_keys=True).encode())
    rng = np.random.default_rng(3)
    observations = rng.normal(size=(16,) + env.observation_space.shape).astype(np.float32)
    actions = [np.asarray(model.predict(o, deterministic=True)[0], dtype=np.float64) for o in observations]
    h.update(np.concatenate([a.ravel() for a in actions]).tobytes())
    return h.hexdigest()


def current() -> dict[str, str]:
    out = {}
    for env_id in ENV_IDS:
        out[f"rollout {env_id}"] = rollout_digest(env_id)
        out[f"rollout+noise {env_id}"] = rollout_digest(env_id, noise=True)
        out[f"baseline {env_id}"] = baseline_digest(env_id)
    for name in TRAININGS:
        out[f"training {name}"] = training_digest(name)
    return out


# Recorded at commit cec3b25 (before the seams redesign of issue 11).
GOLDEN: dict[str, str] = {
    'rollout pathtrack/TwoLink-discrete-v0': '59b6773546b65244dd9a40c206499eeb278b14cf5dff2b2cc1eac40cbf1a6ecc',
    'rollout+noise pathtrack/TwoLink-discrete-v0': 'e12b655ccec5b3d1c134da9496c969490c7bbdf418d668b5cc0f83fff0874e97',
    'baseline pathtrack/TwoLink-discrete-v0': '75396d6b1a3a284df45e8e9d76c680aa80d7a7fbc8da048249f5f06e0d86ee77',
    'rollout pathtrack/TwoLink-position-v0': '9810850c48f8062494b75817b26780b476968a8b914f9454196b2c5618f01290',
    'rollout+noise pathtrack/TwoLink-position-v0': '6dd9ec12543bc831ce9d42a3850c08bed2b7d88421281e52bcbb93ec5c0a0130',
    'baseline pathtrack/TwoLink-position-v0': '2982aa42b58b4796755dd47ef16b4b604d2491823d2dcb4e7896edd5f25bc987',
    'rollout pathtrack/UR5-position-v0': '820977a4e0c05f5622dde89d9e81cbb4855441aa27d9129a34c3af8ea452ed27',
    'rollout+noise pathtrack/UR5-position-v0': 'de89f7016383c8c3de4ca6d8017b3586d4ec03eec96c1db745bd19c4dfddfedd',
    'baseline pathtrack/UR5-position-v0': 'da265e8c03f77aa452349df1c3822bd56dd322621ce3a181c8bc39b020dba357',
    'rollout pathtrack/UR5-velocity-v0': 'bba44350df077438e89564eb9ff3b6f09db5e06feaa1f4da2006e6615fbde1aa',
    'rollout+noise pathtrack/UR5-velocity-v0': '8087f2f7311e15dc4f675cf95aab925361a4e313e3d8ae5a289be459c634a5f3',
    'baseline pathtrack/UR5-velocity-v0': 'dd3f1621c04e69690a66fb3c509c28d0d78cf6bd0fe931acfc23ca1d9db0445a',
    'rollout pathtrack/IIWA7-position-v0': '0277d78b72d4f9d8506e033ffe5489d7748a07b698af090cc93f6e09ce5161d7',
    'rollout+noise pathtrack/IIWA7-position-v0': 'ca44f70fd9be2f89a08edeef020daa0fa437cef927af856f9607fae5bad95e4e',
    'baseline pathtrack/IIWA7-position-v0': '7f5483b41b576886a5986f69e969b49a21c7320db5312294e08d817885946ac9',
    'rollout pathtrack/IIWA7-velocity-v0': '249de2da61658ed6b8a7695cd68b99546758fc3c97050ffa682f0341d33ce99c',
    'rollout+noise pathtrack/IIWA7-velocity-v0': '3604d4b260b03bfc6514966cf1a643d397af65be447c4f29c12bd1905b28532d',
    'baseline pathtrack/IIWA7-velocity-v0': '083247d4ea8aac9abdac22e81d42724642ff679953943c888adf1091e61e2c8e',
    'training ur5_velocity_fast': 'baffc2968fb6f569058b19a879c2b6cc2a4e043c27c61777f30dc3abaa9b2546',
    'training ur5_position_sb3': 'a3afdbc50e6d0526f60a82d4c77171fa333515565e611b0d23e94551c31085c7',
    'training two_link_dqn_sb3': 'db88fd0e8b3efaa33036450c85e5457f2d068d4e285e52e63bd5b463010c2ef3',
}

# Recorded on an AMD EPYC (AVX2, no AVX-512) from commit df15001, whose CI passed against GOLDEN on a
# Xeon with AVX-512; the 17 digests not listed here came out identical to GOLDEN's on it.
GOLDEN_BY_CPU: dict[str, dict[str, str]] = {
    "AuthenticAMD/AVX2": {
        'baseline pathtrack/IIWA7-position-v0': '546756be4e4ca4b921bb65b9d991f2cdf58c8c015efe6a0590d33a6cf30dfceb',
        'baseline pathtrack/IIWA7-velocity-v0': 'aa3b94a98263f88441f6115ac0772fd9c1885c1936d624778f8a8cd6e1956747',
        'training ur5_velocity_fast': '09ebed7e075a4039455337ab13446d9f0efea6c06309ad3ae88c3d4fdf1f8606',
        'training ur5_position_sb3': '12c187b27d7d7c37907d3f9c433f5ab48b8847167716537e3bfa991503a2a9ac',
    },
}


def cpu_kind() -> str:
    """The CPU's vendor and the vector ISA torch dispatches to, e.g. ``AuthenticAMD/AVX2``."""
    import torch

    vendor = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("vendor_id"):
                vendor = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{vendor}/{torch.backends.cpu.get_cpu_capability()}"


def expected(key: str) -> str:
    """The recorded digest for this CPU kind."""
    return GOLDEN_BY_CPU.get(cpu_kind(), {}).get(key, GOLDEN[key])


if __name__ == "__main__":
    json.dump(current(), sys.stdout, indent=4)
    print()
