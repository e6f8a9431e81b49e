#!/bin/bash
# Runs every fuzz target for SECONDS each (default 600), one after another,
# from fuzz/ with nightly: bash run_all.sh [SECONDS] [extra libFuzzer flags]
# Optimised with debug assertions and overflow checks (-O -a), as the `ci`
# profile of the stable tests: plain -O wraps integer overflow silently.
# `FUZZ_SEEDS_TO=fuzz/corpus cargo test --profile ci -p tests --test
# fuzz_inputs` (from the project root) puts the stable test's seeds in the
# corpora first.
set -u
cd "$(dirname "$0")"
secs=${1:-600}
shift || true
for t in scene_gltf scene_obj forbidden profiles saved_octree flight_api surface_api navmesh_api scene_edits; do
    mkdir -p corpus/$t artifacts/$t
    start=$(date +%s)
    cargo +nightly fuzz run -O -a "$t" corpus/$t -- -max_total_time="$secs" -timeout=10 \
        -artifact_prefix=artifacts/$t/ "$@" > "artifacts/$t.log" 2>&1
    rc=$?
    echo "$t: rc=$rc $(( $(date +%s) - start )) s $(grep -E '^(#[0-9]+|Done)' artifacts/$t.log | tail -1)"
done
