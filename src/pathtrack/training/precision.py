"""Matrix-product precision of training: float32 throughout (the default), or bfloat16 products on CPUs that have them.

``sac.matmul_precision: bf16`` lets oneDNN compute the float32 matrix products of the networks'
training step with bfloat16 inputs and float32 accumulation
(``torch.backends.mkldnn.matmul.fp32_precision = "bf16"``): tensors, parameters, optimiser state and
results stay float32; each product's inputs are rounded to 8 significant bits (relative error about
2.5e-3 on these layers). On a CPU with AMX or AVX512-BF16 a bare product of these shapes runs
1.7-2.8x faster, a whole update 0.8-0.9x at batch 32-128 (small products, oneDNN's per-call cost)
and 1.3-1.5x at batch 256-512 (``benchmarks/update_cost.py --matmul-precision float32 bf16``);
without either instruction set oneDNN would emulate them, so the setting is refused there. The acting networks (the NumPy actor) and
every evaluation stay float32.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from pathtrack.config import ConfigError

MATMUL_PRECISIONS = ("float32", "bf16")


def check_matmul_precision(name: str) -> None:
    """A clear error for a precision this machine cannot run fast (``bf16`` without AMX or AVX512-BF16)."""
    import torch

    if name not in MATMUL_PRECISIONS:
        raise ConfigError(f"sac.matmul_precision = {name!r}; allowed: {', '.join(MATMUL_PRECISIONS)}")
    if name == "bf16" and not (torch.cpu._is_amx_tile_supported() or torch.cpu._is_avx512_bf16_supported()):
        raise ConfigError(
            "sac.matmul_precision = 'bf16' needs a CPU with AMX or AVX512-BF16 instructions, which this one lacks; "
            "set sac.matmul_precision to 'float32'"
        )


@contextmanager
def matmul_precision(name: str) -> Iterator[None]:
    """Run the block with float32 matrix products computed at ``name`` precision (restored afterwards)."""
    if name == "float32":
        yield
        return
    import torch

    settings = torch.backends.mkldnn.matmul
    before = settings.fp32_precision
    settings.fp32_precision = "bf16"
    try:
        yield
    finally:
        settings.fp32_precision = before
