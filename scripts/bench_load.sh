#!/usr/bin/env bash
# Load benchmark beside the peers: our read + weld + report (criterion, in-process) and
# numpy-stl's plain read and trimesh's load with vertex merge, on the same binary STLs.
#
#   scripts/bench_load.sh [VENV]    (VENV: a venv with ../shared/peers/requirements.txt;
#                                    default .venv-peers, created if missing)
# Prints the medians; criterion's own report is in target/criterion/load/.
set -euo pipefail
cd "$(dirname "$0")/.."
PEERS=../shared/peers
VENV=${1:-.venv-peers}
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q -r "$PEERS/requirements.txt"
fi
cargo bench -p tessera-cli --bench load -- --noplot 2>&1 | grep -E "^load/|time:" | paste - - | sed 's/  */ /g'
for n in 1000000 4000000; do
  f=target/bench-data/sphere-$n.stl
  for run in 1 2 3; do
    "$VENV/bin/python" "$PEERS/load_numpystl.py" "$f" | tail -n 1
    "$VENV/bin/python" "$PEERS/load_trimesh.py" "$f" | tail -n 1
  done
done
