#!/usr/bin/env bash
# Regenerate the YADE outputs of the small many-body scenes.
#
#   ci/regen_small.sh [OUTDIR] [SCENE_DIR ...]
#
# For each scene directory reference/small/NAME (or the ones given) runs Debian's yade on
# yade_scripts/run.py twice under ci/yade_guard.py (time limit, stderr cap):
#   1. the scene itself          -> OUTDIR/NAME/yade/{timeseries.csv,trajectory.csv,run.json,
#                                   interactions.csv} and OUTDIR/NAME/yade/yade.log (guard summary
#                                   + YADE version)
#   2. a copy whose initial positions are moved by 1e-13 a (ci/perturb_scene.py, seeded), in a
#      scratch directory that is deleted afterwards; only its guard summary is kept, as
#      OUTDIR/NAME/yade/perturbed.log
# and writes, from the trajectory.csv and timeseries.csv of both runs (ci/divergence.py),
#   OUTDIR/NAME/divergence.csv         per trajectory frame: largest and rms position difference,
#                                      largest velocity and spin difference;
#   OUTDIR/NAME/divergence_stress.csv  per timeseries row: largest difference of each stress part.
# OUTDIR defaults to reference/small, i.e. it rewrites the committed references in place; CI
# passes a scratch directory and compares. The two runs of a scene go in parallel, scenes one
# after the other (at most 2 YADE processes; SCENE_JOBS=N runs N scenes at once).
# Prints one line per scene, "ok NAME (WALLs)" or "failed NAME (...)"; exits 1 if any scene failed
# (a run that exited nonzero or was killed by the guard, a missing output, a divergence failure).
# Environment: YADE_TIMEOUT (seconds per run, default 1200), YADE_MAX_LINES (stderr cap, 20000).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-reference/small}
shift || true
if ! command -v yade >/dev/null; then
  echo "yade not found: apt-get update && apt-get install -y yade" >&2
  exit 3
fi
py=/usr/bin/python3
[ -x "$py" ] || py=python3
version=$(yade --version 2>/dev/null | head -n1)
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
  for d in reference/small/*/; do
    [ -f "$d/scene.toml" ] && scenes+=("${d%/}")
  done
fi
run_scene() {
  local dir=$1 out=$2 version=$3 py=$4
  local name tmp dest status=ok why=() f
  name=$(basename "$dir")
  dest="$out/$name"
  mkdir -p "$dest/yade"
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/regen_small.$name.XXXXXX")
  # outputs of an earlier run must not pass for this run's
  rm -f "$dest/yade/timeseries.csv" "$dest/yade/trajectory.csv" "$dest/yade/run.json" "$dest/yade/interactions.csv" \
    "$dest/divergence.csv" "$dest/divergence_stress.csv"
  if ! "$py" ci/perturb_scene.py "$dir" "$tmp/scene" >/dev/null 2>"$tmp/perturb.err"; then
    cat "$tmp/perturb.err" >&2
    rm -rf "$tmp"
    echo "failed $name (perturb_scene.py)"
    return 1
  fi
  guard() { python3 ci/yade_guard.py --timeout "${YADE_TIMEOUT:-1200}" --max-lines "${YADE_MAX_LINES:-20000}" "$@"; }
  guard --log "$tmp/main.log" -- yade -n -x yade_scripts/run.py "$dir/scene.toml" "$dest/yade" >/dev/null 2>"$tmp/main.err" &
  local pid_main=$!
  guard --log "$tmp/pert.log" -- yade -n -x yade_scripts/run.py "$tmp/scene/scene.toml" "$tmp/out" >/dev/null 2>"$tmp/pert.err" &
  local pid_pert=$!
  local rc_main=0 rc_pert=0
  wait $pid_main || rc_main=$?
  wait $pid_pert || rc_pert=$?
  [ $rc_main -eq 0 ] || { status=failed; why+=("yade exit $rc_main"); }
  [ $rc_pert -eq 0 ] || { status=failed; why+=("perturbed yade exit $rc_pert"); }
  { echo "yade version: $version"; cat "$tmp/main.log" 2>/dev/null; } >"$dest/yade/yade.log"
  { echo "yade version: $version"; echo "perturbation: ci/perturb_scene.py $dir (every initial position moved by 1e-13 a)"; cat "$tmp/pert.log" 2>/dev/null; } >"$dest/yade/perturbed.log"
  for f in "$dest/yade/timeseries.csv" "$dest/yade/trajectory.csv" "$dest/yade/run.json" "$tmp/out/timeseries.csv" "$tmp/out/trajectory.csv"; do
    [ -s "$f" ] || { status=failed; why+=("missing ${f#"$tmp/"}"); }
  done
  if [ "$status" = ok ]; then
    "$py" ci/divergence.py "$dest/yade" "$tmp/out" "$dest" 2>>"$tmp/main.err" || { status=failed; why+=("divergence.py failed"); }
  fi
  [ "$status" = ok ] || tail -n 30 "$tmp/main.err" "$tmp/pert.err" >&2
  rm -rf "$tmp"
  local wall
  wall=$(sed -n 's/^wall seconds: //p' "$dest/yade/yade.log")
  if [ "$status" = ok ]; then
    echo "ok $name (${wall}s)"
  else
    echo "failed $name (${wall:-?}s; ${why[*]})"
    return 1
  fi
}
export -f run_scene
# xargs exits 123 when any run_scene failed, and goes on with the other scenes meanwhile.
if printf '%s\n' "${scenes[@]}" | xargs -P "${SCENE_JOBS:-1}" -I{} bash -c 'run_scene "$@"' _ {} "$out" "$version" "$py"; then
  echo "regen_small: all ${#scenes[@]} scene(s) ok"
else
  echo "regen_small: at least one scene FAILED (lines above)" >&2
  exit 1
fi
