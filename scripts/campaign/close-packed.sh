#!/usr/bin/env bash
# The close-packed campaign behind docs/validation/close-packed.md: ensembles of the native
# engine from formed clusters (the TC model's bias against t_c, reliable σ(N)) and runs from
# the lattice (which t_c runs through the formation). Each entry below is one `granclust sweep`
# into WORK/<group>/<name>: a sweep resumes its interrupted runs from their checkpoints and skips
# finished ones, so running this script again continues where it stopped (on the same machine;
# on a new one, finished ensembles are skipped through their copies in data/, the rest starts
# over). Each finished ensemble's small results (sweep.csv, sweep_by_n.csv and every run's
# summary.json) are copied into data/campaigns/close-packed/<name>/ of this checkout.
#
# Usage: scripts/campaign/close-packed.sh [WORK] [NAME-PATTERN]
#   WORK          work directory (default: $HOME/granclust-campaign); formed starts, runs, logs
#   NAME-PATTERN  run only entries whose name matches this shell pattern (default: all)
#   GRANCLUST     the binary (default: target/release/granclust, copied into WORK/bin first so a
#                 rebuild of the checkout does not change a running campaign)
#   JOBS          runs at once (default 1: leaves the other core to the user)
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$PWD
work=${1:-$HOME/granclust-campaign}
pattern=${2:-*}
jobs=${JOBS:-1}
data=$repo/data/campaigns/close-packed
mkdir -p "$work/bin" "$work/logs" "$data"
src=${GRANCLUST:-$repo/target/release/granclust}
[ -x "$src" ] || { echo "close-packed.sh: no binary at $src: cargo build --release first" >&2; exit 2; }
version=$(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo unknown)
bin=$work/bin/granclust-$version
[ -x "$bin" ] || cp "$src" "$bin"
say() { echo "$(date -Is) $*" | tee -a "$work/campaign.log" >&2; }

# One run into DIR (log LOG) with the given arguments, resumed from its checkpoint when an
# earlier call was interrupted (a formation of N = 25 000 takes hours); a finished one is kept.
run_once() {
    local dir=$1 log=$2
    shift 2
    [ -f "$dir/summary.json" ] && grep -q '"status": *"completed"' "$dir/summary.json" && return 0
    if [ -f "$dir/checkpoint.bin" ]; then
        "$bin" run --resume --yes --no-analyze --out "$dir" >>"$log" 2>&1
    else
        "$bin" run --force --yes --no-analyze --out "$dir" "$@" >"$log" 2>&1
    fi
}

# A formed cluster at N: 6000 time units from the lattice (the TC model where the plain engine
# collapses during the formation: N >= 10 000), its final state the ensembles start from.
start() {
    local n=$1 dir=$work/start-n$1
    [ -f "$dir/final_state.bin" ] && return 0
    local tc=()
    [ "$n" -ge 10000 ] && tc=(--set collisions.tc=1e-6)
    say "formed start N = $n"
    run_once "$dir" "$work/logs/start-n$n.log" --set particles.n="$n" --set run.warmup=6000 \
        --set run.production=100 --set run.snapshot_interval=10 "${tc[@]}"
}

# One ensemble: NAME GROUP N SEEDS WARMUP PRODUCTION TC (- for none) [FROM: formed|lattice].
ensemble() {
    local name=$1 group=$2 n=$3 seeds=$4 warmup=$5 production=$6 tc=$7 from=${8:-formed}
    # shellcheck disable=SC2053
    [[ $name == $pattern ]] || return 0
    if [ -f "$data/$name/sweep_by_n.csv" ]; then
        return 0
    fi
    local out=$work/$group/$name sets=()
    if [ "$from" = formed ]; then
        start "$n"
        sets+=(--set particles.placement=file --set particles.state="$work/start-n$n/final_state.bin")
    fi
    sets+=(--set run.warmup="$warmup" --set run.production="$production")
    [ "$tc" != - ] && sets+=(--set collisions.tc="$tc")
    sweep_and_keep "$name" "$out" --n "$n" --seeds "$seeds" "${sets[@]}"
}

# Runs `granclust sweep ARGS... --out OUT` for entry NAME (its log in WORK/logs/NAME.log) and
# keeps its results. An interrupted sweep (exit 130, or killed by a signal) is continued by the
# next call: its partial table must not stand in data/ for a finished one.
sweep_and_keep() {
    local name=$1 out=$2 rc=0
    shift 2
    say "start $name"
    "$bin" sweep "$@" --jobs "$jobs" --out "$out" >"$work/logs/$name.log" 2>&1 || rc=$?
    say "done $name rc=$rc"
    if [ "$rc" -lt 128 ]; then keep "$name" "$out"; fi
}

# Copies a finished sweep OUT's small results into data/NAME (sweep.csv, sweep_by_n.csv, every
# run's summary.json and profile.csv). A collapse is a result (its summary says when); only a
# sweep with every run finished is copied.
keep() {
    local name=$1 out=$2
    [ -f "$out/sweep_by_n.csv" ] || return 0
    rm -rf "$data/$name.partial"
    mkdir -p "$data/$name.partial/runs"
    cp "$out/sweep.csv" "$out/sweep_by_n.csv" "$data/$name.partial/"
    for r in "$out"/runs/*/; do
        r=${r%/}
        [ -f "$r/summary.json" ] || continue
        mkdir -p "$data/$name.partial/runs/${r##*/}"
        cp "$r/summary.json" "$data/$name.partial/runs/${r##*/}/"
        [ -f "$r/profile.csv" ] && cp "$r/profile.csv" "$data/$name.partial/runs/${r##*/}/"
    done
    rm -rf "${data:?}/$name"
    mv "$data/$name.partial" "$data/$name"
}

# σ/R to ±5 % as the planner sizes it: NAME Ns, one seed per N from the lattice, each N with
# the engine `granclust plan --target sigma:0.05` picks (the plain engine where a run of that
# length is not expected to collapse, the TC model at the smallest certified t_c where it is).
auto_sigma() {
    local name=$1 ns=$2 out=$work/sigma-5pc/$1
    # shellcheck disable=SC2053
    [[ $name == $pattern ]] || return 0
    [ -f "$data/$name/sweep_by_n.csv" ] && return 0
    sweep_and_keep "$name" "$out" --engine auto --target sigma:0.05 --n "$ns" --yes
}

# The TC model's bias as t_c -> 0: paired ensembles from one formed cluster per N, 8 seeds of
# 2000 + 125 000 time units (the bias of σ to ~2 % per side). N = 2761 and 4300 (cheap, the
# plain engine never collapses there), elastic fractions from 0.07 % to 23 %.
for tc in - 1e-2 1e-1 1e-3 3e-2; do
    ensemble "tc-n2761-${tc/-/plain}" tcbias 2761 8 2000 125000 "$tc"
done
for tc in - 1e-3 1e-2 1e-4; do
    ensemble "tc-n4300-${tc/-/plain}" tcbias 4300 8 2000 125000 "$tc"
done
# σ to ±5 % where the core is close-packed: 8 seeds of 2000 + 12 500 time units from a formed
# cluster (100 relaxation times in all), the plain engine where it runs through, t_c = 1e-6
# (0.5 % of the collisions elastic) from N = 8000 on.
ensemble sigma-n5055-plain sigma 5055 8 2000 12500 -
ensemble sigma-n6000-plain sigma 6000 8 2000 12500 -
ensemble sigma-n8000-tc1e-6 sigma 8000 8 2000 12500 1e-6
ensemble sigma-n10000-tc1e-6 sigma 10000 8 2000 12500 1e-6
# Reliable σ points beyond N = 4300 (Fig. 3): 5055 plain, 8000 with t_c = 1e-6. At 6000 the
# first sweep ran the plain engine, which collapsed (t = 22 346); that collapse is in
# data/calibration.toml since, so the planner gives 6000 the TC model (the second entry, and
# the first one's 6000 on a rerun).
auto_sigma sigma5-n5055-8000 5055,6000,8000
auto_sigma sigma5-n6000 6000
auto_sigma sigma5-n10000 10000
# The law at a close-packed core: N = 6000, 4 seeds of 2000 + 50 000 per side.
for tc in - 1e-4 1e-3; do
    ensemble "tc-n6000-${tc/-/plain}" tcbias 6000 4 2000 50000 "$tc"
done
# Which t_c runs through the formation from the lattice, and its elastic fraction there.
ensemble lattice-n15000-tc1e-6 lattice 15000 1 1500 500 1e-6 lattice
ensemble lattice-n20000-tc1e-6 lattice 20000 1 1000 300 1e-6 lattice
ensemble sigma-n12000-tc1e-6 sigma 12000 8 2000 12500 1e-6
ensemble lattice-n30000-tc1e-6 lattice 30000 1 800 200 1e-6 lattice
# The TC model where the plain engine collapses: a cluster formed with it from the lattice
# (WARMUP time units; only a run that formed its cluster counts against collapse), then a probe of
# PRODUCTION time units from it, analysed, whose summary.json gives the calibration's rate, cost
# and elastic fraction at that N (data/calibration.toml) and the TC points of Fig. 3
# (docs/validation/close-packed.md). Stored as data/campaigns/close-packed/TAG/probe-N.
probe_tc() {
    local tag=$1 tc=$2 n=$3 warmup=$4 production=$5 name=$1-probe-n$3
    # shellcheck disable=SC2053
    [[ $name == $pattern ]] || return 0
    [ -f "$data/$tag/probe-$n/summary.json" ] && return 0
    local dir=$work/$tag
    mkdir -p "$dir"
    say "start $name"
    [ -f "$dir/start-$n/final_state.bin" ] || run_once "$dir/start-$n" "$work/logs/$tag-start-n$n.log" \
        --set particles.n="$n" --set collisions.tc="$tc" --set run.warmup="$warmup" --set run.production=100 \
        --set run.snapshot_interval=10 || return 1
    run_once "$dir/probe-$n" "$work/logs/$name.log" --set particles.n="$n" --set collisions.tc="$tc" \
        --set particles.placement=file --set particles.state="$dir/start-$n/final_state.bin" \
        --set run.warmup=0 --set run.production="$production" --set run.snapshot_interval=10 || return 1
    "$bin" analyze "$dir/probe-$n" >>"$work/logs/$name.log" 2>&1
    mkdir -p "$data/$tag/probe-$n" && cp "$dir/probe-$n/summary.json" "$data/$tag/probe-$n/"
    say "done $name"
}
# t_c = 1e-6: N = 8000 to 25 000.
for spec in 8000:5000:300 10000:5000:300 12000:3000:300 15000:2000:300 20000:1500:300 25000:1200:200; do
    IFS=: read -r n warmup production <<<"$spec"
    probe_tc tc6 1e-6 "$n" "$warmup" "$production"
done
# t_c = 1e-7 where t_c = 1e-6 makes more than the 4.5 % of the collisions elastic that σ's 2.5 %
# allows (5.9 % at N = 25 000). `tc7/formed-n25000` beside them is the cost and elastic fraction
# of t_c = 1e-7 in the t_c = 1e-6 cluster (50 + 200 time units from tc6/probe-25000). At
# N = 25 000 f64 no longer resolves the t_c = 1e-7 core (the precision watch warns, the energy
# budget drifts; docs/validation/close-packed.md), so no larger N is run with it.
for spec in 25000:1200:200; do
    IFS=: read -r n warmup production <<<"$spec"
    probe_tc tc7 1e-7 "$n" "$warmup" "$production"
done
# t_c = 4e-7 between them at N = 25 000, where in the t_c = 1e-6 cluster it makes 3.5 % of the
# collisions elastic and f64 still resolves the core (`tc4e7/formed-n25000`): from the lattice.
probe_tc tc4e7 4e-7 25000 1200 200
say "campaign: every entry matching '$pattern' done"
