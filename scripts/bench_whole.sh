#!/usr/bin/env bash
# Whole-process speed beside manifold3d, in interleaved pairs: each round runs the tessera
# command and then the peer's one-job script on the same 1M-triangle sphere, so both see the
# same machine load; the ratio of each pair is reported, then the median over the rounds.
#
#   scripts/bench_whole.sh [ROUNDS] [MESH]
#
# ROUNDS: pairs per job (default 5). MESH: a closed binary STL (default
# target/bench-data/sphere-1m.stl, generated with ../shared/peers/gen_meshes.py).
# Needs manifold3d in .venv-peers (sh tools/interop/install.sh --peers) or TESSERA_PEERS_PY,
# and builds target/release/tessera if it is missing. Jobs (the issue's table):
#   plane1   one plane, no previews        tessera cut --plane ... --no-preview -o DIR
#   slabs10  10 slabs, previews on         tessera cut --slabs z:10 -o DIR
#   slabs10n 10 slabs, no previews         tessera cut --slabs z:10 --no-preview -o DIR
# against cut_manifold.py --planes 1 / --planes 9 --out DIR (read, weld, build, split, write
# STL). Both write one binary STL per piece. Wall time from /usr/bin/time, whole process.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-5}
MESH=${2:-target/bench-data/sphere-1m.stl}
PEERS=../shared/peers
PY=${TESSERA_PEERS_PY:-.venv-peers/bin/python}
TESSERA=${TESSERA:-target/release/tessera}
[ -x "$PY" ] || { echo "bench_whole: no manifold3d python at $PY (sh tools/interop/install.sh --peers)" >&2; exit 2; }
[ -x "$TESSERA" ] || cargo build --release -p tessera-cli
if [ ! -f "$MESH" ]; then
  "$PY" "$PEERS/gen_meshes.py" "$(dirname "$MESH")" --sizes 1m --shapes sphere >/dev/null
fi
WORK=$(mktemp -d); trap 'rm -rf "$WORK"' EXIT

# The plane the peer uses for --planes 1 (mid-height, shifted by 0.00123 of the height).
ZPLANE=$("$PY" - "$MESH" <<'PYEOF'
import sys, numpy as np
sys.path.insert(0, "../shared/peers")
from _common import read_stl_binary
t = read_stl_binary(sys.argv[1]).reshape(-1, 3)
lo, hi = float(t[:, 2].min()), float(t[:, 2].max())
print(repr(lo + (hi - lo) * (0.5 + 0.00123)))
PYEOF
)

wall() { # prints the wall seconds of the command
  local t=$WORK/time
  /usr/bin/time -f "%e" -o "$t" "$@" >/dev/null 2>"$WORK/err" || { cat "$WORK/err" >&2; return 1; }
  cat "$t"
}

echo "# $(date -u +%FT%TZ) commit $(git rev-parse --short HEAD) load $(cut -d' ' -f1-3 /proc/loadavg) mesh $MESH"
printf "%-9s %5s %9s %9s %7s\n" job round tessera manifold ratio
for job in plane1 slabs10 slabs10n; do
  case $job in
    plane1) targs=(--plane "0,0,$ZPLANE:0,0,1" --no-preview); planes=1 ;;
    slabs10) targs=(--slabs z:10); planes=9 ;;
    slabs10n) targs=(--slabs z:10 --no-preview); planes=9 ;;
  esac
  ratios=()
  for r in $(seq 1 "$ROUNDS"); do
    rm -rf "$WORK/t" "$WORK/m"
    t=$(wall "$TESSERA" cut "$MESH" "${targs[@]}" -o "$WORK/t" --quiet)
    m=$(wall "$PY" "$PEERS/cut_manifold.py" "$MESH" --planes "$planes" --out "$WORK/m")
    ratio=$(awk -v a="$m" -v b="$t" 'BEGIN { printf "%.2f", a / b }')
    ratios+=("$ratio")
    printf "%-9s %5s %9s %9s %7s\n" "$job" "$r" "$t" "$m" "$ratio"
  done
  printf "%-9s median ratio %s\n" "$job" "$(printf "%s\n" "${ratios[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')"
done
