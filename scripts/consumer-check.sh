#!/usr/bin/env bash
# Issue 19's bar: a new project outside the workspace that depends on the
# crates by path plans a flight, a walk and a crawl on the shipped scenes
# in under 30 lines, using only the planner's root re-exports. This makes
# that project in a temporary folder, checks its length, builds and runs
# it, and checks its answers. The project takes the workspace's Cargo.lock
# (the same versions) and its `ci` profile, so with CARGO_TARGET_DIR
# shared with the tests' build, most dependencies are not compiled again.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/src"
cat > "$dir/Cargo.toml" <<TOML
[package]
name = "first-paths"
version = "0.1.0"
edition = "2024"
publish = false

[dependencies]
planner = { path = "$root/crates/planner", default-features = false }

[profile.release]
debug = "line-tables-only"

[profile.ci]
inherits = "release"
debug-assertions = true
overflow-checks = true
TOML
cat > "$dir/src/main.rs" <<'RUST'
use planner::{PlanOptions, Planner, Profiles, Status};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let assets = std::env::args().nth(1).ok_or("give the assets folder")?;
    let profiles = Profiles::load(format!("{assets}/characters.toml"))?;
    for (file, name, from, to) in [
        ("paper_scene1.glb", "eagle", "S", "T"),
        ("paper_scene2.glb", "rabbit", "S1", "T1"),
        ("paper_scene2.glb", "squirrel", "S2", "T2"),
    ] {
        let scene = planner::load(format!("{assets}/scenes/{file}"), &Default::default())?;
        let character = profiles.get(name).ok_or("no such character")?;
        let planner = Planner::builder(scene, character).build()?;
        let path = planner.plan_between(&from.parse()?, &to.parse()?, &PlanOptions::default())?;
        let length = path.length.unwrap_or(0.0);
        println!("{name} ({:?}): {} {from} -> {to}, {length:.2} m", character.role, path.status.as_str());
        assert_eq!(path.status, Status::Found);
    }
    Ok(())
}
RUST
lines=$(grep -c . "$dir/src/main.rs")
echo "the project's main.rs: $lines lines (not counting blank ones)"
[ "$lines" -lt 30 ]
# Only root re-exports: no `planner::module::` path.
if grep -nE 'planner::[a-z_]+::' "$dir/src/main.rs"; then
    echo "main.rs reaches below the crate root" >&2
    exit 1
fi
cp Cargo.lock "$dir/Cargo.lock"
cargo run --quiet --profile ci --manifest-path "$dir/Cargo.toml" -- "$root/assets" | tee "$dir/out.txt"
for role in Fly Walk Crawl; do
    grep -Eq "\($role\): found " "$dir/out.txt" || { echo "no $role path found" >&2; exit 1; }
done
echo "a project outside the workspace planned a flight, a walk and a crawl"
