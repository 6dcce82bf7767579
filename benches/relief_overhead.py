#!/usr/bin/env python3
"""What relief adds to `generate` at the same triangle count (issue 12's goal).

Runs the relieved `hexaplex-radix` preset and its bare body
(`benches/specs/hexaplex-radix-bare.toml`) alternately, in pairs, so both see
the same load: a shared machine's noise moves both runs of a pair together,
and the median of the pairs' ratios is steadier than the ratio of two means
measured one after the other. The tolerances give about the same triangle
count (printed). Needs `cargo build --release` first (or SHELLPRINT_BIN, to
time another build).

    python3 benches/relief_overhead.py [pairs]
"""
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

BIN = os.environ.get("SHELLPRINT_BIN") or os.path.join(
    os.path.dirname(__file__), "..", "target", "release", "shellprint")
COMMON = ["--max-triangles", "4000000", "--exact-tolerance", "--overwrite"]
RELIEVED = ["generate", "--preset", "hexaplex-radix", "--tolerance", "0.03"]
BARE = ["generate", os.path.join(os.path.dirname(__file__), "specs", "hexaplex-radix-bare.toml"),
        "--tolerance", "0.0049"]


def run(args, out):
    start = time.perf_counter()
    done = subprocess.run([BIN, *args, *COMMON, "-o", out], capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"{' '.join(args)} failed: {done.stderr}")
    triangles = int(re.search(r"(\d+) triangles", done.stdout + done.stderr).group(1))
    return elapsed, triangles


def main():
    pairs = int(sys.argv[1]) if len(sys.argv) > 1 else 30
    with tempfile.TemporaryDirectory() as tmp:
        a_out, b_out = os.path.join(tmp, "relieved.stl"), os.path.join(tmp, "bare.stl")
        for _ in range(3):  # warm the page cache and the binary
            run(RELIEVED, a_out)
            run(BARE, b_out)
        relieved, bare, ratios = [], [], []
        for _ in range(pairs):
            (a, ta), (b, tb) = run(RELIEVED, a_out), run(BARE, b_out)
            relieved.append(a)
            bare.append(b)
            # Per triangle, so a small difference in count does not count.
            ratios.append((a / ta) / (b / tb))
    q = statistics.quantiles(ratios, n=4)
    print(f"relieved: {ta} triangles, median {statistics.median(relieved) * 1e3:.1f} ms")
    print(f"bare:     {tb} triangles, median {statistics.median(bare) * 1e3:.1f} ms")
    print(f"ratio per triangle over {pairs} pairs: median {statistics.median(ratios):.3f}, "
          f"quartiles {q[0]:.3f}-{q[2]:.3f}")


if __name__ == "__main__":
    main()
