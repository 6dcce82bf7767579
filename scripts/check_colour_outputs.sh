#!/usr/bin/env bash
# Writes every colour output of a few shells with shellprint, then checks
# them with programs that are not shellprint (lib3mf, trimesh, Pillow):
# scripts/check_colour_outputs.py. Needs `pip install lib3mf trimesh numpy pillow`.
# Usage: scripts/check_colour_outputs.sh [FOLDER]   (default: a temporary folder)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/shellprint
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
for name in conus lyria; do
    common=(--preset "$name" --tolerance 0.05 --overwrite)
    "$bin" generate "${common[@]}" -o "$out/$name.ply" >/dev/null
    "$bin" generate "${common[@]}" --colour vertex -o "$out/$name-vertex.3mf" >/dev/null
    "$bin" generate "${common[@]}" --colour texture -o "$out/$name-texture.3mf" >/dev/null
    "$bin" generate "${common[@]}" -o "$out/$name.wrl" >/dev/null
    "$bin" generate "${common[@]}" -o "$out/$name.obj" >/dev/null
    "$bin" generate "${common[@]}" --filaments 4 -o "$out/$name-paint.3mf" >/dev/null
    "$bin" generate "${common[@]}" --filaments 4 --paint-for both -o "$out/$name-paint-both.3mf" >/dev/null
done
python3 scripts/check_colour_outputs.py "$out"
