#!/usr/bin/env bash
# Runs the planner crate's examples (crates/planner/examples) on the
# shipped paper scenes and checks what each prints; each example also
# exits non-zero when its answer is not the expected kind. They are built
# with the whole workspace (`--workspace`: the features the tests' build
# unified, so after the test command nothing is compiled again; `cargo run
# -p planner` alone would rebuild the dependencies with other features).
# PROFILE picks the cargo profile (default `ci`, the test command's);
# GLTF_TRANSFORM, when set, validates the exported glTF.
set -euo pipefail
cd "$(dirname "$0")/.."
profile="${PROFILE:-ci}"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

cargo build --workspace --examples --locked --profile "$profile" --message-format=json-render-diagnostics \
    | python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and "example" in m["target"]["kind"]:
        print(m["target"]["name"], m["executable"])
' > "$out/binaries.txt"

run() {
    local name="$1" pattern="$2"
    shift 2
    echo "-- example $name"
    local binary
    binary=$(awk -v n="$name" '$1 == n { print $2 }' "$out/binaries.txt")
    [ -n "$binary" ] || { echo "example $name was not built" >&2; exit 1; }
    "$binary" "$@" | tee "$out/$name.txt"
    if ! grep -Eq "$pattern" "$out/$name.txt"; then
        echo "example $name: expected a line matching /$pattern/" >&2
        exit 1
    fi
}

run fly '^eagle: found from Marker\("S"\) to Marker\("T"\), 4[0-9]\.[0-9]+ m'
run walk '^rabbit: found S1 -> T1, [0-9.]+ m \(3[0-9]\.[0-9]+ m straight\)'
run crawl '^squirrel: found S2 -> T2, [0-9.]+ m, .*"bridge"'
run batch '^200 queries on [0-9]+ threads in [0-9]+ ms: [1-9][0-9]* found'
run export '/eagle\.glb: [0-9]+ bytes' "$out"
for f in eagle.glb eagle.csv eagle.json; do
    test -s "$out/$f" || { echo "example export: $f missing or empty" >&2; exit 1; }
done
head -1 "$out/eagle.csv" | grep -qx 'x,y,z,t'
grep -q '"status": "found"' "$out/eagle.json"
if [ -n "${GLTF_TRANSFORM:-}" ]; then
    report=$("$GLTF_TRANSFORM" validate "$out/eagle.glb" 2>&1)
    if ! grep -q "No errors found" <<<"$report" || ! grep -q "No warnings found" <<<"$report"; then
        echo "$report" >&2
        echo "example export: eagle.glb fails the Khronos validator" >&2
        exit 1
    fi
    echo "eagle.glb: the Khronos validator finds no errors and no warnings"
fi
echo "examples: all ran and printed what was expected"
