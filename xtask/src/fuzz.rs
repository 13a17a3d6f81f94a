//! `cargo xtask fuzz [target ...]`: coverage-guided fuzzing of the controller step and the
//! plant step (fuzz/, libFuzzer through the libfuzzer-sys crate) on the stable toolchain; the
//! build is described in targets.rs (FUZZ). libfuzzer-sys builds libFuzzer itself with the C++
//! compiler.
//!
//! 1. installs what is missing (a C++ compiler; the crates come with cargo) and builds the
//!    targets into target/fuzz (quick when already built);
//! 2. replays the committed corpus fuzz/corpus/<target>/ (every input once);
//! 3. fuzzes each target for FUZZ_SECONDS seconds (default 30), starting from that corpus; new
//!    inputs go to a scratch directory, never into the committed corpus.
//!
//! Fails on the first crash (a panic or a failed assertion), after printing the input (hex and
//! base64), where it was saved, and its backtrace.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use regex::Regex;

use crate::install;
use crate::run::{
    after_prefix, create_dir, has_command, print_tail, read_text, Failure, Result, Run, ScratchDir,
};
use crate::targets::FUZZ;

const DEFAULT_SECONDS: u64 = 30;

pub fn run(args: &[String]) -> Result {
    let seconds = match env::var("FUZZ_SECONDS") {
        Ok(s) => s
            .parse::<u64>()
            .map_err(|_| Failure(format!("FUZZ_SECONDS={s}: not a number of seconds")))?,
        Err(_) => DEFAULT_SECONDS,
    };
    let targets: Vec<&str> = if args.is_empty() {
        FUZZ.targets.to_vec()
    } else {
        args.iter().map(String::as_str).collect()
    };
    if !has_command("c++") {
        println!("fuzz: installing a C++ compiler (g++) for libFuzzer");
        install::apt(&["g++"], Path::new("target/apt-install-g++.log"))?;
    }
    let root = env::current_dir().map_err(|e| Failure(format!("the current directory: {e}")))?;
    let host = after_prefix(&Command::new("rustc").arg("-vV").read()?, "host: ");
    let rustc = Command::new("rustc").arg("--version").read()?;
    let target_dir = root.join(FUZZ.target_dir);
    println!(
        "== fuzz: build ({}; {})",
        targets.join(" "),
        rustc.trim_end()
    );
    // --target keeps the flags off build scripts.
    Command::new("cargo")
        .current_dir(FUZZ.dir)
        .env("CARGO_TARGET_DIR", &target_dir)
        .env("RUSTFLAGS", FUZZ.rustflags.join(" "))
        .args(["build", "--quiet", "--release", "--target", &host, "--bins"])
        .run()?;
    let bin = target_dir.join(&host).join("release");
    let work = ScratchDir::new("fuzz")?;
    let cov = Regex::new(r"cov: [0-9]*").map_err(|e| Failure(e.to_string()))?;
    for t in targets {
        let exe = bin.join(t);
        let corpus = Path::new(FUZZ.dir).join("corpus").join(t);
        let fresh = work.join(format!("corpus-{t}"));
        let artifacts = work.join(format!("artifacts-{t}"));
        create_dir(&fresh)?;
        create_dir(&artifacts)?;
        let prefix = format!("-artifact_prefix={}/", artifacts.display());
        println!(
            "== fuzz: {t}: replay the committed corpus ({} inputs)",
            count_files(&corpus)?
        );
        // -runs=0: execute every input of the corpus once, then stop.
        let log = work.join(format!("replay-{t}.log"));
        if !Command::new(&exe)
            .arg("-runs=0")
            .arg(&prefix)
            .arg(&corpus)
            .log_to(&log)?
        {
            print_tail(&log, 40);
            return Err(crashed(t, &exe, &artifacts, &work));
        }
        if seconds == 0 {
            continue;
        }
        println!("== fuzz: {t}: {seconds} s");
        let log = work.join(format!("fuzz-{t}.log"));
        let survived = Command::new(&exe)
            .arg(format!("-max_total_time={seconds}"))
            .args([
                "-timeout=10",
                "-rss_limit_mb=2048",
                "-max_len=4096",
                "-print_final_stats=1",
            ])
            .arg(&prefix)
            .arg(&fresh)
            .arg(&corpus)
            .log_to(&log)?;
        if !survived {
            print_tail(&log, 40);
            return Err(crashed(t, &exe, &artifacts, &work));
        }
        let text = read_text(&log)?;
        let runs = after_prefix(&text, "stat::number_of_executed_units:");
        let runs = runs.trim_start();
        let coverage = cov.find_iter(&text).last().map_or("cov: ?", |m| m.as_str());
        println!(
            "fuzz: {t}: {} inputs, {coverage}, no crash",
            if runs.is_empty() { "?" } else { runs }
        );
    }
    Ok(())
}

/// The number of files under `dir`, at any depth.
fn count_files(dir: &Path) -> Result<usize> {
    let entries = fs::read_dir(dir).map_err(|e| Failure(format!("{}: {e}", dir.display())))?;
    let mut n = 0;
    for e in entries {
        let path = e
            .map_err(|e| Failure(format!("{}: {e}", dir.display())))?
            .path();
        if path.is_dir() {
            n += count_files(&path)?;
        } else if path.is_file() {
            n += 1;
        }
    }
    Ok(n)
}

/// Reports the newest input in `artifacts` (the crash): keeps it under target/fuzz/artifacts,
/// prints it and the target's backtrace on it.
fn crashed(t: &str, exe: &Path, artifacts: &Path, work: &ScratchDir) -> Failure {
    eprintln!("fuzz: {t} CRASHED");
    let newest: Option<PathBuf> = fs::read_dir(artifacts)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| Some((e.metadata().ok()?.modified().ok()?, e.path())))
        .max()
        .map(|(_, p)| p);
    let Some(input) = newest else {
        return Failure(format!("{t} crashed (no input saved)"));
    };
    let name = input
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let kept_dir = Path::new(FUZZ.target_dir).join("artifacts").join(t);
    let kept = kept_dir.join(&name);
    let bytes = fs::read(&input).unwrap_or_default();
    if create_dir(&kept_dir).is_ok() && fs::copy(&input, &kept).is_ok() {
        eprintln!("fuzz: input kept in {}", kept.display());
    }
    eprintln!("fuzz: input (hex): {}", hex(&bytes));
    eprintln!("fuzz: input (base64): {}", base64(&bytes));
    eprintln!("fuzz: replay with: {} {}", exe.display(), kept.display());
    eprintln!("fuzz: backtrace:");
    let log = work.join(format!("backtrace-{t}.log"));
    let _ = Command::new(exe)
        .env("RUST_BACKTRACE", "1")
        .arg(&input)
        .log_to(&log);
    for line in read_text(&log).unwrap_or_default().lines() {
        if !line.starts_with("INFO:") && !line.starts_with("WARNING: Failed to find") {
            eprintln!("{line}");
        }
    }
    Failure(format!("{t} crashed"))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                s.push(char::from(ALPHABET[(n >> (18 - 6 * i) & 63) as usize]));
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_and_base64_as_od_and_base64_print_them() {
        assert_eq!(hex(&[0, 0xab, 0x10]), "00ab10");
        for (input, want) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
        ] {
            assert_eq!(base64(input.as_bytes()), want);
        }
        assert_eq!(base64(&[0xff, 0xfe, 0xfd]), "//79");
    }
}
