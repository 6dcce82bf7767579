#!/usr/bin/env bash
# Slices a preset shell's STL and checks the G-code with Printrun's gcoder
# (scripts/check_gcode.py): layer count, every move on the bed, extruded
# volume against what the profile implies. Installs gcoder, shapely and numpy
# from PyPI into a venv under target/ on first use.
# Usage: scripts/gcoder-check.sh [PRESET]   (default raup)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-raup}"
venv=target/ci-venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import printrun.gcoder, shapely, numpy' 2>/dev/null; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q --disable-pip-version-check 'numpy>=1.24' 'shapely>=2.0' pyserial
    # Printrun's GUI dependencies (wxPython, pyglet) are not needed by gcoder.
    "$venv/bin/pip" install -q --disable-pip-version-check --no-deps 'Printrun==2.2.0'
fi
bin=target/release/shellprint
[ -x "$bin" ] || cargo build --release
out=target/ci-gcoder
mkdir -p "$out"
# Made for the profile (wall, apex cut), so the STL passes its check and is
# sliced as a user would slice it.
"$bin" generate --preset "$preset" --profile fdm-pla-0.4 -o "$out/$preset.stl" --overwrite
"$bin" slice "$out/$preset.stl" --profile fdm-pla-0.4 -o "$out/$preset.gcode" --overwrite
"$venv/bin/python" scripts/check_gcode.py "$out/$preset.gcode" "$out/$preset.stl" \
    --layer-height 0.2 --perimeters 2 --top 5 --bottom 4 --infill 0.15 \
    --width 0.45 --first-width 0.5 --bed 250 210 210
