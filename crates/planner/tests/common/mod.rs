//! Helpers the `planner` binary's tests share: run it, read its JSON, check
//! its one-line errors, and run the Khronos glTF validator on exports.
//! Each test file uses a part of them.

#![allow(dead_code, reason = "each test file uses a part of the helpers")]
#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

/// Runs the `planner` binary built for these tests.
pub fn planner(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_planner"))
        .args(args)
        .output()
        .expect("planner runs")
}

/// Runs `planner` and parses its standard output, which must be JSON after
/// a successful exit.
pub fn ok_json(args: &[&str]) -> Value {
    let out = planner(args);
    assert!(out.status.success(), "{args:?}: {out:?}");
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The contract for bad input: exit status 2, nothing on standard output,
/// and exactly one `error: ` line on standard error, which is returned.
pub fn assert_one_error_line(out: &Output) -> String {
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let stderr = String::from_utf8(out.stderr.clone()).unwrap();
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr:?}");
    assert!(lines[0].starts_with("error: "), "{stderr:?}");
    assert!(out.stdout.is_empty());
    lines[0].to_owned()
}

/// Runs `planner` with arguments it must refuse; the error line.
pub fn one_error(args: &[&str]) -> String {
    assert_one_error_line(&planner(args))
}

/// The Khronos validator as `gltf-transform validate` runs it, when
/// `GLTF_TRANSFORM` names the tool (`.ci/run` installs it and sets
/// `REQUIRE_GLTF_VALIDATOR=1`, which turns a missing tool into a failure):
/// no errors and no warnings.
pub fn validate_with_gltf_transform(path: &Path) {
    let Some(tool) = std::env::var_os("GLTF_TRANSFORM") else {
        assert!(
            std::env::var_os("REQUIRE_GLTF_VALIDATOR").is_none(),
            "REQUIRE_GLTF_VALIDATOR is set but GLTF_TRANSFORM is not"
        );
        eprintln!("note: GLTF_TRANSFORM not set; skipping the Khronos validator");
        return;
    };
    let out = Command::new(tool)
        .arg("validate")
        .arg(path)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{}: {text}", path.display());
    assert!(
        text.contains("No errors found") && text.contains("No warnings found"),
        "{text}"
    );
}
