"""The paper's experiments stay bit-identical: rollouts of the six registered envs, the Jacobian
baseline on each default path, and short trainings of shipped configs hash as recorded
(``tests/golden_paper.py``, recorded before the seams redesign)."""

import pytest

import golden_paper


@pytest.mark.parametrize("key", [k for k in golden_paper.GOLDEN if not k.startswith("training")])
def test_paper_rollouts_and_baselines_are_bit_identical(key):
    kind, env_id = key.split(" ", 1)
    compute = {
        "rollout": lambda: golden_paper.rollout_digest(env_id),
        "rollout+noise": lambda: golden_paper.rollout_digest(env_id, noise=True),
        "baseline": lambda: golden_paper.baseline_digest(env_id),
    }[kind]
    assert compute() == golden_paper.expected(key), (
        f"{key} changed: the paper's physics or MDP no longer rolls out as recorded{_kind_hint(key)}"
    )


@pytest.mark.parametrize("name", list(golden_paper.TRAININGS))
def test_paper_training_curves_and_weights_are_bit_identical(name):
    key = f"training {name}"
    assert golden_paper.training_digest(name) == golden_paper.expected(key), (
        f"training {name} changed: learning curve or final weights differ from the recorded run{_kind_hint(key)}"
    )


def _kind_hint(key: str) -> str:
    kind = golden_paper.cpu_kind()
    if kind in golden_paper.GOLDEN_BY_CPU:
        return ""
    return (f" (this CPU, {kind}, has no recording of its own: if a recorded commit gives the same digest here, the "
            "difference is the CPU's and belongs in GOLDEN_BY_CPU; see tests/golden_paper.py)")
