"""Proof that it learns: a short real SAC run on the UR5 cuts the tracking error of the untrained policy.

This is a real training run (about a minute on a 2-core CPU with SB3, less with the fast backend),
not a mock: the deterministic policy is evaluated on the tracking metrics before and after, on the
same path. Every training backend must pass the same factor.
"""

import pytest

from pathtrack.config import load_run_config
from pathtrack.envs import PathTrackingEnv
from pathtrack.evaluation import evaluate
from pathtrack.training import PolicyTracker, Trainer

#: The trained policy's mean tracking error must be at most this fraction of the untrained one's.
REQUIRED_FACTOR = 0.35


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["sb3", "fast"])
def test_sac_learns_to_track_the_ur5_path(tmp_path, backend):
    config = load_run_config(
        "ur5_position",
        [
            f"train.backend={backend}",
            "train.total_steps=3000",
            "train.eval_every=1000",
            "train.checkpoint_every=3000",
            "sac.learning_starts=500",
            "sac.buffer_size=10000",
        ],
    )
    trainer = Trainer(config, tmp_path / "learn", show_progress=False)
    env = PathTrackingEnv(config.env)

    # The untrained policy: the same algorithm object, before any update.
    from pathtrack.training.trainer import build_algorithm, make_env

    untrained = build_algorithm(config, make_env(config))
    before = evaluate(env, PolicyTracker(untrained), episodes=1, seed=1_000_000)["mean_tracking_error"]["mean"]

    trainer.train()
    after = evaluate(env, PolicyTracker(trainer.model), episodes=1, seed=1_000_000)["mean_tracking_error"]["mean"]
    best = min(r["mean_tracking_error"] for r in trainer.rows)
    print(f"{backend}: untrained {before:.4f} m, after 3000 steps {after:.4f} m, best evaluated {best:.4f} m")
    assert best < REQUIRED_FACTOR * before
    assert after < 0.6 * before
