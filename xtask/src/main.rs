//! `cargo xtask <command>`: the project's own tooling, in Rust (.cargo/config.toml has the
//! alias). scripts/test.sh runs `cargo xtask all` after the tests of the workspace.
//!
//! The targets, toolchains, flags and packages are data (targets.rs); each command is a module.

mod arm;
mod budgets;
mod fuzz;
mod install;
mod run;
mod targets;
mod trace;

use std::env;
use std::path::Path;
use std::process::ExitCode;

use run::{Failure, Result};

const USAGE: &str = "\
usage: cargo xtask <command> [args]

commands:
    arm                 the flight-firmware checks (docs/firmware.md): cross-builds for the
                        Cortex-A9, the firmware and the C test under qemu with the host's digest,
                        the C header up to date, no panic in the step, the cost figures
    budgets [case ...]  instruction counts under callgrind against benches/budgets.toml
                        (default: every case)
    fuzz [target ...]   replay the committed corpus, then fuzz each target for FUZZ_SECONDS
                        seconds (default 30; 0: replay only); default: every target
    all                 arm, fuzz and budgets, as scripts/test.sh runs them
    arm-instructions EXE CALLER CALLEE [ARGS ...]
                        the ARM instructions of each call of CALLEE from CALLER in the static
                        ARM program EXE run under qemu (mean, min, max, mix, by function)

Each installs what it needs (apt-get, cargo install; as root) and stops at the first failure.";

type Command = fn(&[String]) -> Result;

const COMMANDS: [(&str, Command); 4] = [
    ("arm", arm::run),
    ("fuzz", fuzz::run),
    ("budgets", budgets::run),
    ("arm-instructions", trace::run),
];

/// What `all` runs, in this order (scripts/test.sh's).
const ALL: [&str; 3] = ["arm", "fuzz", "budgets"];

fn run(name: &str, command: Command, args: &[String]) -> bool {
    match command(args) {
        Ok(()) => true,
        Err(Failure(why)) => {
            eprintln!("xtask {name}: FAILED: {why}");
            false
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = env::args().skip(1).collect();
    // The workspace's root, wherever cargo was started.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap_or(Path::new("."));
    if let Err(e) = env::set_current_dir(root) {
        eprintln!("xtask: cannot enter {}: {e}", root.display());
        return ExitCode::FAILURE;
    }
    let ok = match args.split_first() {
        Some((name, rest)) if name == "all" && rest.is_empty() => COMMANDS
            .iter()
            .filter(|(name, _)| ALL.contains(name))
            .all(|(name, command)| run(name, *command, &[])),
        Some((name, rest)) => match COMMANDS.iter().find(|(n, _)| n == name) {
            Some((name, command)) => run(name, *command, rest),
            None => {
                let help = matches!(name.as_str(), "help" | "-h" | "--help");
                println!("{USAGE}");
                return if help {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(2)
                };
            }
        },
        None => {
            eprintln!("{USAGE}");
            return ExitCode::from(2);
        }
    };
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
