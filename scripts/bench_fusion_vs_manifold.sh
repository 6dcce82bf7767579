#!/bin/bash
# Side by side: shellprint's union of nautilus's pieces vs manifold3d on the same pieces.
# Usage: cargo build --release && scripts/bench_fusion_vs_manifold.sh (needs pip install trimesh numpy manifold3d)
BIN="${BIN:-$(dirname "$0")/../target/release/shellprint}"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
uptime
for tol in 0.028 0.005 0.0024; do
  d=$work/pieces_$tol
  for run in 1 2; do
    if [ $run = 1 ]; then export SHELLPRINT_FUSION_PIECES=$d; else unset SHELLPRINT_FUSION_PIECES; fi
    /usr/bin/time -f "TIME wall %e s user %U s peak %M KB" "$BIN" generate --preset nautilus --tolerance $tol --max-triangles 4000000 -o "$work/nb.stl" --overwrite 2>&1 | grep -E "whorls fused|TIME"
  done
  unset SHELLPRINT_FUSION_PIECES
  python3 "$(dirname "$0")/bench_fusion_manifold.py" "$d" --runs 2
done
uptime
