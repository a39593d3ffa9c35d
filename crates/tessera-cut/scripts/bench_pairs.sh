#!/usr/bin/env bash
# Tightly interleaved pairs for a machine whose speed drifts: one tessera cut_stl median of 5,
# then one peer cut (its in-process `t.cut`), N times, with the ratio of each pair.
# Usage: crates/tessera-cut/scripts/bench_pairs.sh MESH.stl [PLANES] [N] [PEER] [PYTHON]
#   PEER: cut_trimesh (default) or cut_manifold (../shared/peers/PEER.py)
# Run from the repository root.
set -euo pipefail
m=${1:?mesh}; k=${2:-1}; n=${3:-6}; peer=${4:-cut_trimesh}
py=${5:-.venv-peers/bin/python}
peers=$(dirname "$0")/../../../../shared/peers
cargo build --release -p tessera-cut --example cut_stl >/dev/null
bin=${CARGO_TARGET_DIR:-target}/release/examples/cut_stl
for i in $(seq 1 "$n"); do
  a=$("$bin" "$m" --planes "$k" --repeat 5 | python3 -c "import json,sys; print(json.loads(sys.stdin.read())['t']['cut_median'])")
  b=$("$py" "$peers/$peer.py" "$m" --planes "$k" | grep '^{' | python3 -c "import json,sys; print(json.loads(sys.stdin.read())['t']['cut'])")
  python3 -c "print('pair %d: tessera %.4f s, %s %.4f s, ratio %.1fx' % ($i, $a, '$peer', $b, $b / $a))"
done
