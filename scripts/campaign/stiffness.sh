#!/usr/bin/env bash
# The soft-disk model's bias against stiffness behind docs/validation/lammps-walls.md, section 8
# ("The bias against stiffness"): LAMMPS runs of the trade-off scene (scenes/tradeoff-n150.toml:
# N = 150, R = 20 d, ε = 0.95, where a relaxation time is ~15 time units, so σ/R is pinned to ~1 %
# in minutes) with the exact thermal wall at kn = 1e3 ... 1e5, each long enough for reliable bars,
# against one long native run of the same scene. Each finished run's summary.json and the
# cross-check's crosscheck.json are copied into data/campaigns/stiffness/<name>/; a finished run
# is skipped, an interrupted one resumes (lammps-run --resume).
#
# Usage: scripts/campaign/stiffness.sh [WORK]
#   WORK       work directory (default: $HOME/granclust-stiffness)
#   GRANCLUST  the binary (default: target/release/granclust, copied into WORK/bin first)
#   KNS        stiffnesses (default: "1e3 3e3 1e4 3e4 1e5")
#   PRODUCTION LAMMPS production per run in time units (default 30000)
#   SEEDS      runs per stiffness (default 1); run k > 1 is lammps-kn<kn>-s<k>, seed + 100 (k − 1)
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD
work=${1:-$HOME/granclust-stiffness}
kns=${KNS:-1e3 3e3 1e4 3e4 1e5}
production=${PRODUCTION:-30000}
seeds=${SEEDS:-1}
data=$repo/data/campaigns/stiffness
scene=$repo/scenes/tradeoff-n150.toml
mkdir -p "$work/bin" "$work/logs" "$data"
src=${GRANCLUST:-$repo/target/release/granclust}
[ -x "$src" ] || { echo "stiffness.sh: no binary at $src: cargo build --release first" >&2; exit 2; }
version=$(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo unknown)
bin=$work/bin/granclust-$version
[ -x "$bin" ] || cp "$src" "$bin"
say() { echo "$(date -Is) $*" | tee -a "$work/campaign.log" >&2; }

# The native reference: 300 000 time units (about 20 000 relaxation times).
native=$work/native
if [ ! -f "$native/summary.json" ]; then
    say "start native"
    "$bin" run "$scene" --force --out "$native" --set run.production=300000 --yes >"$work/logs/native.log" 2>&1
    say "done native"
fi
# The stored reference stays the study's (a rerun on another binary is the same physics, not the
# same numbers): it is written only when there is none.
[ -f "$data/native/summary.json" ] || { mkdir -p "$data/native" && cp "$native/summary.json" "$data/native/"; }

extra=5
for kn in $kns; do
  # Each stiffness's first seed is its place in the default list plus 11 (12 for 1e3 ... 16 for
  # 1e5; others 17, 18, ... in KNS order), so that other KNS or more SEEDS keep the stored runs.
  case $kn in
    1e3) first=1 ;; 3e3) first=2 ;; 1e4) first=3 ;; 3e4) first=4 ;; 1e5) first=5 ;;
    *) extra=$((extra + 1)); first=$extra ;;
  esac
  for k in $(seq 1 "$seeds"); do
    name=lammps-kn$kn
    [ "$k" -gt 1 ] && name=lammps-kn$kn-s$k
    seed=$((11 + first + 100 * (k - 1)))
    out=$work/$name
    if [ ! -f "$out/summary.json" ] && [ -f "$data/$name/summary.json" ]; then
        continue
    fi
    if [ ! -f "$out/summary.json" ]; then
        resume=()
        [ -f "$out/lammps_segments.json" ] && resume=(--resume)
        say "start $name"
        "$bin" lammps-run "$scene" --out "$out" "${resume[@]}" --set lammps.wall=exact \
            --set lammps.kn="$kn" --set run.seed=$seed --set run.production="$production" --yes >"$work/logs/$name.log" 2>&1 || { say "failed $name"; continue; }
        say "done $name"
    fi
    xc=$work/xc-$name
    [ -f "$xc/crosscheck.json" ] || "$bin" cross-check --native "$native" --lammps "$out" --out "$xc" --force \
        >"$work/logs/xc-$name.log" 2>&1 || true
    mkdir -p "$data/$name"
    cp "$out/summary.json" "$data/$name/"
    [ -f "$xc/crosscheck.json" ] && cp "$xc/crosscheck.json" "$data/$name/"
  done
done
say "stiffness campaign done"

# The campaign as the trade-off table's `stiffness` study (the rest of the shipped table kept):
# rebuild granclust afterwards to embed it; `granclust model-errors --set lammps.wall=exact`
# then derives the exact wall's model errors from these runs.
"$bin" model-errors "$scene" --set lammps.wall=exact --stiffness-study "$data" \
    --table-out "$repo/data/tradeoff.csv" >"$work/model-errors.md"
say "data/tradeoff.csv: stiffness study written; model errors in $work/model-errors.md"
