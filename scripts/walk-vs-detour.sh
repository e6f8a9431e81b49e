#!/usr/bin/env bash
# Walkers with their navigation meshes against Detour on Recast's three
# test meshes, one core each, in one run: every row of Detour's answers
# (dungeon: ../shared/assets/recast/detour_dungeon.csv; nav_test and
# undulating: 10,000 rows the peer writes with `--dump-results`, seed 42),
# `planner batch MESH --character recast-agent --queries ROWS --snap 1
# --threads 1 --navmesh --json`, then Detour on the same pairs
# (`recast_bench MESH --queries-in ROWS --reps 5`), and the table the
# README quotes (scripts/walk_vs_detour.py).
#   RECAST_BENCH=peers/build/recast_bench bash scripts/walk-vs-detour.sh OUT
# PLANNER=PATH uses that binary instead of building this checkout's.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/walk-vs-detour}
assets=${SHARED_ASSETS:-../shared/assets}
bench=${RECAST_BENCH:?set RECAST_BENCH to recast_bench of ../shared/peers (its README)}
mkdir -p "$out"
if [ -z "${PLANNER:-}" ]; then
    cargo build --release --locked -p planner --bin planner
fi
planner=${PLANNER:-target/release/planner}
for mesh in dungeon nav_test undulating; do
    rows="$out/detour_$mesh.csv"
    if [ "$mesh" = dungeon ]; then
        cp "$assets/recast/detour_dungeon.csv" "$rows"
    elif [ ! -s "$rows" ]; then
        "$bench" "$assets/recast/$mesh.obj" --reps 1 --queries 10000 --seed 42 \
            --dump-results "$rows" > /dev/null 2> "$out/dump_$mesh.log"
    fi
    grep -v '^#' "$rows" > "$out/queries_$mesh.csv"
    "$planner" batch "$assets/recast/$mesh.obj" --character recast-agent \
        --queries "$out/queries_$mesh.csv" --snap 1 --threads 1 --navmesh --json \
        > "$out/ours_$mesh.json"
    "$bench" "$assets/recast/$mesh.obj" --queries-in "$out/queries_$mesh.csv" --reps 5 \
        > "$out/detour_$mesh.jsonl" 2> "$out/detour_$mesh.log"
done
python3 scripts/walk_vs_detour.py "$out"
