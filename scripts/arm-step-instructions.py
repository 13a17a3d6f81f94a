#!/usr/bin/env python3
"""Count the ARM instructions one call of a function executes, under qemu-arm.

    scripts/arm-step-instructions.py EXE CALLER CALLEE [ARGS...]

Runs the statically linked ARM program EXE (with ARGS) under `qemu-arm -cpu cortex-a9
-one-insn-per-tb -d exec,nochain`, so that qemu logs every guest instruction it executes, and
counts the instructions from each entry into CALLEE (a symbol) until control is back in CALLER
(the symbol of the function that calls it), i.e. CALLEE and everything it calls. Prints the
number of calls, the mean, min and max instructions per call, the mix of mnemonics and the
share of each function. qemu is not cycle-accurate: these are executed instructions, not time.

Used by scripts/test-arm.sh with crates/arc-ffi/c/flight_test.c (CALLER fly, CALLEE
arc_controller_step); docs/firmware.md, section Cost, quotes its output.
"""
import bisect
import collections
import re
import subprocess
import sys


def symbols(exe):
    """Sorted (address, size, name) of the functions of EXE."""
    out = subprocess.run(["arm-linux-gnueabihf-nm", "-S", "-C", "--defined-only", exe],
                         capture_output=True, text=True, check=True).stdout
    syms = []
    for line in out.splitlines():
        m = re.match(r"([0-9a-f]+) ([0-9a-f]+) [tTwW] (.*)", line)
        if m:
            syms.append((int(m.group(1), 16), int(m.group(2), 16), m.group(3)))
    syms.sort()
    return syms


def mnemonics(exe):
    out = subprocess.run(["arm-linux-gnueabihf-objdump", "-d", "--no-show-raw-insn", exe],
                         capture_output=True, text=True, check=True).stdout
    mn = {}
    for line in out.splitlines():
        m = re.match(r"\s+([0-9a-f]+):\s+(\S+)", line)
        if m:
            mn[int(m.group(1), 16)] = m.group(2)
    return mn


def qemu_supports(flag):
    h = subprocess.run(["qemu-arm", "-h"], capture_output=True, text=True).stdout
    return flag in h


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    exe, caller, callee, args = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    syms = symbols(exe)
    by_name = {name: (addr, size) for addr, size, name in syms}
    if caller not in by_name or callee not in by_name:
        sys.exit(f"{caller} or {callee} not found in {exe}")
    entry = by_name[callee][0]
    lo, size = by_name[caller]
    hi = lo + size
    starts = [s[0] for s in syms]
    mn = mnemonics(exe)
    # qemu 7.2 calls it -singlestep; later versions -one-insn-per-tb.
    one = "-one-insn-per-tb" if qemu_supports("-one-insn-per-tb") else "-singlestep"
    cmd = ["qemu-arm", "-cpu", "cortex-a9", one, "-d", "exec,nochain", "-D", "/dev/stderr",
           exe] + args
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    inside = False
    per_call = []
    n = 0
    mix = collections.Counter()
    func = collections.Counter()
    for line in p.stderr:
        if not line.startswith(b"Trace"):
            continue
        pc = int(line.split(b"[", 1)[1].split(b"/", 2)[1], 16)
        if not inside and pc == entry:
            inside = True
            n = 0
        if inside:
            if lo <= pc < hi:
                inside = False
                per_call.append(n)
            else:
                n += 1
                mix[mn.get(pc, "?")] += 1
                i = bisect.bisect_right(starts, pc) - 1
                func[syms[i][2] if i >= 0 else "?"] += 1
    if p.wait() != 0:
        sys.exit(f"{' '.join(cmd)} failed")
    if not per_call:
        sys.exit(f"no call of {callee} from {caller} was seen")
    calls = len(per_call)
    print(f"{callee}: {calls} calls, {sum(per_call) / calls:.1f} ARM instructions per call "
          f"(min {min(per_call)}, max {max(per_call)})")
    print("mix per call: " + ", ".join(f"{k} {v / calls:.0f}" for k, v in mix.most_common(16)))
    slow = {k: v for k, v in mix.items() if k.startswith(("vdiv", "vsqrt"))}
    print("long-latency FP per call: "
          + (", ".join(f"{k} {v / calls:.1f}" for k, v in sorted(slow.items())) or "none"))
    print("by function per call:")
    for k, v in func.most_common(12):
        print(f"  {v / calls:7.1f}  {k}")


if __name__ == "__main__":
    main()
