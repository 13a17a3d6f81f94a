//! `cargo xtask arm-instructions EXE CALLER CALLEE [ARGS...]`: the ARM instructions one call
//! of a function executes, under qemu-arm.
//!
//! Runs the statically linked ARM program EXE (with ARGS) under qemu with one guest
//! instruction per translation block and `-d exec,nochain`, so that qemu logs every guest
//! instruction it executes, and counts the instructions from each entry into CALLEE (a
//! symbol) until control is back in CALLER (the function that calls it), i.e. CALLEE and
//! everything it calls. Prints the number of calls, the mean, min and max instructions per
//! call, the mix of mnemonics and the share of each function. qemu is not cycle-accurate:
//! these are executed instructions, not time.
//!
//! `cargo xtask arm` runs it on crates/arc-ffi/c/flight_test.c (CALLER fly, CALLEE
//! arc_controller_step); docs/firmware.md, section Cost, quotes its output.

use std::collections::HashMap;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use crate::run::{fail, Failure, Result, Run};
use crate::targets::CORTEX_A9;

/// A function of the program: start address, size, name (demangled).
type Symbol = (u64, u64, String);

/// The functions of `exe`, sorted.
fn symbols(exe: &str) -> Result<Vec<Symbol>> {
    let nm = CORTEX_A9
        .tool("nm")
        .args(["-S", "-C", "--defined-only", exe])
        .read()?;
    let mut syms: Vec<Symbol> = nm
        .lines()
        .filter_map(|l| {
            let mut f = l.splitn(4, ' ');
            let addr = u64::from_str_radix(f.next()?, 16).ok()?;
            let size = u64::from_str_radix(f.next()?, 16).ok()?;
            let kind = f.next()?;
            let name = f.next()?;
            matches!(kind, "t" | "T" | "w" | "W").then(|| (addr, size, name.to_owned()))
        })
        .collect();
    syms.sort();
    Ok(syms)
}

/// The mnemonic of each instruction of `exe`, by address.
fn mnemonics(exe: &str) -> Result<HashMap<u64, String>> {
    let dump = CORTEX_A9
        .tool("objdump")
        .args(["-d", "--no-show-raw-insn", exe])
        .read()?;
    let mut mn = HashMap::new();
    for line in dump.lines() {
        // "   10554:\tpush\t{r4, lr}"
        if !line.starts_with(char::is_whitespace) {
            continue;
        }
        let Some((addr, rest)) = line.trim_start().split_once(':') else {
            continue;
        };
        let (Ok(addr), Some(m)) = (
            u64::from_str_radix(addr, 16),
            rest.split_whitespace().next(),
        ) else {
            continue;
        };
        if rest.starts_with(char::is_whitespace) {
            mn.insert(addr, m.to_owned());
        }
    }
    Ok(mn)
}

/// Counts in the order the keys were first seen, as Python's Counter keeps them.
#[derive(Default)]
struct Counter {
    index: HashMap<String, usize>,
    counts: Vec<(String, u64)>,
}

impl Counter {
    fn add(&mut self, key: &str, count: u64) {
        match self.index.get(key) {
            Some(&i) => self.counts[i].1 += count,
            None => {
                self.index.insert(key.to_owned(), self.counts.len());
                self.counts.push((key.to_owned(), count));
            }
        }
    }

    /// The `n` largest counts, largest first, ties in the order first seen.
    fn most_common(&self, n: usize) -> Vec<(&str, u64)> {
        let mut v: Vec<(&str, u64)> = self.counts.iter().map(|(k, c)| (k.as_str(), *c)).collect();
        v.sort_by_key(|&(_, count)| std::cmp::Reverse(count));
        v.truncate(n);
        v
    }
}

/// qemu 7.2 calls it -singlestep; later versions -one-insn-per-tb.
fn one_instruction_per_block() -> Result<&'static str> {
    let help = Command::new(CORTEX_A9.qemu[0])
        .arg("-h")
        .stderr(Stdio::null())
        .output()
        .map_err(|e| Failure(format!("cannot run {}: {e}", CORTEX_A9.qemu[0])))?;
    let help = String::from_utf8_lossy(&help.stdout);
    Ok(if help.contains("-one-insn-per-tb") {
        "-one-insn-per-tb"
    } else {
        "-singlestep"
    })
}

/// The guest pc of a qemu `Trace 0: 0x... [cs_base/pc/flags/...] name` line.
fn traced_pc(line: &[u8]) -> Option<u64> {
    let fields = line.splitn(2, |&b| b == b'[').nth(1)?;
    let pc = fields.split(|&b| b == b'/').nth(1)?;
    u64::from_str_radix(std::str::from_utf8(pc).ok()?, 16).ok()
}

pub fn run(args: &[String]) -> Result {
    let [exe, caller, callee, program_args @ ..] = args else {
        fail!("usage: cargo xtask arm-instructions EXE CALLER CALLEE [ARGS...]");
    };
    let args: Vec<&str> = program_args.iter().map(String::as_str).collect();
    print!("{}", measure(exe, caller, callee, &args)?);
    Ok(())
}

/// The report: its first line `CALLEE: N calls, M ARM instructions per call (min A, max B)`.
pub fn measure(exe: &str, caller: &str, callee: &str, program_args: &[&str]) -> Result<String> {
    let syms = symbols(exe)?;
    // The last of a name in address order, as a dict built from the sorted list keeps it.
    let by_name: HashMap<&str, (u64, u64)> = syms
        .iter()
        .map(|(a, s, n)| (n.as_str(), (*a, *s)))
        .collect();
    let (Some(&(entry, _)), Some(&(lo, size))) = (by_name.get(callee), by_name.get(caller)) else {
        fail!("{caller} or {callee} not found in {exe}");
    };
    let hi = lo + size;
    let starts: Vec<u64> = syms.iter().map(|s| s.0).collect();
    let mn = mnemonics(exe)?;
    let mut qemu = Command::new(CORTEX_A9.qemu[0]);
    qemu.args(&CORTEX_A9.qemu[1..])
        .args([
            one_instruction_per_block()?,
            "-d",
            "exec,nochain",
            "-D",
            "/dev/stderr",
            exe,
        ])
        .args(program_args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let mut child = qemu
        .spawn()
        .map_err(|e| Failure(format!("cannot run {qemu:?}: {e}")))?;
    let Some(log) = child.stderr.take() else {
        fail!("no pipe from qemu");
    };
    let mut inside = false;
    let mut per_call: Vec<u64> = Vec::new();
    let mut n = 0;
    // Instructions counted per address, the addresses in the order first counted. The mix and
    // the functions are summed from these afterwards, in that order, which is the order in
    // which their mnemonics and names were first met.
    let mut index: HashMap<u64, usize> = HashMap::new();
    let mut at: Vec<(u64, u64)> = Vec::new();
    let mut reader = BufReader::with_capacity(1 << 16, log);
    let mut line = Vec::new();
    loop {
        line.clear();
        let read = reader
            .read_until(b'\n', &mut line)
            .map_err(|e| Failure(format!("reading qemu's log: {e}")))?;
        if read == 0 {
            break;
        }
        if !line.starts_with(b"Trace") {
            continue;
        }
        let Some(pc) = traced_pc(&line) else {
            fail!(
                "a trace line without a pc: {}",
                String::from_utf8_lossy(&line)
            );
        };
        if !inside && pc == entry {
            inside = true;
            n = 0;
        }
        if inside {
            if (lo..hi).contains(&pc) {
                inside = false;
                per_call.push(n);
            } else {
                n += 1;
                let i = *index.entry(pc).or_insert_with(|| {
                    at.push((pc, 0));
                    at.len() - 1
                });
                at[i].1 += 1;
            }
        }
    }
    let mut mix = Counter::default();
    let mut func = Counter::default();
    for (pc, count) in at {
        mix.add(mn.get(&pc).map_or("?", String::as_str), count);
        let i = starts.partition_point(|&s| s <= pc);
        func.add(if i > 0 { &syms[i - 1].2 } else { "?" }, count);
    }
    let status = child
        .wait()
        .map_err(|e| Failure(format!("{qemu:?}: {e}")))?;
    if !status.success() {
        fail!("{qemu:?} failed");
    }
    let (Some(min), Some(max)) = (per_call.iter().min(), per_call.iter().max()) else {
        fail!("no call of {callee} from {caller} was seen");
    };
    let calls = per_call.len() as f64;
    let mean = per_call.iter().sum::<u64>() as f64 / calls;
    let mut report = format!(
        "{callee}: {} calls, {mean:.1} ARM instructions per call (min {min}, max {max})\n",
        per_call.len()
    );
    let per = |v: u64| v as f64 / calls;
    let top: Vec<String> = mix
        .most_common(16)
        .iter()
        .map(|(k, v)| format!("{k} {:.0}", per(*v)))
        .collect();
    report += &format!("mix per call: {}\n", top.join(", "));
    let mut slow: Vec<(&str, u64)> = mix
        .most_common(usize::MAX)
        .into_iter()
        .filter(|(k, _)| k.starts_with("vdiv") || k.starts_with("vsqrt"))
        .collect();
    slow.sort();
    let slow: Vec<String> = slow
        .iter()
        .map(|(k, v)| format!("{k} {:.1}", per(*v)))
        .collect();
    report += &format!(
        "long-latency FP per call: {}\nby function per call:\n",
        if slow.is_empty() {
            "none".to_owned()
        } else {
            slow.join(", ")
        }
    );
    for (k, v) in func.most_common(12) {
        report += &format!("  {:7.1}  {k}\n", per(v));
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn most_common_keeps_first_seen_order_among_equals() {
        let mut c = Counter::default();
        for k in ["b", "a", "c", "a", "c", "d"] {
            c.add(k, 1);
        }
        c.add("d", 2);
        assert_eq!(c.most_common(3), [("d", 3), ("a", 2), ("c", 2)]);
    }

    #[test]
    fn pc_of_a_trace_line() {
        let line = b"Trace 0: 0x7f1c2c000100 [00000000/00010554/00000000/ff200000] fly";
        assert_eq!(traced_pc(line), Some(0x10554));
        assert_eq!(traced_pc(b"Trace 0: no brackets"), None);
    }
}
