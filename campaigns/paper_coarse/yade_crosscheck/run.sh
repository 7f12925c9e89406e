#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The YADE cross-check of the paper campaign: three of its state points (N = 250, St = 7e-4,
# the paper's suspension; phi = 0.60 below, 0.64 near and 0.66 above phi_c, gdot* = 1e-4),
# seeds 1, 2, 3, each run twice from the same derived inputs:
#   * yade: Debian's yade on yade_scripts/rheology.py (YADE's leapfrog, under ci/yade_guard.py);
#   * coupled: rheodem's coupled step, the integrator of the campaign (its compression is the
#     leapfrog's, so both shears start from the same compressed state);
#   * leapfrog (only with ENGINES naming it): rheodem's leapfrog, YADE's integrator, with the
#     default sum_order = "sorted", to tell the integrator's difference from a realisation's.
# Both with the protocol's strain cut to STRAIN (default 3, averaged over the last AVERAGE,
# default 2): YADE's leapfrog takes ~3.2e5 steps per unit strain here at every rate (dt is set
# by the roll lubrication time, and St is held fixed), so a strain-10 replica would be ~3e6
# YADE steps, hours each. Both sides are summarised by the same code (ci/rheology_summary.py,
# the plain mean over the rows of the averaging window), and compare.py sets the replica means
# side by side, with the campaign's strain-10 points beside them.
#
#   bash campaigns/paper_coarse/yade_crosscheck/run.sh [--jobs J] [--commit] [--hours H]
#
# Each finished run leaves results/<point>_s<seed>_<engine>.json (a few hundred bytes; the raw
# timeseries stay in WORK, default /tmp/rheodem_yade_crosscheck); runs already in results/ are
# skipped, so the check advances run by run, from any clone; with --commit each result is
# committed as it lands. No new run starts after H hours (default: no limit); one started
# finishes (each YADE run is under the guard's timeout, YADE_TIMEOUT, default 6 h).
set -euo pipefail
cd "$(dirname "$0")/../../.."
here=campaigns/paper_coarse/yade_crosscheck
jobs=1
commit=0
hours=1e9
while [ $# -gt 0 ]; do
  case "$1" in
    --jobs) jobs=$2; shift 2 ;;
    --commit) commit=1; shift ;;
    --hours) hours=$2; shift 2 ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
# Environment: STRAIN, AVERAGE (the cut protocol), PHIS (default "0.60 0.64 0.66"), SEEDS
# ("1 2 3"), ENGINES ("yade coupled"), WORK, RESULTS (default the folder's results/), YADE_TIMEOUT.
# Two invocations at once need their own WORK.
strain=${STRAIN:-3.0}
average=${AVERAGE:-2.0}
work=${WORK:-/tmp/rheodem_yade_crosscheck}
if ! command -v yade >/dev/null; then
  echo "yade not found: apt-get update && apt-get install -y yade" >&2
  exit 3
fi
results=${RESULTS:-$here/results}
mkdir -p "$results" "$work"
cargo build --release --locked -q
bin=$work/rheodem
cp "${CARGO_TARGET_DIR:-target}/release/rheodem" "$bin"
version=$(yade --version 2>/dev/null | head -n1)
commit_id=$(git rev-parse --short=12 HEAD)
deadline=$(python3 -c "import time; print(int(time.time() + 3600 * float('$hours')))")
list=$work/jobs.txt
: > "$list"
# YADE first (the long runs), then rheodem's.
for engine in ${ENGINES:-yade coupled}; do
  for phi in ${PHIS:-0.60 0.64 0.66}; do
    for seed in ${SEEDS:-1 2 3}; do
      name=phi_${phi}_gdot_1e-4_s${seed}
      [ -f "$results/${name}_${engine}.json" ] || echo "$name $phi $seed $engine" >> "$list"
    done
  done
done
echo "run.sh: $(wc -l < "$list") run(s) to do, $jobs at a time" >&2

run_one() {
  local name=$1 phi=$2 seed=$3 engine=$4
  local dir=$work/$name/$engine result=$results/${name}_${engine}.json
  [ "$(date +%s)" -lt "$deadline" ] || { echo "skipped (time is up): $name $engine"; return 0; }
  # Another invocation (ENGINES) may have finished it since the list was made.
  [ -f "$result" ] && { echo "done already: $name $engine"; return 0; }
  rm -rf "$dir"
  mkdir -p "$dir"
  local integrator=leapfrog
  [ "$engine" = coupled ] && integrator=coupled
  cat > "$dir/suspension.toml" <<EOF
# The campaign's point phi = $phi, gdot* = 1e-4 (campaigns/paper_coarse/high_rate.toml), one
# seed, the strain cut for the YADE cross-check.
[suspension]
n = 250
phi = $phi
gdot_star = 1.0e-4
stokes = 7.0e-4
seed = $seed

[protocol]
integrator = "$integrator"
strain = $strain
average_strain = $average
EOF
  local start=$SECONDS status=ok
  if [ "$engine" = yade ]; then
    "$bin" prepare "$dir/suspension.toml" --out "$dir" > "$dir/prepare.txt" 2>&1 || status=failed
    if [ $status = ok ]; then
      python3 ci/yade_guard.py --timeout "${YADE_TIMEOUT:-21600}" --max-lines 20000 --log "$dir/guard.log" \
        -- yade -n -j1 -x yade_scripts/rheology.py "$dir/derived.toml" "$dir/out" > /dev/null 2> "$dir/stderr.txt" \
        || status=failed
    fi
  else
    # The run writes the derived.toml it ran (the summary reads its [protocol] and N).
    RAYON_NUM_THREADS=1 "$bin" run "$dir/suspension.toml" --out "$dir/out" --quiet > "$dir/stdout.txt" 2>&1 || status=failed
    cp "$dir/out/derived.toml" "$dir/out/initial.csv" "$dir/" 2>/dev/null || status=failed
  fi
  local wall=$((SECONDS - start))
  if [ $status = ok ]; then
    python3 - "$dir" "$engine" "$wall" "$version" "$commit_id" "$result" <<'PY' || status=failed
import json, subprocess, sys
d, engine, wall, version, commit, result = sys.argv[1:]
summary = json.loads(subprocess.run(
    ["python3", "ci/rheology_summary.py", f"{d}/out/timeseries.csv", "--derived", f"{d}/derived.toml", "--json"],
    check=True, capture_output=True, text=True).stdout)
summary.pop("timeseries", None)
summary["engine"] = version if engine == "yade" else f"rheodem {commit} ({engine})"
summary["wall_seconds"] = float(wall)
with open(f"{d}/out/run.json") as f:
    run = json.load(f)
summary["steps"] = run.get("last_step", run.get("steps"))
with open(result, "w") as f:
    json.dump(summary, f, indent=1, sort_keys=True)
    f.write("\n")
PY
  fi
  echo "$status $name $engine (${wall} s)"
}
export -f run_one
export work here results deadline bin version commit_id strain average
status=0
xargs -P "$jobs" -L1 bash -c 'run_one "$@"' _ < "$list" | while read -r line; do
  echo "$line"
  if [ $commit = 1 ] && [[ $line == ok* ]]; then
    set -- $line
    git add "$results/${2}_${3}.json"
    git commit -q -m "yade cross-check: $2, $3 finished" -- "$results/${2}_${3}.json" || true
  fi
done || status=1
table=$here/comparison.md
[ -n "${RESULTS:-}" ] && table=$results/comparison.md
python3 "$here/compare.py" "$results" > "$table" || status=1
cat "$table"
if [ $commit = 1 ] && [ -z "${RESULTS:-}" ]; then
  git add "$here/comparison.md"
  git commit -q -m "yade cross-check: comparison table updated" -- "$here/comparison.md" || true
fi
exit $status
