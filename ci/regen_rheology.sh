#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Regenerate YADE's outputs of the rheology reference points (compress-then-shear protocol).
#
#   ci/regen_rheology.sh [OUTDIR] [POINT_DIR ...]
#
# For each point directory reference/rheology/NAME (or the ones given) runs Debian's yade on
# yade_scripts/rheology.py under ci/yade_guard.py (time limit, stderr cap), from the committed
# shared input NAME/derived.toml + NAME/initial.csv (written by `rheodem prepare
# NAME/suspension.toml --out NAME`; this script does not rewrite them):
#   OUTDIR/NAME/yade/{timeseries.csv,run.json}  YADE's outputs
#   OUTDIR/NAME/yade/yade.log                   YADE's version and the guard's summary
# and prints one line per point with ci/rheology_summary.py's steady-state eta_tau, eta_p, mu, Z.
# OUTDIR defaults to reference/rheology, i.e. it rewrites the committed outputs in place; pass a
# scratch directory to compare instead.  POINT_JOBS points run at once (default 2: the machine
# this was made on has 2 cores; each YADE runs with one thread, as the references were made).
# Environment: YADE_TIMEOUT (seconds per point, default 3600), YADE_MAX_LINES (stderr cap, 20000),
# POINT_JOBS.  Interrupting this script does not stop YADEs already started (the guard puts each
# in a session of its own): end them by their process ids.
# On the 2-core machine the references were made on, the four points took 8-15 minutes each.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-reference/rheology}
shift || true
if ! command -v yade >/dev/null; then
  echo "yade not found: apt-get update && apt-get install -y yade" >&2
  exit 3
fi
py=/usr/bin/python3
[ -x "$py" ] || py=python3
version=$(yade --version 2>/dev/null | head -n1)
points=("$@")
if [ ${#points[@]} -eq 0 ]; then
  for d in reference/rheology/*/; do
    [ -f "$d/derived.toml" ] && points+=("${d%/}")
  done
fi
if [ ${#points[@]} -eq 0 ]; then
  echo "no point directories with a derived.toml under reference/rheology" >&2
  exit 2
fi
run_point() {
  local dir=$1 out=$2 version=$3 py=$4
  local name dest tmp status=ok
  dir=${dir%/}
  name=$(basename "$dir")
  dest="$out/$name/yade"
  mkdir -p "$dest"
  rm -f "$dest/timeseries.csv" "$dest/run.json"
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/regen_rheology.$name.XXXXXX")
  python3 ci/yade_guard.py --timeout "${YADE_TIMEOUT:-3600}" --max-lines "${YADE_MAX_LINES:-20000}" --log "$tmp/guard.log" \
    -- yade -n -j1 -x yade_scripts/rheology.py "$dir/derived.toml" "$dest" >/dev/null 2>"$tmp/err" || status=failed
  { echo "$version"; cat "$tmp/guard.log"; } >"$dest/yade.log"
  [ "$status" = ok ] || tail -n 30 "$tmp/err" >&2
  rm -rf "$tmp"
  local wall summary=""
  wall=$(sed -n 's/^wall seconds: //p' "$dest/yade.log")
  if [ "$status" = ok ]; then
    summary=$("$py" ci/rheology_summary.py "$dest/timeseries.csv" --derived "$dir/derived.toml" --brief) || status=failed
  fi
  echo "$status $name (${wall}s) $summary"
  [ "$status" = ok ]
}
export -f run_point
printf '%s\n' "${points[@]}" | xargs -P "${POINT_JOBS:-2}" -I{} bash -c 'run_point "$@"' _ {} "$out" "$version" "$py"
