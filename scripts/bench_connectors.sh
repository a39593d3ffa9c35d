#!/usr/bin/env bash
# Connectors' cost beside the plain cut, in one run: ten slabs of a ~1M-triangle demo model
# cut with and without automatic dowels (medians of RUNS, default 3).
#
#   scripts/bench_connectors.sh [MODEL] [RUNS]    (MODEL: a demo spelling,
#                                                  default 'totem?triangles=1000000')
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run -q --release -p tessera-connect --example bench_connect -- "${1:-totem?triangles=1000000}" "${2:-3}"
