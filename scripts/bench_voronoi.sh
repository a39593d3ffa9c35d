#!/usr/bin/env bash
# Voronoi segmentation side by side: tessera's one-pass cut (example voronoi_stl) and
# manifold3d clipping one cell at a time (scripts/voronoi_manifold.py), same mesh, same seeds.
#
#   scripts/bench_voronoi.sh [CELLS] [SIZES]   (run from anywhere; default 200 cells, 100k,1m)
#
# The peer's Python is $TESSERA_PEERS_PYTHON (as for the tests), else .venv-peers/bin/python
# (sh tools/interop/install.sh --peers). Meshes: ../shared/peers/gen_meshes.py torus-SIZE.stl
# into target/bench-data (generated when missing).
set -euo pipefail
cd "$(dirname "$0")/.."
cells=${1:-200}
sizes=${2:-100k,1m}
py=${TESSERA_PEERS_PYTHON:-.venv-peers/bin/python}
peers=../shared/peers
data=${CARGO_TARGET_DIR:-target}/bench-data
mkdir -p "$data"
cargo build --release -p tessera-cut --example voronoi_stl >/dev/null
bin=${CARGO_TARGET_DIR:-target}/release/examples/voronoi_stl
IFS=, read -ra list <<< "$sizes"
for s in "${list[@]}"; do
  mesh=$data/torus-$s.stl
  [ -f "$mesh" ] || "$py" "$peers/gen_meshes.py" "$data" --sizes "$s" --shapes torus >/dev/null
  seeds=$data/voronoi-seeds-$s-$cells.txt
  for run in 1 2; do
    "$bin" "$mesh" --cells "$cells" --seed 1 --write-seeds "$seeds"
    "$py" scripts/voronoi_manifold.py "$mesh" "$seeds"
  done
done
