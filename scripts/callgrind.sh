#!/usr/bin/env bash
# Instructions per collision of the engine, counted by callgrind over exactly the timed stretch
# of `granclust bench` (the function `granclust::bench::timed_stretch`; set-up and warm-up are
# not counted), for every standard case whose name matches. Instruction counts do not depend on
# the machine's speed or load: they are the number to compare across changes and machines.
#
# Usage: scripts/callgrind.sh [ONLY] [SCALE] [TOP]
#   ONLY   cases whose name contains this text (default: every case but N = 1e5, which takes
#          long under valgrind)
#   SCALE  `granclust bench --scale` (default 0.02: 4·10⁵ timed collisions at N = 10⁴)
#   TOP    also print the TOP most expensive functions per collision (default 0)
#   GRANCLUST  the binary (default: target/release/granclust, built first)
#   GRANCLUST_LOOP=portable  count the portable build of the event loop where the processor
#              would run its AVX2 build (the table says which build ran)
#   CACHE=1    also simulate the caches (last level 1 MiB, 16-way, 64-byte lines: an L2 of
#              1 MiB per core) and the branch predictor, and add their counts per collision:
#              L1 data misses (reads and writes), last-level misses, conditional branches and
#              mispredicted ones (callgrind's `--cache-sim=yes --branch-sim=yes`)
# Needs valgrind (Debian: valgrind). Prints a Markdown table.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
only=${1:-}
scale=${2:-0.02}
top=${3:-0}
command -v valgrind >/dev/null || { echo "callgrind.sh: valgrind not found (Debian: apt-get install valgrind)" >&2; exit 2; }
if [ -z "${GRANCLUST:-}" ]; then
    cargo build --release --quiet --manifest-path "$here/Cargo.toml"
    GRANCLUST=$here/target/release/granclust
fi
work=$(mktemp -d -t granclust-callgrind-XXXXXX)
trap 'rm -rf "$work"' EXIT
mapfile -t cases < <("$GRANCLUST" bench --list)
sim=()
if [ "${CACHE:-0}" = 1 ]; then
    sim=(--cache-sim=yes --branch-sim=yes --LL=1048576,16,64)
    echo "| case | loop build | timed collisions | events | instructions | instructions per collision | L1 data misses | last-level misses | conditional branches | mispredicted |"
    echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
else
    echo "| case | loop build | timed collisions | events | instructions | instructions per collision |"
    echo "| --- | --- | --- | --- | --- | --- |"
fi
for c in "${cases[@]}"; do
    if [ -n "$only" ]; then [[ $c == *"$only"* ]] || continue; else [[ $c == *N=1e5* ]] && continue; fi
    out=$work/cg.out
    valgrind --tool=callgrind "${sim[@]}" --callgrind-out-file="$out" --collect-atstart=no \
        --toggle-collect='*timed_stretch*' "$GRANCLUST" bench --only "$c" --scale "$scale" \
        --out "$work/r.json" >/dev/null 2>"$work/vg.log" || { cat "$work/vg.log" >&2; exit 1; }
    # The totals line of callgrind_annotate, by event name (Ir, and with CACHE=1 also D1mr,
    # D1mw, DLmr, DLmw, ILmr, Bc, Bcm, ...).
    totals=$(callgrind_annotate "$out" 2>/dev/null | awk '
        /^Events shown:/ { for (i = 3; i <= NF; i++) name[i - 2] = $i }
        /PROGRAM TOTALS/ { for (i = 1; i < NF; i++) { v = $i; gsub(",", "", v); if (v ~ /^[0-9]+$/) { k++; printf "%s=%s ", name[k], v } } }')
    ir=$(tr ' ' '\n' <<<"$totals" | awk -F= '$1 == "Ir" { print $2 }')
    read -r col ev isa < <(python3 -c "import json,sys; r=json.load(open(sys.argv[1]))[0]; e=r['events']; print(e['pair_collisions'], sum(e.values()) + r['list_rebuilds'], r['loop_isa'])" "$work/r.json")
    if [ ${#sim[@]} -gt 0 ]; then
        python3 - "$c" "$isa" "$col" "$ev" "$totals" <<'PY'
import sys
case, isa, col, ev, totals = sys.argv[1:]
t = {k: int(v) for k, v in (kv.split("=") for kv in totals.split())}
col = int(col)
per = lambda *ks: sum(t.get(k, 0) for k in ks) / col
print(f"| {case} | {isa} | {col} | {ev} | {t['Ir']} | {t['Ir'] / col:.0f} | {per('D1mr', 'D1mw'):.1f} "
      f"| {per('DLmr', 'DLmw'):.1f} | {per('Bc'):.1f} | {per('Bcm'):.1f} |")
PY
    else
        printf '| %s | %s | %s | %s | %s | %.0f |\n' "$c" "$isa" "$col" "$ev" "$ir" "$(python3 -c "print($ir / $col)")"
    fi
    if [ "$top" -gt 0 ]; then
        callgrind_annotate "$out" 2>/dev/null | awk -v col="$col" -v top="$top" '
            /file:function/ { on = 1; next }
            on && NF >= 3 && n < top { gsub(",", "", $1); f = $0; sub(/^[^?]*\?\?\?:/, "", f); sub(/ \[.*$/, "", f);
                printf "|   %s | | | | | %.0f |\n", f, $1 / col; n++ }'
    fi
done
