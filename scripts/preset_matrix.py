#!/usr/bin/env python3
"""Every shell preset x every built-in profile through `generate --profile`,
as the Markdown table in the README (issue 9).

    cargo build --release && python3 scripts/preset_matrix.py > /tmp/matrix.md
    python3 scripts/preset_matrix.py terebra oliva   # only these rows
    SHELLPRINT_BIN=/other/shellprint python3 scripts/preset_matrix.py   # another build

Each cell: PASS or FAIL, the wall used, the turn of the spire where the apex
was cut, triangles and the binary STL's size (when written), or why it failed.
"""

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

BIN = Path(
    os.environ.get("SHELLPRINT_BIN")
    or Path(__file__).resolve().parent.parent / "target" / "release" / "shellprint"
)
PROFILES = ["fdm-pla-0.4", "fdm-pla-0.4-mmu", "resin-msla", "hp-mjf-color", "sandstone-cjp"]


def names(kind_header: str) -> list[str]:
    out = subprocess.run([BIN, "presets"], capture_output=True, text=True, check=True).stdout
    block = out.split(kind_header, 1)[1].split("\n\n", 1)[0]
    return [line.split()[0] for line in block.strip().splitlines()[0:] if line.startswith("  ")]


def cell(preset: str, profile: str, out: Path) -> str:
    run = subprocess.run(
        [BIN, "generate", "--preset", preset, "--profile", profile, "-o", out, "--overwrite"],
        capture_output=True,
        text=True,
    )
    text = run.stdout + run.stderr
    wall = re.search(r"\(\d+(?:\.\d+)? mm, wall ([\d.]+) mm\)", text)
    apex = re.search(r"apex cut at turn ([\d.]+)", text)
    tris = re.search(r"mesh\s+(\d+) triangles", text)
    parts = ["PASS" if run.returncode == 0 else "FAIL"]
    if wall:
        parts.append(f"{float(wall.group(1)):.2f} mm")
    parts.append(f"apex {apex.group(1)}" if apex else "full apex")
    if tris:
        parts.append(f"{int(tris.group(1)) / 1000:.0f} k")
    if "whorls fused" in text:
        parts.append("fused")
    mb = re.search(r"binary STL ([\d.]+) MB", text)
    if run.returncode == 0 and mb:
        parts.append(f"{mb.group(1)} MB")
    elif run.returncode != 0:
        why = re.search(r"FAIL: (walls thinner than [\d.]+ mm).*?thinnest ([\d.]+) mm", text)
        pairs = re.search(r"(\d+) intersecting pairs", text)
        if why:
            parts.append(f"thinnest {why.group(2)} mm")
        if pairs:
            parts.append(f"{pairs.group(1)} crossing pairs")
        if not why and not pairs:
            first = (text.strip().splitlines() or ["?"])[-1]
            parts.append(first[:60])
    return " · ".join(parts)


def main() -> int:
    presets = names("Shell presets")
    if len(sys.argv) > 1:
        unknown = [p for p in sys.argv[1:] if p not in presets]
        if unknown:
            print(f"unknown preset(s): {', '.join(unknown)}", file=sys.stderr)
            return 2
        presets = sys.argv[1:]
    print("| preset | " + " | ".join(PROFILES) + " |")
    print("|---|" + "---|" * len(PROFILES))
    passed = 0
    with tempfile.TemporaryDirectory() as d:
        for p in presets:
            cells = [cell(p, prof, Path(d) / f"{p}.stl") for prof in PROFILES]
            passed += sum(c.startswith("PASS") for c in cells)
            print(f"| {p} | " + " | ".join(cells) + " |", flush=True)
    print(f"\n{passed} of {len(presets) * len(PROFILES)} pass.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
