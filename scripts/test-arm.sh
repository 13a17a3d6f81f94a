#!/usr/bin/env bash
# The flight-firmware checks (docs/firmware.md): arc-core and the firmware loop cross-built for
# the Cortex-A9 (Linux, armv7-unknown-linux-gnueabihf) and for bare metal (armv7a-none-eabihf),
# the firmware flown under qemu with the same digest as on the host, the C ABI's header up to
# date and its C test flown under qemu, the controller step proven free of panics (no-panic on
# the host, nm on the linked ARM step), and the cost figures printed. Installs what it needs
# (as root, with apt-get and cargo install) and skips what is already there. Exits non-zero on
# the first failure; called by scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
T0=$(date +%s)
OUT=target/arm-check
mkdir -p "$OUT"
PASSED=0
ok() { PASSED=$((PASSED + 1)); echo "  ok: $*"; }
section() { echo "== test-arm: $* (at $(($(date +%s) - T0)) s)"; }
die() { echo "test-arm: FAILED: $*" >&2; exit 1; }

# cbindgen writes crates/arc-ffi/include/arc_ffi.h. A pinned version installed by
# `cargo install`, not a build-dependency: a build script would compile cbindgen and its
# dependencies into every build of arc-ffi (cargo test, clippy, both cross-builds) and write
# into the source tree from build.rs; as a tool it is built once per machine, and the pin keeps
# the generated text stable, so that the staleness check below compares like with like.
CBINDGEN_VERSION=0.29.4
APT_PACKAGES=(rustc-web cargo-web libstd-rust-web-dev:armhf rust-web-src gcc-arm-linux-gnueabihf
    libc6-dev-armhf-cross binutils-arm-linux-gnueabihf qemu-user valgrind gcc libc6-dev)

section "tools"
cbindgen_pid=
# (No `a | grep -q` here: with pipefail, grep's early exit can fail the writer with SIGPIPE.)
if [ "$(cbindgen --version 2>/dev/null || true)" != "cbindgen $CBINDGEN_VERSION" ]; then
    echo "  installing cbindgen $CBINDGEN_VERSION (cargo install, in the background)"
    cargo install --quiet --locked cbindgen --version "$CBINDGEN_VERSION" >"$OUT/cbindgen-install.log" 2>&1 &
    cbindgen_pid=$!
fi
missing=()
for p in "${APT_PACKAGES[@]}"; do
    [ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)" = "install ok installed" ] || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "  installing with apt-get: ${missing[*]}"
    [ "$(id -u)" = 0 ] || die "run as root to install ${missing[*]}"
    grep -qx armhf <<<"$(dpkg --print-foreign-architectures)" || dpkg --add-architecture armhf
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" \
        >"$OUT/apt-install.log" 2>&1 || { tail -20 "$OUT/apt-install.log"; die "apt-get install"; }
fi
if [ -n "$cbindgen_pid" ]; then
    wait "$cbindgen_pid" || { tail -20 "$OUT/cbindgen-install.log"; die "cargo install cbindgen"; }
fi
qemu_version=$(qemu-arm --version)
echo "  $(/usr/bin/rustc --version) (Debian, for ARM); $(rustc --version) (host);" \
    "${qemu_version%%$'\n'*}; $(cbindgen --version)"

# Debian's compiler for the ARM targets, in a target directory of its own.
dcargo() {
    env -u RUSTC_WRAPPER -u RUSTFLAGS RUSTC=/usr/bin/rustc RUSTDOC=/usr/bin/rustdoc \
        CARGO_TARGET_DIR=target/arm \
        CARGO_TARGET_ARMV7_UNKNOWN_LINUX_GNUEABIHF_LINKER=arm-linux-gnueabihf-gcc \
        CARGO_TARGET_ARMV7_UNKNOWN_LINUX_GNUEABIHF_RUSTFLAGS="-C target-cpu=cortex-a9" \
        CARGO_TARGET_ARMV7A_NONE_EABIHF_RUSTFLAGS="-C target-cpu=cortex-a9" \
        /usr/bin/cargo "$@"
}
LINUX=armv7-unknown-linux-gnueabihf
BARE=armv7a-none-eabihf
BUILD_STD=(-Zbuild-std=core -Zbuild-std-features=compiler-builtins-mem)
QEMU=(qemu-arm -cpu cortex-a9 -L /usr/arm-linux-gnueabihf)

section "the C header is what cbindgen makes of crates/arc-ffi"
cbindgen --quiet --config crates/arc-ffi/cbindgen.toml --crate arc-ffi --output "$OUT/arc_ffi.h"
if ! diff -u crates/arc-ffi/include/arc_ffi.h "$OUT/arc_ffi.h" >"$OUT/header.diff"; then
    cat "$OUT/header.diff"
    die "crates/arc-ffi/include/arc_ffi.h is stale: regenerate it with
    cbindgen --config crates/arc-ffi/cbindgen.toml --crate arc-ffi --output crates/arc-ffi/include/arc_ffi.h"
fi
ok "crates/arc-ffi/include/arc_ffi.h is up to date"

section "builds (host: profile firmware; ARM: Debian's rustc, -C target-cpu=cortex-a9)"
cargo build --quiet --profile firmware -p arc-firmware -p arc-ffi
ok "host (x86_64): arc-firmware, libarc_ffi.a"
dcargo build --quiet --profile firmware --target $LINUX -p arc-core --no-default-features
dcargo build --quiet --profile firmware --target $LINUX -p arc-firmware -p arc-ffi
ok "$LINUX: arc-core (no_std), arc-firmware, libarc_ffi.a"
RUSTC_BOOTSTRAP=1 dcargo build --quiet --profile firmware --target $BARE "${BUILD_STD[@]}" --lib \
    -p arc-core -p arc-firmware -p arc-ffi --no-default-features --features arc-ffi/panic-handler
ok "$BARE (core only, built from source): arc-core, the arc-firmware loop, libarc_ffi.a"
HOST_FW=target/firmware/arc-firmware
ARM_FW=target/arm/$LINUX/firmware/arc-firmware
HOST_LIB=target/firmware/libarc_ffi.a
ARM_LIB=target/arm/$LINUX/firmware/libarc_ffi.a
BARE_LIB=target/arm/$BARE/firmware/libarc_ffi.a

section "the paper's flight, x86_64 against the Cortex-A9 under qemu"
digest() { sed -n 's/^digest: //p' "$1"; }
"$HOST_FW" >"$OUT/firmware-host.txt"
"${QEMU[@]}" "$ARM_FW" >"$OUT/firmware-arm.txt"
sed 's/^/  host: /' "$OUT/firmware-host.txt"
[ -n "$(digest "$OUT/firmware-host.txt")" ] || die "no digest from $HOST_FW"
[ "$(digest "$OUT/firmware-host.txt")" = "$(digest "$OUT/firmware-arm.txt")" ] \
    || { cat "$OUT/firmware-arm.txt"; die "the ARM firmware's digest differs from the host's"; }
cmp -s "$OUT/firmware-host.txt" "$OUT/firmware-arm.txt" || die "the ARM firmware printed other numbers"
ok "arc-firmware: digest $(digest "$OUT/firmware-host.txt") on x86_64 and on the Cortex-A9, every line the same"

section "the C ABI from C (crates/arc-ffi/c/flight_test.c)"
CFLAGS=(-std=c11 -O2 -ffp-contract=off -Wall -Wextra -Werror -Icrates/arc-ffi/include)
gcc "${CFLAGS[@]}" crates/arc-ffi/c/flight_test.c "$HOST_LIB" -lm -lpthread -ldl -o "$OUT/flight_test-host"
# Static: qemu-arm 7.2 with the dynamic armhf loader crashes in pthread_create.
arm-linux-gnueabihf-gcc "${CFLAGS[@]}" -mcpu=cortex-a9 -mfpu=neon -mfloat-abi=hard -static \
    -Wl,--gc-sections crates/arc-ffi/c/flight_test.c "$ARM_LIB" -lm -lpthread -ldl \
    -o "$OUT/flight_test-arm" >"$OUT/c-link-arm.log" 2>&1 || { cat "$OUT/c-link-arm.log"; die "C link"; }
"$OUT/flight_test-host" >"$OUT/c-host.txt" || { cat "$OUT/c-host.txt"; die "C test on the host"; }
"${QEMU[@]}" "$OUT/flight_test-arm" >"$OUT/c-arm.txt" || { cat "$OUT/c-arm.txt"; die "C test under qemu"; }
sed 's/^/  arm: /' "$OUT/c-arm.txt"
for f in c-host c-arm; do
    [ "$(digest "$OUT/$f.txt")" = "$(digest "$OUT/firmware-host.txt")" ] \
        || die "$f: the C program's digest differs from the Rust firmware's"
done
ok "C test: passed on x86_64 and on the Cortex-A9, digest equal to the Rust firmware's"

section "no panic in the controller step, on the host (no-panic, fat LTO)"
cargo run --quiet --profile nopanic -p arc-nopanic --features prove | sed 's/^/  /'
ok "arc-nopanic: linked with #[no_panic] on ArcController::step, reset and the C ABI's controller functions"
if cargo build --quiet --profile nopanic -p arc-nopanic --features negative-control >"$OUT/nopanic-control.log" 2>&1; then
    die "the no-panic negative control linked: the proof above would prove nothing"
fi
grep -q 'detected panic in function `may_panic`' "$OUT/nopanic-control.log" \
    || { tail -20 "$OUT/nopanic-control.log"; die "the negative control failed for another reason"; }
ok "negative control: a function that can panic fails to link under #[no_panic]"

section "no panic reachable in the linked ARM step (profile firmware, panic = abort)"
# Link only what the roots reach (ld --gc-sections, entry = the first root) out of the ARM
# staticlib, then look for any symbol of the panic machinery with nm. Undefined references may
# only be the C library's mem* functions and the EHABI personality routines named by unwind
# tables (.ARM.exidx), which nothing calls.
PANIC_RE='panic|begin_unwind|unwrap_failed|expect_failed|slice_(start_|end_)?index|assert_failed|_Unwind_|abort|__rust_alloc|__rust_dealloc|malloc|free$'
closure() { # ARCHIVE ELF ROOT...  (CHECK_UNDEFINED=0 to skip the check of undefined references)
    local a=$1 elf=$2
    shift 2
    local us=()
    for r in "$@"; do us+=(-u "$r"); done
    arm-linux-gnueabihf-ld --gc-sections --unresolved-symbols=report-all -e "$1" "${us[@]}" \
        -o "$elf" "$a" >"$elf.ld.log" 2>&1 || true
    arm-linux-gnueabihf-ld --gc-sections --unresolved-symbols=ignore-all -e "$1" "${us[@]}" \
        -Map="$elf.map" -o "$elf" "$a"
    arm-linux-gnueabihf-nm "$elf" >"$elf.nm"
    for r in "$@"; do
        grep -qE " [TW] $r\$" "$elf.nm" || die "$elf: root $r not linked"
    done
    [ "${CHECK_UNDEFINED:-1}" = 1 ] || return 0
    local bad other
    bad=$(sed -n "s/.*(\(\.[^)+]*\)[^)]*): undefined reference to \`\(.*\)'$/\1 \2/p" "$elf.ld.log" \
        | grep -vE '^\.ARM\.exidx[^ ]* __aeabi_unwind_cpp_pr[012]$' \
        | grep -vE ' (memset|memcpy|memmove|memcmp|bcmp)$' || true)
    [ -z "$bad" ] || die "$elf: unexpected undefined references: $bad"
    other=$(grep -v -e "undefined reference" -e "in function" "$elf.ld.log" || true)
    [ -z "$other" ] || { cat "$elf.ld.log"; die "$elf: ld complained"; }
}
panics() { arm-linux-gnueabihf-nm -C "$1" | grep -E "$PANIC_RE" | grep -vE ' U __aeabi_unwind_cpp_pr[012]$' || true; }
HEADER_FNS=$(grep -oE '\barc_[a-z0-9_]+\(' crates/arc-ffi/include/arc_ffi.h | tr -d '(' | sort -u)
for lib in "$ARM_LIB" "$BARE_LIB"; do
    tag=$([ "$lib" = "$ARM_LIB" ] && echo linux || echo bare)
    EXPORTED=$(arm-linux-gnueabihf-nm --defined-only "$lib" 2>/dev/null | awk '$2=="T" && $3 ~ /^arc_/ {print $3}' | sort -u)
    [ "$EXPORTED" = "$HEADER_FNS" ] || die "$lib: exported functions differ from the header's"
    CONTROLLER=$(echo "$EXPORTED" | grep -E '^arc_controller_|^arc_ffi_|^arc_config_|^arc_vehicle_')
    closure "$lib" "$OUT/step-$tag.elf" arc_controller_step
    closure "$lib" "$OUT/controller-$tag.elf" $CONTROLLER
    closure "$lib" "$OUT/abi-$tag.elf" $EXPORTED
    for elf in step controller abi; do
        p=$(panics "$OUT/$elf-$tag.elf")
        [ -z "$p" ] || { echo "$p"; die "$OUT/$elf-$tag.elf: panic machinery reachable"; }
    done
    # The check must see panic machinery when it is there: add a root inside core::panicking.
    control=$(arm-linux-gnueabihf-nm --defined-only "$lib" 2>/dev/null | awk '$2=="T" && /panicking/ && !n++ {print $3}')
    [ -n "$control" ] || die "$lib: no core::panicking symbol to run the control with"
    CHECK_UNDEFINED=0 closure "$lib" "$OUT/control-$tag.elf" arc_controller_step "$control"
    [ -n "$(panics "$OUT/control-$tag.elf")" ] || die "control: nm saw no panic symbol beside $control"
    ok "$tag ($lib): no panic symbol reachable from arc_controller_step, from the $(echo $CONTROLLER | wc -w) controller functions, from all $(echo $EXPORTED | wc -w) exported functions (control with $control: found)"
done
bare_undef=$(grep -c "undefined reference" "$OUT/abi-bare.elf.ld.log" || true)
[ "$bare_undef" = 0 ] || die "bare metal: the ABI needs symbols from outside: $(cat "$OUT/abi-bare.elf.ld.log")"
data_bss=$(arm-linux-gnueabihf-size -A "$OUT/abi-bare.elf" | awk '$1 ~ /^\.(data|bss|tdata|tbss)/ {s += $2} END {print s + 0}')
[ "$data_bss" = 0 ] || die "bare metal: the ABI has $data_bss bytes of static data"
ok "bare metal: all of the C ABI links with nothing from outside and has no .data or .bss (no global state)"

section "cost of one controller step (docs/firmware.md, Cost)"
valgrind --tool=callgrind --toggle-collect=arc_controller_step --callgrind-out-file="$OUT/callgrind.out" \
    "$OUT/flight_test-host" 30 15 flight >"$OUT/callgrind.txt" 2>&1
periods=$(sed -n 's/^periods flown: //p' "$OUT/callgrind.txt")
ir=$(sed -n 's/.*Collected : *\([0-9]*\).*/\1/p' "$OUT/callgrind.txt")
[ -n "$ir" ] && [ "$periods" = 30000 ] || { cat "$OUT/callgrind.txt"; die "callgrind"; }
echo "  x86_64, callgrind: $ir instructions in $periods calls of arc_controller_step = $((ir / periods)).$(( (ir % periods) * 10 / periods )) per step"
valgrind --tool=callgrind --toggle-collect='arc_firmware::control' --callgrind-out-file="$OUT/callgrind-rust.out" \
    "$HOST_FW" >"$OUT/callgrind-rust.txt" 2>&1
ir_rust=$(sed -n 's/.*Collected : *\([0-9]*\).*/\1/p' "$OUT/callgrind-rust.txt")
[ -n "$ir_rust" ] || { cat "$OUT/callgrind-rust.txt"; die "callgrind (Rust API)"; }
echo "  x86_64, callgrind: $ir_rust instructions in 30000 calls of ArcController::step (Rust API, no C ABI) = $((ir_rust / 30000)).$(( (ir_rust % 30000) * 10 / 30000 )) per step"
python3 scripts/arm-step-instructions.py "$OUT/flight_test-arm" fly arc_controller_step 1 0.5 flight \
    >"$OUT/arm-instructions.txt"
sed -n '1,3s/^/  ARMv7 (qemu): /p' "$OUT/arm-instructions.txt"
arm_max=$(sed -n 's/.* ARM instructions per call (min [0-9]*, max \([0-9]*\)).*/\1/p' "$OUT/arm-instructions.txt")
[ -n "$arm_max" ] || { cat "$OUT/arm-instructions.txt"; die "no ARM instruction count"; }
awk -v n="$arm_max" 'BEGIN { c = 2.0; us = n * c / 1000;
    printf "  ESTIMATE for a 1 GHz Cortex-A9, longest step (%d instructions) at an assumed %.1f cycles per instruction: %.2f us = %.2f %% of the 1 ms period\n", n, c, us, us / 10 }'
for tag in linux bare; do
    text=$(arm-linux-gnueabihf-size -A "$OUT/step-$tag.elf" | awk '$1==".text" {print $2}')
    ro=$(arm-linux-gnueabihf-size -A "$OUT/step-$tag.elf" | awk '$1==".rodata" {print $2}')
    echo "  code reachable from arc_controller_step ($tag): .text $text bytes, .rodata ${ro:-0} bytes"
done
sed -n 's/^memory: /  memory (Cortex-A9): /p' "$OUT/c-arm.txt"
sed -n 's/^memory: /  memory (x86_64): /p' "$OUT/c-host.txt"
sed -n 's/^stack: /  stack (Cortex-A9, qemu): /p' "$OUT/c-arm.txt"
sed -n 's/^stack: /  stack (x86_64): /p' "$OUT/c-host.txt"

echo "== test-arm: $PASSED passed, 0 failed ($(($(date +%s) - T0)) s)"
