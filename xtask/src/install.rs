//! Installing what the checks need on a fresh Debian machine (as root), and nothing when it is
//! already there.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Child, Command, Stdio};

use crate::run::{fail, log_files, print_tail, Failure, Result, Run};
use crate::targets::Pinned;

fn installed(package: &str) -> bool {
    Command::new("dpkg-query")
        .args(["-W", "-f=${Status}", package])
        .stderr(Stdio::null())
        .output()
        .is_ok_and(|o| o.stdout == b"install ok installed")
}

/// Installs with apt-get those of `packages` that are not installed, the output into `log`. A
/// package of a foreign architecture (`name:armhf`) adds that architecture to dpkg first.
pub fn apt(packages: &[&str], log: &Path) -> Result {
    let missing: Vec<&str> = packages.iter().copied().filter(|p| !installed(p)).collect();
    if missing.is_empty() {
        return Ok(());
    }
    let names = missing.join(" ");
    println!("  installing with apt-get: {names}");
    if Command::new("id").arg("-u").read()?.trim() != "0" {
        fail!("run as root to install {names}");
    }
    let foreign = Command::new("dpkg")
        .arg("--print-foreign-architectures")
        .read()?;
    let archs: BTreeSet<&str> = missing
        .iter()
        .filter_map(|p| p.split_once(':'))
        .map(|(_, a)| a)
        .collect();
    for arch in archs {
        if !foreign.lines().any(|l| l == arch) {
            Command::new("dpkg")
                .args(["--add-architecture", arch])
                .run()?;
        }
    }
    Command::new("apt-get").args(["update", "-qq"]).run()?;
    let ok = Command::new("apt-get")
        .env("DEBIAN_FRONTEND", "noninteractive")
        .args(["install", "-y", "-qq", "--no-install-recommends"])
        .args(&missing)
        .log_to(log)?;
    if !ok {
        print_tail(log, 20);
        fail!("apt-get install {names}");
    }
    Ok(())
}

/// A `cargo install` running in the background.
pub struct Installing {
    child: Child,
    what: String,
    log: std::path::PathBuf,
}

/// Starts `cargo install --locked` of the pinned tool in the background, unless `<tool>
/// --version` already says that version; the output into `log`.
pub fn cargo_install(tool: &Pinned, log: &Path) -> Result<Option<Installing>> {
    let want = format!("{} {}", tool.krate, tool.version);
    let have = Command::new(tool.krate)
        .arg("--version")
        .stderr(Stdio::null())
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim_end().to_owned())
        .unwrap_or_default();
    if have == want {
        return Ok(None);
    }
    println!("  installing {want} (cargo install, in the background)");
    let (out, err) = log_files(log)?;
    let child = Command::new("cargo")
        .args([
            "install",
            "--quiet",
            "--locked",
            tool.krate,
            "--version",
            tool.version,
        ])
        .stdout(out)
        .stderr(err)
        .spawn()
        .map_err(|e| Failure(format!("cannot run cargo install: {e}")))?;
    Ok(Some(Installing {
        child,
        what: format!("cargo install {}", tool.krate),
        log: log.to_owned(),
    }))
}

impl Installing {
    /// Waits for it; fails unless it installed.
    pub fn wait(mut self) -> Result {
        let status = self
            .child
            .wait()
            .map_err(|e| Failure(format!("{}: {e}", self.what)))?;
        if !status.success() {
            print_tail(&self.log, 20);
            fail!("{}", self.what);
        }
        Ok(())
    }

    /// Stops it (another step failed first).
    pub fn abandon(mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
