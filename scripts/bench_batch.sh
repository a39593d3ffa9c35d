#!/usr/bin/env bash
# Batch throughput: N variants of the demo vase (examples/batch/vase.toml: cut in 3–8 bands,
# painted with one of ten palettes, written as 3MF + summary.json, no previews), run by
# `tessera batch` under /usr/bin/time -v. Prints variants per second and the peak RSS.
#
#   scripts/bench_batch.sh [N=1000] [JOBS=2] [SEGMENTS=128]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
N=${1:-1000}
JOBS=${2:-2}
SEG=${3:-128}
TESSERA=${TESSERA:-$ROOT/target/release/tessera}
OUT=${OUT:-$ROOT/examples/out/bench-batch}
rm -rf "$OUT"
mkdir -p "$OUT"
python3 - "$N" "$SEG" >"$OUT/variants.csv" <<'PY'
import sys
n, seg = int(sys.argv[1]), sys.argv[2]
pal = ["bauhaus", "earth", "ocean", "pastel", "rainbow", "mono", "filament-basic",
       "red|#1b3a6b|gold", "#1b4f5a|#e0c9a6|#a4471f", "navy|white|red"]
print("name,segments,bands,paint.palette")
for i in range(n):
    print(f"v{i:05d},{seg},{3 + (i * 7) % 6},{pal[(i * 3) % len(pal)]}")
PY
/usr/bin/time -v "$TESSERA" batch "$ROOT/examples/batch/vase.toml" "$OUT/variants.csv" \
    -o "$OUT/run" --jobs "$JOBS" --no-preview --quiet 2>"$OUT/time.txt"
wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$OUT/time.txt")
secs=$(echo "$wall" | awk -F: '{ if (NF == 3) print $1*3600 + $2*60 + $3; else print $1*60 + $2 }')
rss=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$OUT/time.txt")
user=$(awk -F': ' '/User time/ {print $2}' "$OUT/time.txt")
sys=$(awk -F': ' '/System time/ {print $2}' "$OUT/time.txt")
ok=$(grep -c '"status":"ok"' "$OUT/run/manifest.jsonl")
awk -v n="$N" -v ok="$ok" -v s="$secs" -v rss="$rss" -v u="$user" -v sy="$sys" -v j="$JOBS" -v seg="$SEG" 'BEGIN {
    printf "%d variants (%d ok), segments=%s, --jobs %d: %.1f s wall, %.1f s user + %.1f s sys, %.1f variants/s, peak RSS %.1f MB, load %s\n",
        n, ok, seg, j, s, u, sy, n / s, rss / 1024, "'"$(cut -d' ' -f1-3 /proc/loadavg)"'" }'
