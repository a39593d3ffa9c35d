#!/usr/bin/env bash
# Tessera Studio's browser end-to-end test, from a clean checkout:
# installs the front end's packages by lockfile, builds the page and the binary (which embeds
# it), starts `tessera serve` on a free port, runs tests/e2e.mjs in headless Chromium
# (playwright-core driving Debian's /usr/bin/chromium), stops the server. Non-zero on failure.
# Screenshots go to docs/screenshots/ (SCREENSHOT_DIR to change).
set -euo pipefail
cd "$(dirname "$0")"
repo=$(cd .. && pwd)
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$CHROMIUM" ]; then
  echo "web/test.sh: needs Chromium at $CHROMIUM (Debian: apt-get install -y chromium)" >&2
  exit 1
fi
npm ci --no-audit --no-fund
npm run build
(cd "$repo" && cargo build --release -p tessera-cli)
bin="$repo/target/release/tessera"
log=$(mktemp)
"$bin" serve --port 0 >"$log" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -f "$log"' EXIT
url=
for _ in $(seq 1 200); do
  url=$(sed -n 's/^Tessera Studio: //p' "$log")
  [ -n "$url" ] && break
  sleep 0.1
done
if [ -z "$url" ]; then
  echo "web/test.sh: the server did not start:" >&2
  cat "$log" >&2
  exit 1
fi
echo "web/test.sh: testing $url"
CHROMIUM="$CHROMIUM" STUDIO_URL="$url" TESSERA_BIN="$bin" node tests/e2e.mjs
