#!/usr/bin/env bash
# Tessera Studio's drag-to-screen latency in headless Chromium, an older build of the page
# and this one interleaved in one run (web/tests/latency.mjs: every round drags the plane once
# in each page, so both see the same load). Both pages talk to the same `tessera serve`.
#
#   scripts/bench_studio_latency.sh [BEFORE_REV] [DEMO...]
#
# BEFORE_REV (a git revision, e.g. bde6643) builds that revision's web/ with vite (this
# checkout's node_modules) and serves it with `vite preview`, its API proxied to the server;
# '-' measures this build alone. DEMO defaults to 'vase?triangles=100000'
# 'vase?triangles=1000000'. ROUNDS (default 6) drags per page.
#
# Needs a built binary with the page (bash web/test.sh builds both) and Debian's chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
bin=target/release/tessera
[ -x "$bin" ] || { echo "bench_studio_latency.sh: build first: cargo build --release -p tessera-cli" >&2; exit 1; }
before=${1:--}
shift || true
models=("$@")
[ ${#models[@]} -gt 0 ] || models=('vase?triangles=100000' 'vase?triangles=1000000')
log=$(mktemp)
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$log" "$tmp"; }
trap cleanup EXIT
"$bin" serve --port 0 >"$log" 2>&1 &
pids+=($!)
url=
for _ in $(seq 1 100); do url=$(sed -n 's/^Tessera Studio: //p' "$log"); [ -n "$url" ] && break; sleep 0.1; done
[ -n "$url" ] || { cat "$log" >&2; exit 1; }
urls=("$url")
if [ "$before" != "-" ]; then
  git archive "$before" web | tar -x -C "$tmp"
  ln -s "$repo/web/node_modules" "$tmp/web/node_modules"
  (cd "$tmp/web" && node "$repo/web/node_modules/vite/bin/vite.js" build --logLevel error)
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  (cd "$tmp/web" && TESSERA_API="${url%/}" exec node "$repo/web/node_modules/vite/bin/vite.js" preview --host 127.0.0.1 --port "$port" --strictPort >"$tmp/preview.log" 2>&1) &
  pids+=($!)
  for _ in $(seq 1 100); do curl -sf "http://127.0.0.1:$port/" >/dev/null && break; sleep 0.1; done
  urls=("http://127.0.0.1:$port/" "$url")
  echo "# before: $before at ${urls[0]}; after: $(git rev-parse --short HEAD)$(git diff --quiet || echo +changes) at $url"
fi
echo "# $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg)"
for m in "${models[@]}"; do
  DEMO="$m" node web/tests/latency.mjs "${urls[@]}" | grep '^#'
done
