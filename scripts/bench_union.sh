#!/usr/bin/env bash
# Self-union and repair costs beside manifold3d, on clean and dirty meshes.
#
#   scripts/bench_union.sh [PEERS_PYTHON] [TRIANGLES...]   (default: .venv-peers/bin/python,
#                                                           100000 1000000)
#   TESSERA_BENCH_BASE=/path/to/older/bench_union runs that build too, right after ours.
# Our side (crates/tessera-union/examples/bench_union.rs, release): best of three for load
# (read + exact weld), repair, the intersection test alone (what a clean mesh pays) and the
# union. The dirty mesh is a UV sphere with a small sphere poking into it (a few hundred to a
# few thousand crossing pairs); manifold3d unions the same two shells given separately
# (scripts/union_manifold.py: the boolean alone, best of three).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${1:-.venv-peers/bin/python}
shift || true
SIZES=${*:-100000 1000000}
OUT=target/bench-data
cargo build -q --release -p tessera-union --example bench_union
echo "== tessera (machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg))"
./target/release/examples/bench_union "$OUT" $SIZES
# side by side with an older build of the same example (e.g. the commit before a change,
# built from `git archive` into a scratch folder), on the same files, right after
if [ -n "${TESSERA_BENCH_BASE:-}" ]; then
  echo "== base: $TESSERA_BENCH_BASE (load average $(cut -d' ' -f1-3 /proc/loadavg))"
  "$TESSERA_BENCH_BASE" "$OUT" $SIZES
fi
echo "(load average after: $(cut -d' ' -f1-3 /proc/loadavg))"
if [ -x "$PY" ] && "$PY" -c "import manifold3d" 2>/dev/null; then
  echo "== manifold3d union of the separated shells (boolean only)"
  for n in $SIZES; do
    echo "dirty-$n $("$PY" scripts/union_manifold.py "$OUT/union-clean-$n.stl" "$OUT/union-poke-$n.stl" --repeat 3)"
  done
else
  echo "(no manifold3d at $PY: sh tools/interop/install.sh --peers)"
fi
