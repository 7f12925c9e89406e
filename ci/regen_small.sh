#!/usr/bin/env bash
# Regenerate the YADE outputs of the small many-body scenes.
#
#   ci/regen_small.sh [OUTDIR] [SCENE_DIR ...]
#
# For each scene directory reference/small/NAME (or the ones given) runs Debian's yade on
# yade_scripts/run.py twice under ci/yade_guard.py (time limit, stderr cap):
#   1. the scene itself          -> OUTDIR/NAME/yade/{timeseries.csv,trajectory.csv,run.json}
#                                   and OUTDIR/NAME/yade/yade.log (guard summary + YADE version)
#   2. a copy whose initial positions are moved by 1e-13 a (ci/perturb_scene.py, seeded), in a
#      scratch directory that is deleted afterwards; only its guard summary is kept, as
#      OUTDIR/NAME/yade/perturbed.log
# and writes OUTDIR/NAME/divergence.csv (ci/divergence.py): the largest and rms position
# difference of the two runs at each trajectory frame.
# OUTDIR defaults to reference/small, i.e. it rewrites the committed references in place; CI
# passes a scratch directory and compares. The two runs of a scene go in parallel, scenes one
# after the other (at most 2 YADE processes; SCENE_JOBS=N runs N scenes at once).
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
  local name tmp dest status=ok
  name=$(basename "$dir")
  dest="$out/$name"
  mkdir -p "$dest/yade"
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/regen_small.$name.XXXXXX")
  "$py" ci/perturb_scene.py "$dir" "$tmp/scene" >/dev/null
  guard() { python3 ci/yade_guard.py --timeout "${YADE_TIMEOUT:-1200}" --max-lines "${YADE_MAX_LINES:-20000}" "$@"; }
  guard --log "$tmp/main.log" -- yade -n -x yade_scripts/run.py "$dir/scene.toml" "$dest/yade" >/dev/null 2>"$tmp/main.err" &
  local pid_main=$!
  guard --log "$tmp/pert.log" -- yade -n -x yade_scripts/run.py "$tmp/scene/scene.toml" "$tmp/out" >/dev/null 2>"$tmp/pert.err" &
  local pid_pert=$!
  wait $pid_main || status=failed
  wait $pid_pert || status=failed
  { echo "yade version: $version"; cat "$tmp/main.log"; } >"$dest/yade/yade.log"
  { echo "yade version: $version"; echo "perturbation: ci/perturb_scene.py $dir (every initial position moved by 1e-13 a)"; cat "$tmp/pert.log"; } >"$dest/yade/perturbed.log"
  if [ -f "$dest/yade/trajectory.csv" ] && [ -f "$tmp/out/trajectory.csv" ]; then
    "$py" ci/divergence.py "$dest/yade/trajectory.csv" "$tmp/out/trajectory.csv" "$dest/divergence.csv" || status=failed
  else
    status=failed
  fi
  [ "$status" = ok ] || tail -n 30 "$tmp/main.err" "$tmp/pert.err" >&2
  rm -rf "$tmp"
  local wall
  wall=$(sed -n 's/^wall seconds: //p' "$dest/yade/yade.log")
  echo "$status $name (${wall}s)"
}
export -f run_scene
printf '%s\n' "${scenes[@]}" | xargs -P "${SCENE_JOBS:-1}" -I{} bash -c 'run_scene "$@"' _ {} "$out" "$version" "$py"
