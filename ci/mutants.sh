#!/usr/bin/env bash
# Proves that the parity tests can fail: each deliberate fault of src/mutants.rs must make the
# test that guards it fail, and with no fault the same build must pass (the switch itself
# changes nothing).
#
#   ci/mutants.sh
#
# Builds the two parity tests with `--features mutants` (a feature no release build has), then
# runs, with RHEODEM_MUTANT set to each fault:
#   twist_sign  the twist lubrication coefficient's sign flipped    -> tests/pair_references.rs
#   roll_ulp    the roll lubrication coefficient one ulp larger     -> tests/pair_references.rs
#   kn_1e-12    the normal stiffness kn 1e-12 larger (relative)     -> tests/small_references.rs
# A fault the test lets through, or a run with no fault that fails, fails this script (exit 1).
set -euo pipefail
cd "$(dirname "$0")/.."
tests=(--test pair_references --test small_references)
cargo test --release --locked --features mutants --no-run "${tests[@]}" 2>/dev/null
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0

# run TEST FAULT: the test's output in $log, its exit status returned.
run() {
  local rc=0
  RHEODEM_MUTANT=$2 cargo test --release --locked --features mutants --test "$1" >"$log" 2>&1 || rc=$?
  return $rc
}

for t in pair_references small_references; do
  if run "$t" ""; then
    echo "ok: $t passes with the mutants build and no fault"
  else
    echo "FAIL: $t fails with no fault in the mutants build:"
    tail -n 30 "$log"
    status=1
  fi
done

for spec in "twist_sign pair_references" "roll_ulp pair_references" "kn_1e-12 small_references"; do
  read -r fault t <<<"$spec"
  if run "$t" "$fault"; then
    echo "FAIL: fault $fault went through $t unnoticed"
    status=1
  elif grep -q "^test result: FAILED" "$log"; then
    failed=$(grep -c ' \.\.\. FAILED$' "$log" || true)
    # The first reason given: the line after a failing check's heading.
    first=$(grep -m1 -A1 -E '^(not bit for bit|stresses:|cell, time and counts:)|^step [0-9]+: largest|^interaction sets differ' "$log" | tail -n1 | sed 's/^ *//' || true)
    echo "ok: fault $fault fails $t in $failed cases, e.g.: ${first:-see the log}"
  else
    echo "FAIL: $t with fault $fault did not run to a test result:"
    tail -n 30 "$log"
    status=1
  fi
done
exit $status
