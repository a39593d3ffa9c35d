#!/usr/bin/env bash
# Tessera Studio's viewer frame rate in headless Chromium (software GL), before and after
# the moving-view level of detail, side by side in one run: for each model and window size,
# web/tests/fps.mjs with `?lod=0&pdb=1` (the full mesh at full resolution while moving and a
# preserved drawing buffer: the viewer as it was) and with the defaults (a decimated proxy
# at half resolution while the camera moves). Prints one line per case. GL=swiftshader
# measures with SwiftShader compositing (no read-back of each frame, see web/tests/latency.mjs).
#
#   scripts/bench_studio_fps.sh [DEMO...]   (default: 'vase?triangles=100000' 'vase?triangles=1000000')
#
# Needs a built binary with the page (bash web/test.sh builds both) and Debian's chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release/tessera
[ -x "$bin" ] || { echo "bench_studio_fps.sh: build first: cargo build --release -p tessera-cli" >&2; exit 1; }
log=$(mktemp)
"$bin" serve --port 0 >"$log" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null || true; rm -f "$log"' EXIT
url=
for _ in $(seq 1 100); do url=$(sed -n 's/^Tessera Studio: //p' "$log"); [ -n "$url" ] && break; sleep 0.1; done
[ -n "$url" ] || { cat "$log" >&2; exit 1; }
models=("$@")
[ ${#models[@]} -gt 0 ] || models=('vase?triangles=100000' 'vase?triangles=1000000')
echo "# $(date -u +%FT%TZ) commit $(git rev-parse --short HEAD) load $(cut -d' ' -f1-3 /proc/loadavg) GL=${GL:-disable-gpu}"
for m in "${models[@]}"; do
  for size in 1400x900 780x500; do
    for q in '?lod=0&pdb=1' ''; do
      out=$(W=${size%x*} H=${size#*x} node web/tests/fps.mjs "$url$q" "$m" 2>&1)
      mv=$(sed -n 's/^moving fps \([0-9.]*\).*/\1/p' <<<"$out")
      st=$(sed -n 's/^still fps \([0-9.]*\).*/\1/p' <<<"$out")
      cv=$(sed -n 's/.*canvas (still) \([0-9x]*\).*/\1/p' <<<"$out")
      px=$(sed -n 's/.*\(proxy [0-9]* of [0-9]* triangles, built in [0-9]* ms\).*/\1/p' <<<"$out")
      echo "$m window $size canvas $cv ${q:-default}: moving $mv fps, still $st fps ${px:+($px)}"
    done
  done
done
