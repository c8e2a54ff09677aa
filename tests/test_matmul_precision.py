"""sac.matmul_precision: bf16 products change the training step by bf16 rounding only, the default touches nothing."""

import numpy as np
import pytest
import torch

from pathtrack.config import ConfigError, load_run_config
from pathtrack.training.fast_sac import FastSAC

bf16_cpu = pytest.mark.skipif(
    not (torch.cpu._is_amx_tile_supported() or torch.cpu._is_avx512_bf16_supported()), reason="CPU without bf16 products"
)


def _twins(hidden=(64, 64), batch=256):
    """Two agents with the same weights, buffer and generator state, one per precision."""
    agents = []
    for p in ("float32", "bf16"):
        agent = FastSAC(12, 4, -np.ones(4), np.ones(4), hidden_sizes=hidden, batch_size=batch, critic_layer_norm=True,
                        matmul_precision=p, seed=3)
        rng = np.random.default_rng(0)
        for _ in range(1000):
            obs = rng.standard_normal(12).astype(np.float32)
            agent.replay_buffer.add(obs, rng.uniform(-1, 1, 4), -abs(obs[0]), obs + 0.1, False)
        agents.append(agent)
    return agents


@bf16_cpu
def test_bf16_step_is_the_float32_step_up_to_bf16_rounding():
    fp32, bf16 = _twins()
    before = fp32.critic.data.clone()
    fp32.update()
    bf16.update()
    # Same batch and noise (same generator), so the critic's Adam step has the same sign almost everywhere ...
    step32, step16 = fp32.critic.data - before, bf16.critic.data - before
    moved = step32.abs() > 1e-6
    assert (torch.sign(step32[moved]) == torch.sign(step16[moved])).float().mean() > 0.97
    # ... and the losses agree to bf16's ~2.5e-3 relative rounding of each product's inputs, not exactly.
    l32, l16 = fp32.losses(), bf16.losses()
    assert l16["critic_loss"] == pytest.approx(l32["critic_loss"], rel=2e-2)
    assert l16["critic_loss"] != l32["critic_loss"]
    # The process-wide oneDNN setting is restored after the step.
    assert torch.backends.mkldnn.matmul.fp32_precision != "bf16"


@bf16_cpu
def test_float32_default_leaves_the_torch_setting_alone(monkeypatch):
    import pathtrack.training.fast_sac as fast_sac

    calls = []
    monkeypatch.setattr(fast_sac, "matmul_precision", lambda name: calls.append(name))
    fp32, bf16 = _twins(hidden=(8, 8), batch=8)
    fp32.update()
    assert calls == []  # float32 never enters the context
    with pytest.raises(TypeError):  # bf16 does (the stub returns None, which is no context manager)
        bf16.update()
    assert calls == ["bf16"]


def test_bf16_is_refused_on_a_cpu_without_bf16_products(monkeypatch):
    monkeypatch.setattr(torch.cpu, "_is_amx_tile_supported", lambda: False)
    monkeypatch.setattr(torch.cpu, "_is_avx512_bf16_supported", lambda: False)
    with pytest.raises(ConfigError, match="sac.matmul_precision = 'bf16' needs a CPU with AMX or AVX512-BF16"):
        FastSAC(3, 2, -np.ones(2), np.ones(2), matmul_precision="bf16")
    from pathtrack.training.trainer import build_algorithm, make_training_env

    config = load_run_config("ur5_velocity", ["train.backend=sb3", "sac.matmul_precision=bf16"])
    with pytest.raises(ConfigError, match="needs a CPU with AMX"):
        build_algorithm(config, make_training_env(config))
    with pytest.raises(ConfigError, match="matmul_precision"):
        load_run_config("ur5_velocity", ["sac.matmul_precision=fp8"])
