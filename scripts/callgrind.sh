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
echo "| case | loop build | timed collisions | events | instructions | instructions per collision |"
echo "| --- | --- | --- | --- | --- | --- |"
for c in "${cases[@]}"; do
    if [ -n "$only" ]; then [[ $c == *"$only"* ]] || continue; else [[ $c == *N=1e5* ]] && continue; fi
    out=$work/cg.out
    valgrind --tool=callgrind --callgrind-out-file="$out" --collect-atstart=no \
        --toggle-collect='*timed_stretch*' "$GRANCLUST" bench --only "$c" --scale "$scale" \
        --out "$work/r.json" >/dev/null 2>"$work/vg.log" || { cat "$work/vg.log" >&2; exit 1; }
    ir=$(callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ { gsub(",", "", $1); print $1 }')
    read -r col ev isa < <(python3 -c "import json,sys; r=json.load(open(sys.argv[1]))[0]; e=r['events']; print(e['pair_collisions'], sum(e.values()) + r['list_rebuilds'], r['loop_isa'])" "$work/r.json")
    printf '| %s | %s | %s | %s | %s | %.0f |\n' "$c" "$isa" "$col" "$ev" "$ir" "$(python3 -c "print($ir / $col)")"
    if [ "$top" -gt 0 ]; then
        callgrind_annotate "$out" 2>/dev/null | awk -v col="$col" -v top="$top" '
            /file:function/ { on = 1; next }
            on && NF >= 3 && n < top { gsub(",", "", $1); f = $0; sub(/^[^?]*\?\?\?:/, "", f); sub(/ \[.*$/, "", f);
                printf "|   %s | | | | | %.0f |\n", f, $1 / col; n++ }'
    fi
done
