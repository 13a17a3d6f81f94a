//! Running programs and reading what they print, and the one error type of the xtask.

use std::env;
use std::fmt::Display;
use std::fs::{self, File};
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Why a command failed: main prints it as `xtask <command>: FAILED: <why>` and exits with 1.
#[derive(Debug)]
pub struct Failure(pub String);

pub type Result<T = ()> = std::result::Result<T, Failure>;

/// Returns a [`Failure`] made from a format string.
macro_rules! fail {
    ($($arg:tt)*) => {
        return Err($crate::run::Failure(format!($($arg)*)))
    };
}
pub(crate) use fail;

/// What a program printed on its standard output, and whether it exited with 0.
pub struct Output {
    pub ok: bool,
    /// As text (invalid UTF-8 replaced).
    pub stdout: String,
    /// As printed.
    pub bytes: Vec<u8>,
}

pub trait Run {
    /// Runs it with the standard streams of the xtask; fails unless it exits with 0.
    fn run(&mut self) -> Result;
    /// Runs it with its standard output captured (standard error passed through).
    fn output_of(&mut self) -> Result<Output>;
    /// Its standard output; fails unless it exits with 0.
    fn read(&mut self) -> Result<String>;
    /// Runs it with standard output and error into the file `log`; true if it exited with 0.
    fn log_to(&mut self, log: &Path) -> Result<bool>;
}

fn spawn_error(c: &Command, e: impl Display) -> Failure {
    Failure(format!("cannot run {:?}: {e}", c.get_program()))
}

impl Run for Command {
    fn run(&mut self) -> Result {
        let status = self.status().map_err(|e| spawn_error(self, e))?;
        if !status.success() {
            fail!("{self:?}: {status}");
        }
        Ok(())
    }

    fn output_of(&mut self) -> Result<Output> {
        let out = self
            .stderr(Stdio::inherit())
            .output()
            .map_err(|e| spawn_error(self, e))?;
        Ok(Output {
            ok: out.status.success(),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            bytes: out.stdout,
        })
    }

    fn read(&mut self) -> Result<String> {
        let out = self.output_of()?;
        if !out.ok {
            fail!("{self:?} failed");
        }
        Ok(out.stdout)
    }

    fn log_to(&mut self, log: &Path) -> Result<bool> {
        let (out, err) = log_files(log)?;
        let status = self
            .stdout(out)
            .stderr(err)
            .status()
            .map_err(|e| spawn_error(self, e))?;
        Ok(status.success())
    }
}

fn io_error(path: &Path, e: impl Display) -> Failure {
    Failure(format!("{}: {e}", path.display()))
}

/// The file `log`, created, twice: for a program's standard output and its standard error.
pub fn log_files(log: &Path) -> Result<(File, File)> {
    let file = File::create(log).map_err(|e| io_error(log, e))?;
    let again = file.try_clone().map_err(|e| io_error(log, e))?;
    Ok((file, again))
}

pub fn read_text(path: &Path) -> Result<String> {
    fs::read_to_string(path).map_err(|e| io_error(path, e))
}

pub fn write_text(path: &Path, text: &str) -> Result {
    write_bytes(path, text.as_bytes())
}

pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    fs::read(path).map_err(|e| io_error(path, e))
}

pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result {
    fs::write(path, bytes).map_err(|e| io_error(path, e))
}

pub fn create_dir(path: &Path) -> Result {
    fs::create_dir_all(path).map_err(|e| io_error(path, e))
}

/// Prints the last `n` lines of a log on standard error (the context of a failure).
pub fn print_tail(log: &Path, n: usize) {
    let text = fs::read_to_string(log).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    for line in &lines[lines.len().saturating_sub(n)..] {
        eprintln!("{line}");
    }
}

/// Whether `name` is an executable file in a directory of PATH (the shell's `command -v`).
pub fn has_command(name: &str) -> bool {
    let path = env::var_os("PATH").unwrap_or_default();
    env::split_paths(&path).any(|dir| {
        fs::metadata(dir.join(name))
            .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    })
}

/// The lines of `text` that start with `prefix`, without it, one per line (`sed -n 's/^P//p'`).
pub fn after_prefix(text: &str, prefix: &str) -> String {
    let found: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix(prefix))
        .collect();
    found.join("\n")
}

/// valgrind's callgrind collecting inside `function` only, its counts into `out_file`; the
/// program to measure and any further valgrind options follow.
pub fn callgrind(function: &str, out_file: &Path) -> Command {
    let mut c = Command::new("valgrind");
    c.arg("--tool=callgrind")
        .arg(format!("--toggle-collect={function}"))
        .arg(format!("--callgrind-out-file={}", out_file.display()));
    c
}

/// A scratch directory, removed when dropped.
pub struct ScratchDir(pub PathBuf);

impl ScratchDir {
    pub fn new(name: &str) -> Result<Self> {
        let path = env::temp_dir().join(format!("xtask-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&path);
        create_dir(&path)?;
        Ok(Self(path))
    }

    pub fn join(&self, name: impl AsRef<Path>) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}
