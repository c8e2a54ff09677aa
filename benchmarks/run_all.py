"""Run every performance benchmark, one after the other, and collect their JSON and tables.

    python benchmarks/run_all.py [--out benchmarks/results] [--long]

Each benchmark measures its figures as ratios against a reference taken in the same run (these
machines are noisy). Results: ``OUT/NAME.json`` per benchmark, ``OUT/summary.md`` with every
table and the machine they ran on, ``OUT/all.json`` with everything. ``--long`` adds the full
time-to-accuracy run (3 seeds, SB3 with the paper's settings up to 250k steps and the fast backend with
LayerNorm critics and 8 batched envs up to 100k, two trainings side by side: about 1.5 hours on 2 cores); by default it runs a reduced one (one seed, 6000 steps:
a check that it runs, not a time to accuracy). ``vector_env_throughput`` reports the batched env
steps/s against N beside the default single env; ``training_throughput`` SB3, the fast backend and
their N-env variants side by side; ``update_cost`` the gradient step against its arithmetic (what
bounds training at UTD 1).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).parent

#: (name, arguments); each script takes --json PATH.
QUICK = [
    ("env_throughput", []),
    ("vector_env_throughput", []),
    (
        "training_throughput",
        ["--steps", "600", "--updates", "200", "--warmup", "500", "--repeats", "1", "--threads", "1",
         "--variants", "sb3", "fast", "fast-ln", "fast-ln-n8", "sb3-n8"],
    ),  # fmt: skip
    ("update_cost", ["--updates", "100", "--repeats", "2"]),
    ("action_latency", []),
    ("train_memory", []),
    ("runner_scaling", []),
    ("time_to_accuracy", ["--configs", "sb3-paper", "fast-ln-n8", "--seeds", "0", "--max-steps", "6000", "--eval-every", "1000"]),
]
LONG = [
    (
        "time_to_accuracy",
        ["--configs", "sb3-paper", "fast-ln-n8", "--seeds", "0", "1", "2", "--max-steps", "100000", "--sb3-max-steps", "250000",
         "--eval-every", "2000", "--workers", "2"],  # fmt: skip
    )
]


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(HERE / "results"))
    parser.add_argument("--long", action="store_true", help="the full time-to-accuracy run (hours)")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plan = QUICK if not args.long else [b for b in QUICK if b[0] != "time_to_accuracy"] + LONG
    summary = [f"# pathtrack benchmarks\n\nMachine: {machine()}. Written {time.strftime('%Y-%m-%d %H:%M')}.\n"]
    collected = {"machine": machine(), "benchmarks": {}}
    for name, extra in plan:
        target = out / f"{name}.json"
        cmd = [sys.executable, str(HERE / f"{name}.py"), *extra, "--json", str(target)]
        print(f"== {name}: {' '.join(cmd[1:])}", flush=True)
        started = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - started
        print(proc.stdout, flush=True)
        if proc.returncode != 0:
            print(proc.stderr[-3000:], file=sys.stderr)
            raise SystemExit(f"benchmark {name} failed (exit {proc.returncode})")
        summary.append(f"## {name}\n\n`python benchmarks/{name}.py {' '.join(extra)}` ({wall:.0f} s)\n\n{proc.stdout.strip()}\n")
        collected["benchmarks"][name] = json.loads(target.read_text()) if target.is_file() else None
    (out / "summary.md").write_text("\n".join(summary))
    (out / "all.json").write_text(json.dumps(collected, indent=2))
    print(f"wrote {out / 'summary.md'} and {out / 'all.json'}")


if __name__ == "__main__":
    main()
