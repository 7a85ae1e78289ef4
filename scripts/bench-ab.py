#!/usr/bin/env python3
"""Frame times of two envmap binaries, interleaved round by round, on this machine.

    python3 scripts/bench-ab.py OLD_ENVMAP NEW_ENVMAP        # the frame table of docs/performance.md
    python3 scripts/bench-ab.py --steps ENVMAP               # each frame-plan step left out, against all

The machines this project runs on are shared and noisy, so the two binaries (or the two
settings) alternate within each round, and the table gives the medians over the rounds.
ROUNDS (default 9), FRAMES (60) and RUNS (30, the start-to-PNG runs) change how long it
takes. It needs only python3 and the binaries; build them with `cargo build --release`.
"""

import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

ENV = dict(os.environ)
ENV.setdefault("XDG_RUNTIME_DIR", tempfile.mkdtemp())
ROUNDS = int(os.environ.get("ROUNDS", 9))
FRAMES = os.environ.get("FRAMES", "60")
SIZE = os.environ.get("SIZE", "1280x720")

FRAME_CONFIGS = [
    ("1x", ["--msaa", "1"]),
    ("4x, layered (the default)", ["--msaa", "4"]),
    ("4x, one pass", ["--msaa", "4", "--one-pass"]),
]

STEP_CASES = [
    ("sky-alone", "4x, no object", ["--msaa", "4", "--object", "none"]),
    ("layers", "4x", ["--msaa", "4"]),
    ("cull", "4x", ["--msaa", "4"]),
    ("cull", "1x", ["--msaa", "1"]),
    ("no-depth", "4x, one pass", ["--msaa", "4", "--one-pass"]),
    ("no-depth", "1x", ["--msaa", "1"]),
    ("sky-ring", "4x", ["--msaa", "4"]),
    ("sky-ring", "1x", ["--msaa", "1"]),
    ("sphere-hull", "4x", ["--msaa", "4"]),
    ("sphere-hull", "1x", ["--msaa", "1"]),
    ("magnified-sky", "1x, no object", ["--msaa", "1", "--object", "none"]),
    ("device-lod", "1x", ["--msaa", "1"]),
    ("device-lod", "4x", ["--msaa", "4"]),
    ("all", "4x", ["--msaa", "4"]),
    ("all", "1x", ["--msaa", "1"]),
]


def frame_ms(binary, args):
    """One `envmap bench` run: its median frame time in milliseconds."""
    cmd = [binary, "bench", "--backend", "gpu", "--size", SIZE, "--frames", FRAMES] + args
    out = subprocess.run(cmd, capture_output=True, text=True, env=ENV)
    m = re.search(r"frame time: median ([0-9.]+) ms", out.stdout)
    if not m:
        sys.exit(f"{' '.join(cmd)} failed:\n{out.stdout}{out.stderr}")
    return float(m.group(1))


def alternate(a, b, rounds):
    """Medians of `a()` and `b()`, alternating which runs first each round."""
    xs, ys = [], []
    for r in range(rounds):
        if r % 2 == 0:
            xs.append(a())
            ys.append(b())
        else:
            ys.append(b())
            xs.append(a())
    return statistics.median(xs), statistics.median(ys)


def change(old, new):
    return f"{100 * (new - old) / old:+.1f} %"


def frames(old, new):
    print("| frame | previous | new |")
    print("|---|---|---|")
    for name, args in FRAME_CONFIGS:
        a, b = alternate(lambda: frame_ms(old, args), lambda: frame_ms(new, args), ROUNDS)
        print(f"| {name} | {a:.1f} ms | {b:.1f} ms ({change(a, b)}) |", flush=True)

    def start(binary):
        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            subprocess.run([binary, "render", "--out", os.path.join(d, "x.png")], capture_output=True, env=ENV, check=True)
            return (time.perf_counter() - t) * 1e3

    runs = int(os.environ.get("RUNS", 30))
    a, b = alternate(lambda: start(old), lambda: start(new), runs)
    print(f"| start to PNG (`envmap render`) | {a:.0f} ms | {b:.0f} ms ({change(a, b)}) |")


def steps(binary):
    print("| step | frame | without it | with every step | change |")
    print("|---|---|---|---|---|")
    for step, name, args in STEP_CASES:
        without, every = alternate(
            lambda: frame_ms(binary, args + ["--without", step]), lambda: frame_ms(binary, args), ROUNDS
        )
        print(f"| {step} | {name} | {without:.1f} ms | {every:.1f} ms | {change(without, every)} |", flush=True)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--steps":
        steps(sys.argv[2])
    elif len(sys.argv) == 3:
        frames(sys.argv[1], sys.argv[2])
    else:
        sys.exit(__doc__)
