#!/bin/bash
# The behaviour-cloning chain of docs/results.md ("Behaviour cloning from the planner"),
# resumable: each finished stage is kept and skipped on a rerun.
#
#   benchmarks/tie_chain.sh OUT [OBSERVATION] [FEATURES] [EXTRA]
#
# OUT: a folder for the labels and the clones r0..r5 (r6 with EXTRA); OBSERVATION: scene
# (default), surfaces or obstacles; FEATURES: the features of rounds 3 on, steps (default)
# or lattice; EXTRA: new DAgger scenes driven by r5 before r6, in two processes (default
# 0: no r6). Labels come from training scenes 100000-100053, DAgger from 100054 on; see
# benchmarks/tie_recipe.py for each stage. Validate a clone with
#   python benchmarks/clone_recipe.py scenes --seed 200000 --n 40 --out V.yaml
#   python benchmarks/clone_recipe.py validate --models OUT/r5.zip --scenes V.yaml \
#       --seed 200000 --goals 20 --stall 3
set -euo pipefail
OUT=${1:?give an output folder}
OBS=${2:-scene}
FEAT=${3:-steps}
EXTRA=${4:-0}
cd "$(dirname "$0")/.."
export OMP_NUM_THREADS=1
P=".venv/bin/python benchmarks/tie_recipe.py"
O="--observation $OBS"
L=$OUT/train
mkdir -p "$OUT"
t() { echo "$(date +%T) $*" >> "$OUT/log.txt"; }
tr() {
    local out=$1 threads=1
    shift
    [ "$out" = r6 ] && threads=2  # the run of docs/results.md
    [ -f "$OUT/$out.zip" ] && return
    t train "$out"
    $P train $O --threads $threads --loss set --epochs 10 --seed 0 --scenes 49 --out "$OUT/$out.zip" "$@" \
        > "$OUT/$out.json" 2> "$OUT/$out.err"
}
dg() {
    local out=$1
    shift
    [ -f "$OUT/$out.done" ] && return
    t dagger "$out"
    $P dagger $O --out "$OUT/$out" "$@" > "$OUT/$out.json" 2> "$OUT/$out.err"
    touch "$OUT/$out.done"
}
if [ ! -f "$OUT/train.done" ]; then
    t label
    $P label $O --seed 100000 --n 54 --goals 60 --near 40 --slack 4 --out "$L" \
        > "$OUT/label.json" 2> "$OUT/label.err"
    touch "$OUT/train.done"
fi
tr r0 --labels "$L"
dg d1 --model "$OUT/r0.zip" --seed 100054 --n 24
tr r1 --labels "$L" "$OUT/d1"
dg d2 --model "$OUT/r1.zip" --seed 100054 --n 24 --reuse "$OUT/d1"
tr r2 --labels "$L" "$OUT/d1" "$OUT/d2"
dg d3 --model "$OUT/r2.zip" --seed 100054 --n 24 --reuse "$OUT/d1"
tr r3 --features "$FEAT" --labels "$L" "$OUT/d1" "$OUT/d2" "$OUT/d3"
dg d4a --model "$OUT/r3.zip" --seed 100054 --n 24 --reuse "$OUT/d1"
dg d4b --model "$OUT/r3.zip" --seed 100078 --n 16 --near 40 --slack 4
tr r4 --features "$FEAT" --labels "$L" "$OUT/d1" "$OUT/d2" "$OUT/d3" "$OUT/d4a" "$OUT/d4b"
dg d5a --model "$OUT/r4.zip" --seed 100054 --n 24 --reuse "$OUT/d1"
dg d5b --model "$OUT/r4.zip" --seed 100078 --n 16 --reuse "$OUT/d4b"
dg d5c --model "$OUT/r4.zip" --seed 100094 --n 16 --near 40 --slack 4
ALL=("$L" "$OUT/d1" "$OUT/d2" "$OUT/d3" "$OUT/d4a" "$OUT/d4b" "$OUT/d5a" "$OUT/d5b" "$OUT/d5c")
tr r5 --features "$FEAT" --labels "${ALL[@]}"
if [ "$EXTRA" -gt 0 ]; then
    half=$(( (EXTRA + 1) / 2 ))
    dg dA --model "$OUT/r5.zip" --seed 100110 --n "$half" --near 40 --slack 4 &
    dg dB --model "$OUT/r5.zip" --seed $((100110 + half)) --n $((EXTRA - half)) --near 40 --slack 4 &
    wait
    [ -f "$OUT/dA.done" ] && [ -f "$OUT/dB.done" ]
    tr r6 --features "$FEAT" --scenes 1000 --labels "${ALL[@]}" "$OUT/dA" "$OUT/dB"
fi
t done
