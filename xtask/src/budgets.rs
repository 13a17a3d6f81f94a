//! `cargo xtask budgets [case ...]`: deterministic timing checks. Each case of
//! benches/src/bin/icount.rs runs its workload (N calls) inside one function; valgrind's
//! callgrind collects only inside it, and the count per call must not exceed the case's budget
//! in benches/budgets.toml. Prints every case, then fails if any was over budget.

use std::path::Path;
use std::process::Command;

use crate::install;
use crate::run::{
    callgrind, fail, has_command, print_tail, read_text, Failure, Result, Run, ScratchDir,
};

const BUDGETS: &str = "benches/budgets.toml";
const ICOUNT: &str = "target/release/icount";

/// The budgets, `case = instructions per call`, in the order of the file.
///
/// Read with a TOML parser: anything that is not a positive integer under a case name is an
/// error, not a line silently skipped.
pub fn parse(text: &str) -> Result<Vec<(String, u64)>> {
    let table: toml::Table = text
        .parse()
        .map_err(|e| Failure(format!("{BUDGETS}: {e}")))?;
    table
        .into_iter()
        .map(
            |(case, value)| match value.as_integer().and_then(|n| u64::try_from(n).ok()) {
                Some(n) if n > 0 => Ok((case, n)),
                _ => Err(Failure(format!(
                    "{BUDGETS}: the budget of {case} is not a positive integer: {value:?}"
                ))),
            },
        )
        .collect()
}

/// callgrind's total count (the `summary:` or `totals:` line of its output file).
fn collected(out: &str) -> Option<u64> {
    out.lines()
        .find(|l| l.starts_with("summary:") || l.starts_with("totals:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|n| n.parse().ok())
}

pub fn run(cases: &[String]) -> Result {
    if !has_command("valgrind") {
        install::apt(&["valgrind"], Path::new("target/apt-install-valgrind.log"))?;
    }
    let budgets = parse(&read_text(Path::new(BUDGETS))?)?;
    let selected: Vec<(String, u64)> = if cases.is_empty() {
        budgets
    } else {
        let mut selected = Vec::new();
        for c in cases {
            let Some(b) = budgets.iter().find(|(name, _)| name == c) else {
                fail!("no budget for '{c}' in {BUDGETS}");
            };
            selected.push(b.clone());
        }
        selected
    };
    let valgrind = Command::new("valgrind").arg("--version").read()?;
    println!(
        "== instruction counts (callgrind, {}) against {BUDGETS}",
        valgrind.trim_end()
    );
    Command::new("cargo")
        .args([
            "build",
            "--release",
            "--quiet",
            "-p",
            "arc-benches",
            "--bin",
            "icount",
        ])
        .run()?;
    let work = ScratchDir::new("budgets")?;
    let mut over = false;
    println!(
        "{:<28} {:>12} {:>10} {:>8}",
        "case", "instr/call", "budget", "used"
    );
    for (case, budget) in selected {
        // The binary prints "<function> <calls>": collect inside that function only.
        let said = Command::new(ICOUNT).arg(&case).read()?;
        let mut words = said.split_whitespace();
        let (Some(function), Some(calls)) = (
            words.next(),
            words.next().and_then(|n| n.parse::<u64>().ok()),
        ) else {
            fail!("{ICOUNT} {case} printed {said:?}, not \"<function> <calls>\"");
        };
        if calls == 0 {
            fail!("{ICOUNT} {case}: zero calls");
        }
        let out = work.join(format!("{case}.out"));
        let log = work.join(format!("{case}.log"));
        let ran = callgrind(function, &out)
            .arg("--collect-atstart=no")
            .arg(ICOUNT)
            .arg(&case)
            .log_to(&log)?;
        if !ran {
            print_tail(&log, usize::MAX);
            fail!("valgrind failed on {case}");
        }
        let total = collected(&read_text(&out)?).unwrap_or(0);
        if total == 0 {
            fail!("nothing collected in {function} for {case} (function renamed or inlined?)");
        }
        let per = total / calls;
        let verdict = if per > budget {
            over = true;
            "  OVER BUDGET"
        } else {
            ""
        };
        println!(
            "{case:<28} {per:>12} {budget:>10} {:>7}%{verdict}",
            100 * per / budget
        );
    }
    if over {
        fail!("instruction budget exceeded (see {BUDGETS})");
    }
    println!("budgets: every case within its budget");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_budgets_parse_in_file_order() {
        let b = parse(include_str!("../../benches/budgets.toml")).unwrap();
        assert_eq!(b.first().map(|(c, _)| c.as_str()), Some("arc_step"));
        assert_eq!(b.last().map(|(c, _)| c.as_str()), Some("rk4_step"));
        assert!(b.iter().all(|(_, n)| *n > 0));
    }

    #[test]
    fn order_is_the_file_s_not_the_alphabet_s() {
        let b = parse("zeta = 2\nalpha = 1 # a comment\n").unwrap();
        assert_eq!(b, [("zeta".to_owned(), 2), ("alpha".to_owned(), 1)]);
    }

    #[test]
    fn anything_but_a_positive_integer_is_refused() {
        for bad in [
            "a = 0",
            "a = -3",
            "a = 1.5",
            "a = \"100\"",
            "[a]\nb = 1",
            "a = 1\na = 2",
            "a 1",
        ] {
            assert!(parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn callgrind_totals() {
        assert_eq!(collected("events: Ir\nsummary: 1155000\n"), Some(1_155_000));
        assert_eq!(collected("totals: 42\nsummary: 7\n"), Some(42));
        assert_eq!(collected("events: Ir\n"), None);
    }
}
