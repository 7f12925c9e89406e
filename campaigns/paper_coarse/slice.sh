#!/usr/bin/env bash
# One slice of the paper campaign, from any clone: run the next points of a part that have no
# summary.json yet, PARALLEL points at a time, for at most HOURS hours (a point already started
# finishes), and with --commit commit each finished point's summary.json and suspension.toml
# (a few kB) as soon as it lands, so that the next slice, on this or any other machine,
# continues where this one stopped.
#
#   bash campaigns/paper_coarse/slice.sh high_rate|low_rate|finite_size [--hours H] [--parallel P] [--commit]
#
# The points land in campaigns/paper_coarse/<part>_points/; their raw outputs stay out of git
# (.gitignore). The binary is copied before the slice starts, so a rebuild during it changes
# nothing; each summary.json records the commit it was built from.
set -euo pipefail
cd "$(dirname "$0")/../.."
part=${1:?usage: slice.sh high_rate|low_rate|finite_size [--hours H] [--parallel P] [--commit]}
shift
hours=1e9
parallel=$(nproc)
commit=0
while [ $# -gt 0 ]; do
  case "$1" in
    --hours) hours=$2; shift 2 ;;
    --parallel) parallel=$2; shift 2 ;;
    --commit) commit=1; shift ;;
    *) echo "slice.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
sweep="campaigns/paper_coarse/$part.toml"
[ -f "$sweep" ] || { echo "slice.sh: no part $part ($sweep)" >&2; exit 2; }
out="campaigns/paper_coarse/${part}_points"
cargo build --release --locked -q
bin=$(mktemp -d)/rheodem
cp "${CARGO_TARGET_DIR:-target}/release/rheodem" "$bin"
deadline=$(python3 -c "import time; print(int(time.time() + 3600 * float('$hours')))")
while [ "$(date +%s)" -lt "$deadline" ]; do
  log=$("$bin" sweep "$sweep" --out "$out" --limit "$parallel" 2>&1) || true
  echo "$log" | grep -E "point\(s\) run|FAILED|failed point" || true
  if [ $commit = 1 ]; then
    git add "$out"/*/summary.json "$out"/*/suspension.toml "$out"/flowcurves.csv "$out"/costs.csv 2>/dev/null || true
    if ! git diff --cached --quiet -- "$out"; then
      git commit -q -m "campaign $part: $(git diff --cached --name-only -- "$out" | grep -c summary.json) point(s) finished" -- "$out"
    fi
  fi
  summary=$(echo "$log" | grep -E "^rheodem sweep: [0-9]+ point\(s\) run" || true)
  ran=$(echo "$summary" | sed -E 's/^rheodem sweep: ([0-9]+) point.*/\1/')
  failed=$(echo "$summary" | sed -E 's/.* ([0-9]+) failed.*/\1/')
  [ -n "$ran" ] || { echo "slice.sh: the sweep did not run: $log" >&2; exit 1; }
  if [ "$ran" = 0 ]; then
    if echo "$summary" | grep -q "running in another sweep"; then
      echo "slice.sh: every point of $part left is done or being run by another sweep"
    else
      echo "slice.sh: $part complete"
    fi
    break
  fi
  # A point that fails (its log.txt says why) would be retried for ever: stop instead.
  [ "$failed" != 0 ] && { echo "slice.sh: $failed point(s) failed; see their log.txt" >&2; exit 1; }
done
