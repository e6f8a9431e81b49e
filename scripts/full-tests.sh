#!/usr/bin/env bash
# The long versions of the benchmark-scale checks, in the test command's
# optimised profile: 1,000 random flights a scene (200 in
# scripts/test.sh), every path validated, beside all 10,000 of Detour's
# dungeon rows (as in scripts/test.sh). Prints each test's figures.
set -euo pipefail
cd "$(dirname "$0")/.."
FLIGHT_QUERIES=${FLIGHT_QUERIES:-1000} DETOUR_ROWS=${DETOUR_ROWS:-10000} \
    cargo test --locked --profile ci -p tests --test flight_queries --test surface_queries \
    -- --nocapture --test-threads 1
