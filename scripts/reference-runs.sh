#!/usr/bin/env bash
# The reference runs a redesign must not change: run before and after,
# then `diff -r BEFORE AFTER` (every `*_ms` field is left out, so only
# answers and counts remain):
#   bash scripts/reference-runs.sh /tmp/ref-before
#   ... change the code ...
#   bash scripts/reference-runs.sh /tmp/ref-after && diff -r /tmp/ref-before /tmp/ref-after
# Writes into OUT (default target/reference-runs):
#   detour_dungeon.json   all 10,000 Detour rows on dungeon (recast-agent, --snap 1)
#   movingai_MAP_MODE.json  1,000 spread problems a map, grid and octree
#   paper_WHO.json        the paper's three runs (eagle, rabbit, squirrel)
#   flights_SCENE.json    1,000 seeded random flights (dungeon 1 m box
#                         refine 2; munich 4 m box refine 1)
# Needs ../shared/assets and jq; one core for the searches (--threads 1).
# PLANNER=PATH uses that binary instead of building this checkout's.
# About 15 minutes on the 2-vCPU Xeon, most of it the random flights.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/reference-runs}
assets=${SHARED_ASSETS:-../shared/assets}
mkdir -p "$out"
# PLANNER=path runs a binary built elsewhere (an older commit's, say).
if [ -z "${PLANNER:-}" ]; then
    cargo build --profile ci --locked -p planner --bin planner
fi
planner=${PLANNER:-target/ci/planner}
# Times differ from run to run: drop every `*_ms` field.
strip='walk(if type == "object" then with_entries(select(.key | test("_ms$") | not)) else . end)'
run() {
    local name=$1
    shift
    echo "$name" >&2
    "$planner" "$@" --json | jq -S "$strip" > "$out/$name.json"
}

grep -v '^#' "$assets/recast/detour_dungeon.csv" > "$out/detour_queries.csv"
run detour_dungeon batch "$assets/recast/dungeon.obj" --character recast-agent \
    --queries "$out/detour_queries.csv" --snap 1 --threads 1

for map in Simple Complex A1 BC1 DA1 EB1; do
    for mode in grid octree; do
        run "movingai_${map}_$mode" movingai "$assets/movingai/maps/$map.3dmap" \
            "$assets/movingai/scenarios/$map.3dmap.3dscen" --mode "$mode" --limit 1000
    done
done

run paper_eagle plan assets/scenes/paper_scene1.glb --character eagle --from S --to T
run paper_rabbit plan assets/scenes/paper_scene2.glb --character rabbit --from S1 --to T1
run paper_squirrel plan assets/scenes/paper_scene2.glb --character squirrel --from S2 --to T2

# 1,000 start-goal pairs uniform in a scene's bounds, from a seeded
# Park-Miller generator (exact in awk's doubles, the same on every awk).
queries() {
    local scene=$1 file=$2
    "$planner" info "$scene" --json |
        jq -r '[.bounds.min[], .bounds.max[]] | @tsv' |
        awk -v n=1000 '{
            s = 20261216
            for (q = 0; q < n; q++) {
                line = ""
                for (k = 0; k < 6; k++) {
                    s = (s * 48271) % 2147483647
                    a = k % 3
                    v = $(a + 1) + ($(a + 4) - $(a + 1)) * (s / 2147483647)
                    line = line (k ? "," : "") sprintf("%.6f", v)
                }
                print line
            }
        }' > "$file"
}
profiles=$out/flyers.toml
cat > "$profiles" <<'EOF'
[characters.box1]
role = "fly"
size = [1.0, 1.0, 1.0]

[characters.box4]
role = "fly"
size = [4.0, 4.0, 4.0]
EOF
queries "$assets/recast/dungeon.obj" "$out/flights_dungeon.csv"
run flights_dungeon batch "$assets/recast/dungeon.obj" --profiles "$profiles" \
    --character box1 --refine 2 --queries "$out/flights_dungeon.csv" --threads 1
queries "$assets/cities/munich.glb" "$out/flights_munich.csv"
run flights_munich batch "$assets/cities/munich.glb" --profiles "$profiles" \
    --character box4 --refine 1 --queries "$out/flights_munich.csv" --threads 1
echo "reference runs written to $out" >&2
