#!/usr/bin/env bash
# granclust's engine side by side with Smallenburg's event-driven MD ("Single", F. Smallenburg,
# Eur. Phys. J. E 45, 22 (2022), https://github.com/FSmallenburg/EDMD), on the same systems:
# the periodic cases of `granclust bench` (elastic disks, same N, same area fraction, same
# starting positions, kT = 1, the same warm-up and at least 2·10⁷ timed collisions), run
# interleaved, K rounds, medians reported. The peer is a 3D hard-sphere code; it runs them
# quasi-2D (every centre at z = 0.5, vz = 0, a slab 6 d high), so its spheres collide as disks.
#
# The peer is built here from its own public source, patched only in its compile-time settings
# (thermostat off, run length, input file, vz = 0, kT = 1 for two degrees of freedom); none of
# its code enters granclust.
#
# Usage: scripts/bench-compare.sh EDMD [K] [ONLY]
#   EDMD  a checkout of FSmallenburg/EDMD, or its bare git directory
#   K     rounds per case (default 3)
#   ONLY  only the cases whose name contains this text (default: every periodic case)
# Prints a Markdown table: median collisions/s of each code, their ratio, and the collision
# rate per disk and per unit √T of each (the same physics when they agree within 0.5 %).
set -euo pipefail

edmd=${1:?usage: scripts/bench-compare.sh EDMD [K] [ONLY]}
rounds=${2:-3}
only=${3:-periodic}
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d -t granclust-compare-XXXXXX)
trap 'rm -rf "$work"' EXIT

peer_file() { # the peer's Single/<name>, from a checkout or a git directory
    if [[ -f "$edmd/Single/$1" ]]; then
        cat "$edmd/Single/$1"
    else
        git --git-dir="$edmd" show "HEAD:Single/$1"
    fi
}
now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.12g\", $* }"; }
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

echo "building granclust (release) ..." >&2
cargo build --release --quiet --manifest-path "$here/Cargo.toml"
gc="$here/target/release/granclust"
mkdir -p "$work/src"
for f in mdSingle.c mdSingle.h mt19937ar.c; do peer_file "$f" >"$work/src/$f"; done
"$gc" bench --only "$only" --peer-config "$work/cfg" >"$work/cases.tsv"

# build_peer CONFIG MAXTIME OUT: the peer with its settings for one run, its own flags.
build_peer() {
    sed -e 's|^double maxtime = [^;]*;|double maxtime = '"$2"';|' \
        -e 's|^int initialconfig = [^;]*;|int initialconfig = 0;|' \
        -e 's|^char inputfilename\[100\] = "[^"]*";|char inputfilename[100] = "'"$1"'";|' \
        -e 's|^const int usethermostat = 1;|const int usethermostat = 0;|' \
        -e 's|p->vz = imsq \* random_gaussian();|p->vz = 0.0 * random_gaussian();|' \
        -e 's|double fac = sqrt(3.0 / (v2tot / N));|double fac = sqrt(2.0 / (v2tot / N));|' \
        "$work/src/mdSingle.c" >"$work/src/patched.c"
    for pat in 'double maxtime = '"$2"';' 'usethermostat = 0;' '0.0 \* random_gaussian' 'sqrt(2.0 / (v2tot'; do
        grep -q "$pat" "$work/src/patched.c" || { echo "bench-compare: the peer's source changed (no '$pat' after patching)" >&2; exit 1; }
    done
    (cd "$work/src" && gcc -Wall -Ofast -funroll-loops -march=native -o "$3" patched.c -lm 2>"$work/gcc.log" || { cat "$work/gcc.log" >&2; exit 1; })
}
# run_peer BIN: wall seconds and the last collision count it printed.
run_peer() {
    local t0 t1 out
    t0=$(now)
    out=$(cd "$work" && "$1")
    t1=$(now)
    echo "$(calc "$t1 - $t0") $(echo "$out" | grep -o 'Collisions: [0-9]*' | tail -1 | cut -d' ' -f2)"
}

printf '| case | granclust collisions/s | peer collisions/s | ratio | rate per disk/√T: granclust | peer | difference | same physics (≤ 0.5 %%) |\n'
printf '| --- | --- | --- | --- | --- | --- | --- | --- |\n'
while IFS=$'\t' read -r name n cfg; do
    echo "case $name: sizing the peer's run from a granclust run ..." >&2
    "$gc" bench --only "$name" --out "$work/g.json" >/dev/null 2>&1
    read -r coll tsim temp warm < <(python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))[0]; print(r["events"]["pair_collisions"], r["simulated_time"], r["temperature"], r["warmup_collisions"])' "$work/g.json")
    per_time=$(calc "$coll / $tsim / sqrt($temp)") # collisions per time unit at kT = 1
    # Whole time units: the peer prints its collision count once per time unit.
    t_warm=$(calc "int($warm / $per_time) + 1") # the same warm-up as granclust's case
    t_full=$(calc "$t_warm + int(1.05 * $coll / $per_time) + 1")
    build_peer "$cfg" "$t_warm" "$work/peer_warm"
    build_peer "$cfg" "$t_full" "$work/peer_full"
    : >"$work/g_rates" && : >"$work/p_rates"
    for ((k = 1; k <= rounds; k++)); do
        echo "case $name: round $k of $rounds ..." >&2
        "$gc" bench --only "$name" --out "$work/g.json" >/dev/null 2>&1
        python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))[0]; e=r["events"]["pair_collisions"]; print(r["collisions_per_second"], e / (r["simulated_time"] * r["n"] * r["temperature"] ** 0.5))' "$work/g.json" >>"$work/g_rates"
        read -r w1 c1 < <(run_peer "$work/peer_warm")
        read -r w2 c2 < <(run_peer "$work/peer_full")
        echo "$(calc "($c2 - $c1) / ($w2 - $w1)") $(calc "($c2 - $c1) / (($t_full - $t_warm) * $n)")" >>"$work/p_rates"
    done
    g=$(cut -d' ' -f1 "$work/g_rates" | median)
    p=$(cut -d' ' -f1 "$work/p_rates" | median)
    gr=$(cut -d' ' -f2 "$work/g_rates" | median)
    pr=$(cut -d' ' -f2 "$work/p_rates" | median)
    diff=$(calc "100 * ($gr / $pr - 1)")
    same=$(awk "BEGIN { print ($diff <= 0.5 && $diff >= -0.5) ? \"yes\" : \"no\" }")
    printf '| %s | %.3e | %.3e | %.2f | %.4f | %.4f | %+.2f %% | %s |\n' "$name" "$g" "$p" "$(calc "$g / $p")" \
        "$gr" "$pr" "$diff" "$same"
done <"$work/cases.tsv"
