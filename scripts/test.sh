#!/usr/bin/env bash
# The README's test command: every test of the workspace, in one optimised
# build with debug assertions and overflow checks (`[profile.ci]`), so the
# dependency graph is compiled once for the unit, integration, UI and doc
# tests and for the benchmark-scale checks (every Moving AI problem of two
# maps and spread problems of the other four; random flights on dungeon
# and munich, each path checked against the triangles; all 10,000 walks
# on Recast's dungeon against Detour's answers; the paper's scenes with the
# grid oracle at L/4). Tests that read ../shared/assets skip with a note
# when it is missing, and fail instead when REQUIRE_SHARED_ASSETS=1 (as in
# CI), and the planner's examples run on the paper's scenes.
# `scripts/full-tests.sh` runs the long versions.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --all-targets --locked --profile ci
cargo test --workspace --doc --locked --profile ci
# The planner's examples on the shipped scenes (built above with the tests).
bash scripts/examples.sh
