#!/usr/bin/env bash
# Deterministic timing checks: instruction counts under valgrind's callgrind against the budgets
# committed in benches/budgets.toml. Each case of benches/src/bin/icount.rs runs its workload
# (1000 calls) inside one function, callgrind collects only inside it, and the count per call
# must not exceed the budget. Exits non-zero on the first case over budget (after printing all).
#
# Usage: bash scripts/bench-check.sh [case ...]     (default: every case in the budgets file)
set -euo pipefail
cd "$(dirname "$0")/.."
budgets=benches/budgets.toml
if ! command -v valgrind >/dev/null; then
    echo "bench-check: valgrind is not installed (apt-get install valgrind)" >&2
    exit 1
fi
echo "== instruction counts (callgrind, $(valgrind --version)) against $budgets"
cargo build --release --quiet -p arc-benches --bin icount
bin=target/release/icount
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# name = number lines of the budgets file (comments and blank lines skipped).
declare -A budget
order=()
while IFS= read -r line; do
    line=${line%%#*}
    [[ $line =~ ^[[:space:]]*([a-z0-9_]+)[[:space:]]*=[[:space:]]*([0-9]+)[[:space:]]*$ ]] || continue
    budget[${BASH_REMATCH[1]}]=${BASH_REMATCH[2]}
    order+=("${BASH_REMATCH[1]}")
done <"$budgets"
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=("${order[@]}")

failed=0
printf '%-28s %12s %10s %8s\n' case "instr/call" budget used
for c in "${cases[@]}"; do
    if [ -z "${budget[$c]:-}" ]; then
        echo "bench-check: no budget for '$c' in $budgets" >&2
        exit 1
    fi
    # The binary prints "<function> <calls>": collect inside that function only.
    calls_line=$("$bin" "$c")
    read -r fn calls <<<"$calls_line"
    valgrind --tool=callgrind --collect-atstart=no --toggle-collect="$fn" \
        --callgrind-out-file="$out/$c.out" "$bin" "$c" >/dev/null 2>"$out/$c.log" || {
        cat "$out/$c.log" >&2
        echo "bench-check: valgrind failed on $c" >&2
        exit 1
    }
    total=$(awk '/^(summary|totals):/ {print $2; exit}' "$out/$c.out")
    if [ -z "$total" ] || [ "$total" -eq 0 ]; then
        echo "bench-check: nothing collected in $fn for $c (function renamed or inlined?)" >&2
        exit 1
    fi
    per=$((total / calls))
    pct=$((100 * per / budget[$c]))
    verdict=""
    if [ "$per" -gt "${budget[$c]}" ]; then
        verdict="  OVER BUDGET"
        failed=1
    fi
    printf '%-28s %12d %10d %7d%%%s\n' "$c" "$per" "${budget[$c]}" "$pct" "$verdict"
done
if [ "$failed" -ne 0 ]; then
    echo "bench-check: instruction budget exceeded (see benches/budgets.toml)" >&2
    exit 1
fi
echo "bench-check: every case within its budget"
