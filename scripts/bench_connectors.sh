#!/usr/bin/env bash
# Connectors' cost beside the plain cut, side by side, in interleaved pairs:
#
#   1. the CLI end to end: `tessera cut MODEL --slabs z:10 --no-preview` without and with
#      `--connectors dowel`, PAIRS times each, alternating (so a change in the machine's load
#      hits both alike); wall time and CPU time (user + system) per run, medians and ratios;
#   2. the cut alone against cut + connect in one process (the `bench_connect` example:
#      the library calls only, no reading or writing).
#
#   scripts/bench_connectors.sh [MODEL] [PAIRS] [SET...]
#
# SET: the cutting set's options (default `--slabs z:10`), e.g. `--shells cylinder:z:3` for
# curved caps (the library part runs the same set).
# MODEL: a mesh file or a demo spelling (default 'demo:sphere?triangles=1000000&scale=2', a
# 100 mm sphere of about 1M triangles); PAIRS default 5. Outputs go to a temporary folder that
# is removed afterwards. Needs GNU time (/usr/bin/time) for the CPU times.
set -euo pipefail
cd "$(dirname "$0")/.."
model="${1:-demo:sphere?triangles=1000000&scale=2}"
pairs="${2:-5}"
shift $(($# < 2 ? $# : 2))
if [ $# -gt 0 ]; then set_args=("$@"); else set_args=(--slabs z:10); fi
cargo build -q --release -p tessera-cli
cargo build -q --release -p tessera-connect --example bench_connect
bin=target/release/tessera
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# one run: prints "wall cpu" (seconds)
run() {
    local out="$tmp/out-$1"
    shift
    rm -rf "$out"
    /usr/bin/time -f "%e %U %S" -o "$tmp/time" "$bin" cut "$model" "${set_args[@]}" --no-preview -q -o "$out" "$@"
    awk '{ printf "%s %.2f\n", $1, $2 + $3 }' "$tmp/time"
}

echo "model $model, ${set_args[*]}, $pairs interleaved pairs (without / with --connectors dowel)"
printf '%-5s %-22s %-22s\n' pair "without: wall cpu (s)" "with: wall cpu (s)"
: >"$tmp/plain"
: >"$tmp/dowel"
for i in $(seq 1 "$pairs"); do
    a=$(run plain)
    b=$(run dowel --connectors dowel)
    echo "$a" >>"$tmp/plain"
    echo "$b" >>"$tmp/dowel"
    printf '%-5s %-22s %-22s\n' "$i" "$a" "$b"
done
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
wa=$(cut -d' ' -f1 "$tmp/plain" | median)
wb=$(cut -d' ' -f1 "$tmp/dowel" | median)
ca=$(cut -d' ' -f2 "$tmp/plain" | median)
cb=$(cut -d' ' -f2 "$tmp/dowel" | median)
placed=$(grep -o '"index"' "$tmp/out-dowel/summary.json" | wc -l || true)
echo "medians: without $wa s wall, $ca s CPU; with $wb s wall, $cb s CPU ($placed connectors)"
awk -v a="$wa" -v b="$wb" -v c="$ca" -v d="$cb" \
    'BEGIN { printf "CLI ratio (with / without): wall %.3f, CPU %.3f\n", b / a, d / c }'
echo
echo "library only (cut, then cut + connect, in one process):"
demo="${model#demo:}"
if [ "$demo" != "$model" ]; then
    lib_set="${set_args[0]#--}:${set_args[1]:-}"
    target/release/examples/bench_connect "$demo" "$pairs" "$lib_set"
else
    echo "  (bench_connect takes demo models only; skipped for a file)"
fi
