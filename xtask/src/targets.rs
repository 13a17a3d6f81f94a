//! What the checks build for and with, as data: the Cortex-A9 targets and how cargo is told
//! about them, the toolchains, the C flags, the runner, the pinned tools, the Debian packages,
//! the fuzz build. The commands (arm.rs, fuzz.rs, budgets.rs) read these and name no triple,
//! flag or package of their own.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A Rust target of the firmware checks.
pub struct Target {
    pub triple: &'static str,
    /// Its short name in the file names and messages of the checks.
    pub tag: &'static str,
    /// RUSTFLAGS for this target only (cargo's `CARGO_TARGET_<TRIPLE>_RUSTFLAGS`).
    pub rustflags: &'static str,
    /// The linker of its programs (`CARGO_TARGET_<TRIPLE>_LINKER`); none for a library-only target.
    pub linker: Option<&'static str>,
    /// Cargo's flags to build `core` from source when the toolchain has no prebuilt one for
    /// the target (they are `-Z` flags: the build runs with RUSTC_BOOTSTRAP=1).
    pub build_std: &'static [&'static str],
}

/// The Cortex-A9 under Linux (the QBall2's flight computer): std from Debian's armhf packages.
pub const CORTEX_A9_LINUX: Target = Target {
    triple: "armv7-unknown-linux-gnueabihf",
    tag: "linux",
    rustflags: "-C target-cpu=cortex-a9",
    linker: Some("arm-linux-gnueabihf-gcc"),
    build_std: &[],
};

/// The Cortex-A9 on bare metal: core only, built from Debian's rust-web-src.
pub const CORTEX_A9_BARE: Target = Target {
    triple: "armv7a-none-eabihf",
    tag: "bare",
    rustflags: "-C target-cpu=cortex-a9",
    linker: None,
    build_std: &[
        "-Zbuild-std=core",
        "-Zbuild-std-features=compiler-builtins-mem",
    ],
};

/// Every ARM target; cargo is told about all of them on every ARM build.
pub const ARM_TARGETS: [&Target; 2] = [&CORTEX_A9_LINUX, &CORTEX_A9_BARE];

/// The cargo profile of the firmware builds (panic = "abort"; the top-level Cargo.toml).
pub const FIRMWARE_PROFILE: &str = "firmware";

impl Target {
    /// Where a build in the profile `firmware` leaves its artefacts.
    pub fn firmware_dir(&self) -> PathBuf {
        Path::new(DEBIAN_RUST.target_dir)
            .join(self.triple)
            .join(FIRMWARE_PROFILE)
    }

    /// The key of cargo's per-target variables, `CARGO_TARGET_<KEY>_*`.
    fn cargo_key(&self) -> String {
        self.triple.to_uppercase().replace(['-', '.'], "_")
    }
}

/// A Rust toolchain that is not rustup's.
pub struct Toolchain {
    pub rustc: &'static str,
    pub rustdoc: &'static str,
    pub cargo: &'static str,
    /// Its own target directory, so that its builds and rustup's never mix.
    pub target_dir: &'static str,
}

/// Debian's Rust, for the ARM targets: the machine's rustup has only the x86_64 std.
pub const DEBIAN_RUST: Toolchain = Toolchain {
    rustc: "/usr/bin/rustc",
    rustdoc: "/usr/bin/rustdoc",
    cargo: "/usr/bin/cargo",
    target_dir: "target/arm",
};

impl Toolchain {
    /// This toolchain's cargo, told about every ARM target, with no wrapper and no RUSTFLAGS
    /// of the caller's.
    pub fn cargo(&self) -> Command {
        let mut c = Command::new(self.cargo);
        c.env_remove("RUSTC_WRAPPER")
            .env_remove("RUSTFLAGS")
            .env("RUSTC", self.rustc)
            .env("RUSTDOC", self.rustdoc)
            .env("CARGO_TARGET_DIR", self.target_dir);
        for t in ARM_TARGETS {
            let key = t.cargo_key();
            if let Some(linker) = t.linker {
                c.env(format!("CARGO_TARGET_{key}_LINKER"), linker);
            }
            c.env(format!("CARGO_TARGET_{key}_RUSTFLAGS"), t.rustflags);
        }
        c
    }

    /// `cargo build --quiet --profile firmware --target T` with `args`.
    pub fn build_firmware(&self, t: &Target, args: &[&str]) -> Command {
        let mut c = self.cargo();
        c.args([
            "build",
            "--quiet",
            "--profile",
            FIRMWARE_PROFILE,
            "--target",
            t.triple,
        ]);
        if !t.build_std.is_empty() {
            c.env("RUSTC_BOOTSTRAP", "1").args(t.build_std);
        }
        c.args(args);
        c
    }
}

/// The GNU tools for the Cortex-A9 (gcc, binutils) and how its Linux programs run on this
/// machine.
pub struct Cross {
    pub prefix: &'static str,
    /// gcc's flags for the Cortex-A9, after the common [`C_FLAGS`]. Static: qemu-arm 7.2 with
    /// the dynamic armhf loader crashes in pthread_create.
    pub cflags: &'static [&'static str],
    /// qemu for the Cortex-A9: runs its Linux programs here.
    pub qemu: &'static [&'static str],
    /// Where qemu finds the ARM C library of dynamically linked programs (its -L).
    pub sysroot: &'static str,
}

pub const CORTEX_A9: Cross = Cross {
    prefix: "arm-linux-gnueabihf-",
    cflags: &[
        "-mcpu=cortex-a9",
        "-mfpu=neon",
        "-mfloat-abi=hard",
        "-static",
    ],
    qemu: &["qemu-arm", "-cpu", "cortex-a9"],
    sysroot: "/usr/arm-linux-gnueabihf",
};

impl Cross {
    /// One of the cross tools: `tool("nm")` is arm-linux-gnueabihf-nm.
    pub fn tool(&self, name: &str) -> Command {
        Command::new(format!("{}{name}", self.prefix))
    }

    /// `program` run under qemu.
    pub fn run(&self, program: impl AsRef<Path>) -> Command {
        let mut c = Command::new(self.qemu[0]);
        c.args(&self.qemu[1..])
            .args(["-L", self.sysroot])
            .arg(program.as_ref());
        c
    }
}

/// gcc's flags for the C test of the C ABI (crates/arc-ffi/c/flight_test.c), on both machines.
pub const C_FLAGS: &[&str] = &[
    "-std=c11",
    "-O2",
    "-ffp-contract=off",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-Icrates/arc-ffi/include",
];

/// The libraries the C test links with, after the staticlib.
pub const C_LIBS: &[&str] = &["-lm", "-lpthread", "-ldl"];

/// A tool installed with `cargo install --locked` at an exact version.
pub struct Pinned {
    pub krate: &'static str,
    pub version: &'static str,
}

/// cbindgen writes crates/arc-ffi/include/arc_ffi.h. A pinned version installed by `cargo
/// install`, not a build-dependency: a build script would compile cbindgen and its dependencies
/// into every build of arc-ffi (cargo test, clippy, both cross-builds) and write into the source
/// tree from build.rs; as a tool it is built once per machine, and the pin keeps the generated
/// text stable, so that the staleness check compares like with like.
pub const CBINDGEN: Pinned = Pinned {
    krate: "cbindgen",
    version: "0.29.4",
};

/// Debian's packages for the ARM checks: its Rust with the armhf std and the source of core,
/// the cross gcc and binutils, qemu, valgrind, and the host's C compiler.
pub const ARM_PACKAGES: &[&str] = &[
    "rustc-web",
    "cargo-web",
    "libstd-rust-web-dev:armhf",
    "rust-web-src",
    "gcc-arm-linux-gnueabihf",
    "libc6-dev-armhf-cross",
    "binutils-arm-linux-gnueabihf",
    "qemu-user",
    "valgrind",
    "gcc",
    "libc6-dev",
];

/// The fuzz build (fuzz/, its own workspace): libFuzzer's coverage instrumentation from stable
/// rustc flags, as `cargo fuzz build --sanitizer none` passes them, and `--cfg fuzzing` as cargo
/// fuzz sets it; no nightly feature (no -Z flag, no sanitizer) is needed for safe Rust.
pub struct FuzzBuild {
    pub dir: &'static str,
    pub targets: &'static [&'static str],
    pub rustflags: &'static [&'static str],
    /// Its target directory, under the workspace's.
    pub target_dir: &'static str,
}

pub const FUZZ: FuzzBuild = FuzzBuild {
    dir: "fuzz",
    targets: &["arc_step", "px4_step", "plant_step"],
    rustflags: &[
        "--cfg fuzzing",
        "-C passes=sancov-module",
        "-C llvm-args=-sanitizer-coverage-level=4",
        "-C llvm-args=-sanitizer-coverage-inline-8bit-counters",
        "-C llvm-args=-sanitizer-coverage-pc-table",
        "-C llvm-args=-sanitizer-coverage-trace-compares",
    ],
    target_dir: "target/fuzz",
};
