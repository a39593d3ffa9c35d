#!/usr/bin/env bash
# Side-by-side plane-cut timings: tessera (example cut_stl) vs trimesh and manifold3d on the
# same binary STL files (from ../shared/peers/gen_meshes.py).
# Usage: scripts/bench_peers.sh MESH_DIR [PYTHON]   (run from the repository root)
set -euo pipefail
dir=${1:?mesh dir}
py=${2:-.venv-peers/bin/python}
peers=$(dirname "$0")/../../../../shared/peers
cargo build --release -p tessera-cut --example cut_stl >/dev/null
bin=${CARGO_TARGET_DIR:-target}/release/examples/cut_stl
for mesh in "$dir"/*.stl; do
  for k in 1 9; do
    "$bin" "$mesh" --planes "$k" --repeat 5
    "$py" "$peers/cut_manifold.py" "$mesh" --planes "$k" | grep '^{'
    "$py" "$peers/cut_trimesh.py" "$mesh" --planes "$k" | grep '^{'
  done
done
# Curved cuts (issue 6): 3 concentric cylinders at matching chord tolerances (relative to the
# unit-radius generated meshes: 1e-3 is 0.05 mm on a 50 mm model, 1e-4 is 0.005 mm).
for mesh in "$dir"/sphere-1m.stl; do
  [ -f "$mesh" ] || continue
  for chord in 1e-3 1e-4; do
    for i in 1 2 3; do
      "$bin" "$mesh" --cylinders 3 --chord "$chord"
      "$py" "$peers/cut_manifold_cylinder.py" "$mesh" --cylinders 3 --chord "$chord" | grep '^{'
    done
  done
done
