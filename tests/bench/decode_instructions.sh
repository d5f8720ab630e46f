#!/usr/bin/env bash
# Decoder cost in counts that do not depend on the machine's load: instructions
# and mispredicted conditional branches of `isc validate` (read, decode every
# surface, polygonize), per decoded vertex, under valgrind's cachegrind with
# its branch simulator. On a shared machine CPU times of one build against the
# next vary by 10 % and more from run to run; these counts are the same on
# every run, so they show whether a change to the decoder made it do less.
# (Simulated mispredictions are a model, not the hardware's; read them as a
# trend.)
#
# usage: tests/bench/decode_instructions.sh [ISC_BINARY [VOLUME ISO]]
#   defaults: build/bin/isc, ch2 of Debian's mricron-data at 30 (the skin)
# Needs valgrind (apt). Prints one line per codec at m = 4 and m = 8, and at
# m = 8 also codec 2 with the t-values by prediction (--no-voxel-values): the
# default context file of an 8-bit volume at m = 8 holds voxel values (§6.4.8).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
isc="${1:-$root/build/bin/isc}"
volume="${2:-/usr/share/mricron/templates/ch2.nii.gz}"
iso="${3:-30}"
command -v valgrind >/dev/null || { echo "decode_instructions.sh: valgrind is not installed (apt-get install valgrind)" >&2; exit 2; }
[ -x "$isc" ] || { echo "decode_instructions.sh: $isc is not built (cmake --build build --target isc_cli)" >&2; exit 2; }
[ -r "$volume" ] || { echo "decode_instructions.sh: $volume not found" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
printf "%-17s %2s %10s %14s %10s %12s %10s\n" codec m vertices instructions per_vertex mispredicts per_vertex
for m in 4 8; do
  variants="deflate context"
  [ "$m" = 8 ] && variants="deflate context context-predicted"
  for codec in $variants; do
    f="$work/s_${codec}_$m.isc"
    if [ "$codec" = context-predicted ]; then
      "$isc" encode "$volume" --iso "$iso" --tbits "$m" --codec context --no-voxel-values -o "$f" >/dev/null
    else
      "$isc" encode "$volume" --iso "$iso" --tbits "$m" --codec "$codec" -o "$f" >/dev/null
    fi
    v=$("$isc" info "$f" --json | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["surfaces"][0]["vertices"])')
    valgrind --tool=cachegrind --cache-sim=no --branch-sim=yes --cachegrind-out-file="$work/cg.out" \
      "$isc" validate "$f" >/dev/null 2>"$work/cg.err"
    ir=$(sed -n 's/.*I *refs: *\([0-9,]*\).*/\1/p' "$work/cg.err" | tr -d ,)
    bm=$(sed -n 's/.*Mispredicts: *\([0-9,]*\).*/\1/p' "$work/cg.err" | head -1 | tr -d ,)
    awk -v c="$codec" -v m="$m" -v v="$v" -v ir="$ir" -v bm="$bm" \
      'BEGIN {printf "%-17s %2d %10d %14d %10.0f %12d %10.2f\n", c, m, v, ir, ir / v, bm, bm / v}'
  done
done
