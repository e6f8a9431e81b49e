//! Sets `cfg(optimized)` when the tests are compiled with optimisation
//! (the `ci` and `release` profiles): the benchmark-scale tests then run
//! at full size, and at a small size in an unoptimised `cargo test`.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(optimized)");
    println!("cargo::rerun-if-changed=build.rs");
    let level = std::env::var("OPT_LEVEL").unwrap_or_default();
    if !matches!(level.as_str(), "0" | "1") {
        println!("cargo::rustc-cfg=optimized");
    }
}
