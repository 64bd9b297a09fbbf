#!/usr/bin/env python3
"""Cycles to the periodic state for randomly changed bodies (issue 20: "for models changed from the
built-in by up to ±20 % in any parameters (10 random variants), median cycles to J < 0.05 no worse
than today's 7").

Each variant scales all ten parameters of bench/ensemble_throughput.py's list at once, each by its
own factor drawn uniformly from [0.8, 1.2] (numpy's default_rng, seeded: the same variants every
run), and runs `hemoloop run` from the model's own initial state to J < 0.05 (the model's
tolerance), 2 threads. Prints per variant the factors' range, cycles, converged, and the whole
command's wall seconds; then the median cycles. The built-in body itself is run first.

    /usr/bin/python3 bench/random_variants.py [--n 10] [--seed 20] [--dx M] [--out DIR]
"""
import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))
from ensemble_throughput import MODEL, PARAMS  # noqa: E402


def run(binary, out, scales, dx):
    args = [binary, "run", MODEL, "--out", str(out), "-q", "-j", "2", "--checkpoint-every", "0"]
    if dx:
        args += ["--dx", str(dx)]
    for p, f in scales.items():
        args += ["--scale", f"{p}={f!r}"]
    t0 = time.monotonic()
    subprocess.run(args, check=True, capture_output=True)
    wall = time.monotonic() - t0
    s = json.loads((Path(out) / "summary.json").read_text())
    return s["cycles"], s["converged"], wall


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--seed", type=int, default=20)
    ap.add_argument("--dx", type=float, default=None, help="grid spacing [m] (default: the model's)")
    ap.add_argument("--out", default=None)
    ap.add_argument("--binary", default=str(REPO / "build" / "hemoloop"))
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    folder = Path(a.out or tempfile.mkdtemp(prefix="hemoloop-variants-"))
    folder.mkdir(parents=True, exist_ok=True)
    rows = []
    c, ok, w = run(a.binary, folder / "base", {}, a.dx)
    print(f"built-in body: {c} cycles, converged {ok}, {w:.1f} s")
    for i in range(a.n):
        scales = {p: float(f) for p, f in zip(PARAMS, rng.uniform(0.8, 1.2, len(PARAMS)))}
        c, ok, w = run(a.binary, folder / f"v{i}", scales, a.dx)
        rows.append({"variant": i, "cycles": c, "converged": ok, "wall_s": w, **scales})
        print(f"variant {i}: factors {min(scales.values()):.3f}-{max(scales.values()):.3f}, {c} cycles, "
              f"converged {ok}, {w:.1f} s")
    med = statistics.median(r["cycles"] for r in rows)
    print(f"median cycles to J < tolerance over {a.n} variants: {med:g} (issue 20: no worse than 7)")
    (folder / "random_variants.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
