#!/usr/bin/env bash
# The README's test command: every test of the workspace.
# Tests that read ../shared/assets skip with a note when it is missing,
# and fail instead when REQUIRE_SHARED_ASSETS=1 (as in CI).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --all-targets --locked
cargo test --workspace --doc --locked
# The benchmark-scale checks run optimised: every Moving AI problem of two
# maps and spread problems of the other four; 1,000 random flights a scene
# (dungeon and munich), each path checked against the triangles; 1,000
# walks on Recast's dungeon compared with Detour's answers; the paper's
# scenes with the grid oracle at L/4.
cargo test --release --locked -p tests --test movingai --test flight_queries --test surface_queries --test paper_scenes
