#!/usr/bin/env bash
# Regenerate YADE reference outputs for the pair cases.
#
#   ci/regen_references.sh [OUTDIR] [CASE.toml ...]
#
# For each case reference/pair/NAME.toml (or the cases given) runs Debian's yade on
# yade_scripts/pair.py under ci/yade_guard.py (time limit, stderr cap) and writes
# OUTDIR/NAME.yade.csv and OUTDIR/NAME.yade.log (command, YADE version, exit status and a count of
# every distinct warning YADE printed). OUTDIR defaults to reference/pair, i.e. it rewrites the
# committed references; CI passes a scratch directory and compares.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-reference/pair}
shift || true
mkdir -p "$out"
if ! command -v yade >/dev/null; then
  echo "yade not found: apt-get update && apt-get install -y yade" >&2
  exit 3
fi
version=$(yade --version 2>/dev/null | head -n1)
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(reference/pair/*.toml)
run_one() {
  local case=$1 out=$2 version=$3
  local name
  name=$(basename "$case" .toml)
  local cmd=(yade -n -x yade_scripts/pair.py "$case" "$out/$name.yade.csv")
  if python3 ci/yade_guard.py --timeout 300 --max-lines 20000 --log "$out/$name.yade.log.tmp" -- "${cmd[@]}" >/dev/null; then
    status=ok
  else
    status=failed
  fi
  { echo "yade version: $version"; cat "$out/$name.yade.log.tmp"; } >"$out/$name.yade.log"
  rm -f "$out/$name.yade.log.tmp"
  echo "$status $name"
}
export -f run_one
results=$(printf '%s\n' "${cases[@]}" | xargs -P "${JOBS:-2}" -I{} bash -c 'run_one "$@"' _ {} "$out" "$version" | sort)
echo "$results"
# Any case that did not run to its end fails the script.
if grep -qv '^ok ' <<<"$results"; then
  echo "regen_references: $(grep -cv '^ok ' <<<"$results") case(s) FAILED" >&2
  exit 1
fi
