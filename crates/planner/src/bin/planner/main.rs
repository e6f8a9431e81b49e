//! The `planner` command line (see the workspace README and DESIGN section 5):
//! arguments ([`args`]), what each command does ([`commands`]), batch
//! query files ([`batch`]), the text reports ([`text`]) and the one error
//! type ([`error`]).

mod args;
mod batch;
mod commands;
mod error;
mod text;

use std::process::ExitCode;
use std::time::Duration;

use clap::Parser;

use args::{Cli, Command};
use error::CliError;
use planner::movingai;

/// Runs the command.
fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Movingai {
            map,
            scen,
            mode,
            limit,
            adjacency,
            weight,
            no_grid_bound,
            json,
        } => {
            let run = movingai::OctreeRun {
                adjacency: adjacency.into(),
                heuristic_weight: weight,
                grid_bound: !no_grid_bound,
            };
            commands::movingai(&map, &scen, mode, limit, &run, json)
        }
        Command::Build(args) => commands::build(&args),
        Command::Plan {
            args,
            from,
            to,
            out,
        } => commands::plan(&args, &from, &to, out.as_deref()),
        Command::Batch { args, queries } => commands::batch(&args, &queries),
        Command::Info { scene, up, json } => commands::info(&scene, up, json),
    }
}

/// Prints a line on stdout; a closed pipe (`planner ... | head`) ends the
/// program quietly instead of panicking.
fn emit(text: &str) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{text}").and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write the output: {e}");
        std::process::exit(2);
    }
}

/// Runs `work`, showing a spinner on stderr when `show` and it takes over
/// a second.
fn with_progress<T: Send>(show: bool, label: &'static str, work: impl FnOnce() -> T + Send) -> T {
    if !show {
        return work();
    }
    let (done, wait) = std::sync::mpsc::channel::<()>();
    std::thread::scope(|scope| {
        scope.spawn(move || {
            if wait.recv_timeout(Duration::from_secs(1)).is_ok() {
                return;
            }
            let bar = indicatif::ProgressBar::new_spinner().with_message(label);
            bar.enable_steady_tick(Duration::from_millis(100));
            let _ = wait.recv();
            bar.finish_and_clear();
        });
        let out = work();
        let _ = done.send(());
        out
    })
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let rendered = e.render().to_string();
            let first = rendered
                .lines()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("bad arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("error: {first} (see `planner --help`)");
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // One line: messages never contain newlines, but a path could.
            eprintln!("error: {}", error.to_string().replace('\n', " "));
            ExitCode::from(2)
        }
    }
}
