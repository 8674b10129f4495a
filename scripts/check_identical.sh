#!/usr/bin/env bash
# Pure-speed changes must not change a byte of output. Runs two builds of the CLI on the same
# inputs and compares every output file with cmp (lines.json without its "timings_ms" block):
#   scripts/check_identical.sh OLD_BINARY NEW_BINARY WORKDIR [BIG_MESH...]
# Inputs: the generated parts (aligned, irregular, noise 0.1 and 0.3, 1 % outliers) and, when
# ../shared/data is there, fandisk, hammer, crank (duplicate faces, non-manifold edges) and four
# ABC models; each in the default mode and with --noisy, with --segment (regions.json), and the
# default mode with 1 thread as well as 2 (which must agree too). BIG_MESH files (e.g. fandisk
# subdivided 4x) run in the default mode only, without --segment. A lines.json that differs only
# in its "parameters" dump (a new parameter) is reported on one line, not as a difference.
set -uo pipefail
[ $# -ge 3 ] || { echo "usage: $0 OLD_BINARY NEW_BINARY WORKDIR [BIG_MESH...]" >&2; exit 2; }
old=$(realpath "$1"); new=$(realpath "$2"); work=$3; shift 3
data="$(dirname "$0")/../../shared/data"
mkdir -p "$work/in"
for p in cube rounded-box inflection revolved; do
  "$new" generate $p --tess aligned -o "$work/in/${p}_aligned.ply" >/dev/null
  "$new" generate $p --tess irregular -o "$work/in/${p}_irregular.ply" >/dev/null
  "$new" generate $p --tess irregular --noise 0.1 --seed 3 -o "$work/in/${p}_n01.ply" >/dev/null
  "$new" generate $p --tess irregular --noise 0.3 --seed 2 -o "$work/in/${p}_n03.ply" >/dev/null
  "$new" generate $p --tess aligned --outliers 0.01 --seed 4 -o "$work/in/${p}_out.ply" >/dev/null
done
if [ -d "$data" ]; then
  for f in fandisk.obj hammer.obj crank.off abc/00000691_b9f3563b403143dbb86ab2b8_trimesh_004.obj \
           abc/00006102_b6e075a7dd534de3be9c0300_trimesh_018.obj \
           abc/00000049_aa208c45e8734584a147f595_trimesh_000.obj \
           abc/00004493_1556f286354442d8967d28b7_trimesh_001.obj; do
    ln -sf "$(realpath "$data/$f")" "$work/in/"
  done
else
  echo "check_identical: $data not found: shared meshes skipped" >&2
fi

run() {  # BINARY OUTDIR INPUT ARGS...
  local bin=$1 out=$2 inp=$3 f
  shift 3
  mkdir -p "$out"
  "$bin" extract "$inp" -o "$out" -q "$@" 2>"$out/stderr" || echo "FAIL $bin $inp $*"
  for f in "$out"/*.lines.json; do sed -i '/"timings_ms": {/,/}/d' "$f"; done
}
for side in old new; do
  bin=$old; [ $side = new ] && bin=$new
  for f in "$work"/in/*; do
    b=$(basename "$f"); b=${b%.*}
    run "$bin" "$work/$side/$b/auto_t2" "$f" --segment --threads 2
    run "$bin" "$work/$side/$b/noisy_t2" "$f" --segment --noisy --threads 2
    run "$bin" "$work/$side/$b/auto_t1" "$f" --segment --threads 1
  done
  for f in "$@"; do
    b=$(basename "$f"); b=${b%.*}
    run "$bin" "$work/$side/big_$b/auto_t2" "$f" --threads 2
    run "$bin" "$work/$side/big_$b/auto_t1" "$f" --threads 1
  done
done

# Same but for lines.json's parameter dump (a parameter added or changed by the new binary):
# reported apart and not counted, so that only outputs that changed show as DIFF.
same_but_parameters() {
  case $1 in *.lines.json) ;; *) return 1 ;; esac
  cmp -s <(sed '/"parameters": {/,/}/d' "$work/old/$1") <(sed '/"parameters": {/,/}/d' "$work/new/$1")
}
n=0 bad=0 params=0
while IFS= read -r f; do
  n=$((n + 1))
  cmp -s "$work/old/$f" "$work/new/$f" && continue
  if same_but_parameters "$f"; then params=$((params + 1)); continue; fi
  echo "DIFF old/new $f"; bad=$((bad + 1))
done < <(cd "$work/old" && find . -type f ! -name stderr | sort)
[ $params -eq 0 ] || echo "check_identical: $params lines.json differ only in their parameter dump (not counted)"
while IFS= read -r f; do
  n=$((n + 1))
  cmp -s "$work/new/$f" "$work/new/${f/auto_t1/auto_t2}" || { echo "DIFF 1/2 threads $f"; bad=$((bad + 1)); }
done < <(cd "$work/new" && find . -path '*auto_t1/*' -type f ! -name stderr | sort)
echo "check_identical: $n comparisons, $bad differ"
[ $bad -eq 0 ]
