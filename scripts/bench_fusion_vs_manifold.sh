#!/bin/bash
# Side by side: shellprint's union of a shell's pieces vs manifold3d on the same pieces,
# at about 200 k, 1 M and 2 M triangles in. The 200 k case is turritella as a user makes it
# for hp-mjf-color (30 pieces); nautilus without a profile keeps its full apex, whose first
# piece crosses itself at tolerances coarser than about 0.015 mm and is then not fused, so
# the larger cases are nautilus at 0.005 and 0.0024 mm (12 pieces).
# Usage: cargo build --release && scripts/bench_fusion_vs_manifold.sh (needs pip install trimesh numpy manifold3d)
# BIN=/other/shellprint times another build.
set -e
BIN="${BIN:-$(dirname "$0")/../target/release/shellprint}"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
uptime
run_case() { # name, then generate's arguments
  local name=$1 d=$work/pieces_$1
  shift
  for run in 1 2; do
    if [ $run = 1 ]; then export SHELLPRINT_FUSION_PIECES=$d; else unset SHELLPRINT_FUSION_PIECES; fi
    /usr/bin/time -f "TIME wall %e s user %U s peak %M KB" "$BIN" generate "$@" -o "$work/out.stl" --overwrite 2>&1 | grep -E "whorls (not )?fused|TIME"
  done
  unset SHELLPRINT_FUSION_PIECES
  python3 "$(dirname "$0")/bench_fusion_manifold.py" "$d" --runs 2
}
run_case turritella --preset turritella --profile hp-mjf-color
run_case nautilus-1m --preset nautilus --tolerance 0.005 --max-triangles 4000000
run_case nautilus-2m --preset nautilus --tolerance 0.0024 --max-triangles 4000000
uptime
