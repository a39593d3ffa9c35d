#!/usr/bin/env bash
# compare_outputs.sh OLD_TESSERA NEW_TESSERA [CORPUS_DIR]
# Runs the same jobs with two tessera binaries (e.g. before and after a refactor) and
# compares every output file byte for byte (summary.json included). Exit 1 on any difference.
# Jobs: the example recipes, cut/repair over the corpus files (default ../shared/corpus), and
# every 3MF under CORPUS/3mf read (info --json, whose stdout is compared too, and repair).
set -uo pipefail
old=$1; new=$2; corpus=${3:-../shared/corpus}
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cd "$(dirname "$0")/.."
fail=0; n=0
job() { # NAME ARGS... ; {OUT} in ARGS is replaced by the job's output path; a NAME starting
        # with "out-" compares the job's stdout too
  local name=$1; shift
  for side in old new; do
    local bin=$old; [ $side = new ] && bin=$new
    local out="$work/$side/$name"; mkdir -p "$out"
    local args=("${@//\{OUT\}/$out}")
    "$bin" --quiet "${args[@]}" >"$work/$side/$name.stdout" 2>"$work/$side/$name.stderr"
    echo $? >"$work/$side/$name.rc"
    case $name in out-*) cp "$work/$side/$name.stdout" "$out/stdout.txt" ;; esac
  done
  n=$((n + 1))
  if ! diff -r -q "$work/old/$name" "$work/new/$name" >/dev/null 2>&1; then
    echo "DIFFERENT files: $name"; diff -r -q "$work/old/$name" "$work/new/$name" | head -5; fail=1
  elif ! cmp -s "$work/old/$name.rc" "$work/new/$name.rc"; then
    echo "DIFFERENT exit code: $name ($(cat "$work/old/$name.rc") vs $(cat "$work/new/$name.rc"))"
    tail -2 "$work/new/$name.stderr"; fail=1
  fi
}
for r in examples/*.toml; do
  b=$(basename "$r" .toml)
  job "run-$b" run "$r" -o "{OUT}/out.3mf"
done
for f in "$corpus"/*.stl "$corpus"/*.STL "$corpus"/*.obj "$corpus"/*.off "$corpus"/*.ply; do
  [ -f "$f" ] || continue
  b=$(basename "$f")
  job "cut-slabs-$b" cut "$f" --slabs z:3 --allow-open --no-preview -o "{OUT}"
  job "cut-radial-$b" cut "$f" --radial z:3 --palette bauhaus --allow-open --no-preview -o "{OUT}/p.3mf"
  job "repair-$b" repair "$f" -o "{OUT}/r.stl"
done
if [ -d "$corpus/3mf" ]; then
  while IFS= read -r f; do
    b=$(echo "${f#"$corpus"/3mf/}" | tr '/ ' '__')
    job "out-info-$b" info --json "$f"
    job "repair-3mf-$b" repair "$f" -o "{OUT}/r.stl"
  done < <(find "$corpus/3mf" -name '*.3mf' | sort)
fi
echo "$n jobs compared; $([ $fail = 0 ] && echo 'all identical' || echo 'DIFFERENCES above')"
exit $fail
