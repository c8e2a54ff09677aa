"""Peak memory (RSS) of SAC training with a full 1e6-transition replay buffer, per backend.

    python benchmarks/train_memory.py [--buffer 1000000] [--updates 20] [--json out.json]

Each backend runs in its own subprocess: build the paper's SAC for the UR5 velocity env, fill
the replay buffer synthetically (random transitions written straight into its arrays), then time
a few gradient steps. Reports the RSS after building, the peak RSS, and ms per gradient step.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

CHILD = r"""
import json, resource, sys, time
import numpy as np, torch
torch.set_num_threads(1)
from pathtrack.config import load_run_config
from pathtrack.training.trainer import build_algorithm, make_env
backend, size, updates = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def rss_mb():
    with open("/proc/self/status") as fh:
        return next(int(l.split()[1]) for l in fh if l.startswith("VmRSS")) / 1024
cfg = load_run_config("ur5_velocity", [f"train.backend={backend}", f"sac.buffer_size={size}"])
model = build_algorithm(cfg, make_env(cfg))
built = rss_mb()
buf = model.replay_buffer
rng = np.random.default_rng(0)
chunk = 100_000
for start in range(0, size, chunk):
    n = min(chunk, size - start)
    for name in ("observations", "next_observations", "actions", "rewards"):
        arr = getattr(buf, name)
        arr[start:start + n] = rng.standard_normal(arr[start:start + n].shape).astype(np.float32)
buf.full, buf.pos = True, 0
filled = rss_mb()
step = model.update if backend == "fast" else (lambda: model.train(gradient_steps=1, batch_size=model.batch_size))
if backend == "sb3":
    from stable_baselines3.common.logger import configure
    model.set_logger(configure(None, []))
for _ in range(3):
    step()
t = time.perf_counter()
for _ in range(updates):
    step()
ms = 1e3 * (time.perf_counter() - t) / updates
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"backend": backend, "buffer": size, "rss_built_mb": built, "rss_filled_mb": filled, "peak_rss_mb": peak, "update_ms": ms}))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--buffer", type=int, default=1_000_000)
    parser.add_argument("--updates", type=int, default=20)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    rows = []
    for backend in ("sb3", "fast"):
        out = subprocess.run(
            [sys.executable, "-c", CHILD, backend, str(args.buffer), str(args.updates)], capture_output=True, text=True, check=True
        )
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
    print(f"| backend | buffer | RSS built (MB) | RSS buffer filled (MB) | peak RSS (MB) | gradient step (ms) |")
    print("|---|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['backend']} | {r['buffer']:.0e} | {r['rss_built_mb']:.0f} | {r['rss_filled_mb']:.0f} | {r['peak_rss_mb']:.0f} | {r['update_ms']:.2f} |"
        )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)


if __name__ == "__main__":
    main()
