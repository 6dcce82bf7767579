#!/usr/bin/env bash
# Slices a shell painted onto 4 filaments (slic3rpe:mmu_segmentation) with
# PrusaSlicer's command line and a 4-extruder configuration
# (scripts/prusaslicer-4-extruders.ini), and asserts the G-code changes to
# every painted filament: T1, T2 and T3 (T0 is the first). A control: the
# same shell unpainted, sliced with the same configuration, has none of them
# (so the tool changes come from the paint, not from the configuration).
# Needs `prusa-slicer` (Debian: apt-get install prusa-slicer). About a minute.
# Usage: scripts/check_paint_prusaslicer.sh [FOLDER]   (default: a temporary folder)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v prusa-slicer >/dev/null || { echo "prusa-slicer not found (apt-get install prusa-slicer)" >&2; exit 2; }
cargo build --release --quiet
bin=target/release/shellprint
ini=scripts/prusaslicer-4-extruders.ini
out="${1:-$(mktemp -d)}"
mkdir -p "$out"
# A small, coarse conus with its own pattern (conus-striatus): 24 k triangles.
common=(--preset conus --size-mm 30 --tolerance 0.2 --overwrite)
"$bin" generate "${common[@]}" --filaments 4 --paint-for prusa -o "$out/painted.3mf" | tail -1
"$bin" generate "${common[@]}" --colour none -o "$out/plain.3mf" >/dev/null
fail=0
for name in painted plain; do
    if ! prusa-slicer --export-gcode --load "$ini" -o "$out/$name.gcode" "$out/$name.3mf" \
        >"$out/$name.log" 2>&1; then
        echo "FAIL: PrusaSlicer could not slice $name.3mf:" >&2
        grep -v '\[trace\]' "$out/$name.log" | tail -3 >&2
        exit 1
    fi
done
for t in T1 T2 T3; do
    n_painted=$(grep -c "^$t\b" "$out/painted.gcode" || true)
    n_plain=$(grep -c "^$t\b" "$out/plain.gcode" || true)
    if [ "$n_painted" -gt 0 ] && [ "$n_plain" -eq 0 ]; then
        echo "ok    $t: $n_painted tool changes in the painted G-code, none unpainted"
    else
        echo "FAIL  $t: $n_painted tool changes painted, $n_plain unpainted (want > 0 and 0)"
        fail=1
    fi
done
[ "$fail" -eq 0 ] && echo "$(prusa-slicer --help 2>/dev/null | grep -o 'PrusaSlicer-[^ ]*' | head -1): painted 3MF sliced with tool changes T1, T2, T3"
exit "$fail"
