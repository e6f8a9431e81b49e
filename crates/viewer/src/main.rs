//! `viewer [SCENE] [--screenshot OUT.png --size WxH ...]`: see `docs/viewer.md`.

use std::process::ExitCode;

fn main() -> ExitCode {
    viewer::cli::main()
}
