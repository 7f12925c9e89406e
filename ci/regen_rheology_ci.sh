#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-2.0-or-later
# Regenerate the replicas of the CI rheology point (reference/rheology_ci/, tests/rheology_ci.rs).
#
#   ci/regen_rheology_ci.sh [OUTDIR]
#
# For each seed K in $SEEDS (default "1 2 3 4 5"):
#   OUTDIR/seedK/suspension.toml            reference/rheology_ci/suspension.toml with `seed = K`
#   OUTDIR/seedK/{derived.toml,initial.csv} `rheodem prepare` through ci/rheology_prepare.py
#                                           (which also checks that YADE's collider can run them)
#   OUTDIR/seedK/yade/{timeseries.csv,run.json}
#                                           yade -n -j1 -x yade_scripts/rheology.py, under
#                                           ci/yade_guard.py (time limit, stderr cap)
#   OUTDIR/seedK/yade/yade.log              YADE's version and the guard's summary
# OUTDIR defaults to reference/rheology_ci (rewrites the committed files in place); pass a scratch
# directory to compare.  The seeds run one after the other (one YADE at a time, one thread each).
# Environment: RHEODEM (the rheodem binary; default target/release/rheodem, else `rheodem` on
# PATH), SEEDS, YADE_TIMEOUT (seconds per seed, default 900), YADE_MAX_LINES (stderr cap, 20000).
# Exit status: nonzero as soon as a seed fails (prepare, its checks, or YADE).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-reference/rheology_ci}
src=reference/rheology_ci/suspension.toml
rheodem=${RHEODEM:-}
if [ -z "$rheodem" ]; then
  if [ -x target/release/rheodem ]; then
    rheodem=target/release/rheodem
  else
    rheodem=$(command -v rheodem || true)
  fi
fi
if [ -z "$rheodem" ] || [ ! -x "$rheodem" ]; then
  echo "no rheodem binary: cargo build --release, or set RHEODEM=PATH" >&2
  exit 2
fi
if ! command -v yade >/dev/null; then
  echo "yade not found: apt-get update && apt-get install -y yade" >&2
  exit 3
fi
grep -q '^seed = 1$' "$src" || { echo "$src: no 'seed = 1' line to replace" >&2; exit 2; }
version=$(yade --version 2>/dev/null | head -n1)
for k in ${SEEDS:-1 2 3 4 5}; do
  dir="$out/seed$k"
  mkdir -p "$dir/yade"
  sed "s/^seed = 1$/seed = $k/" "$src" >"$dir/suspension.toml"
  python3 ci/rheology_prepare.py "$dir/suspension.toml" "$dir" --rheodem "$rheodem"
  rm -f "$dir/yade/timeseries.csv" "$dir/yade/run.json"
  tmp=$(mktemp -d "${TMPDIR:-/tmp}/regen_rheology_ci.seed$k.XXXXXX")
  status=0
  python3 ci/yade_guard.py --timeout "${YADE_TIMEOUT:-900}" --max-lines "${YADE_MAX_LINES:-20000}" \
    --log "$tmp/guard.log" -- yade -n -j1 -x yade_scripts/rheology.py "$dir/derived.toml" "$dir/yade" \
    >/dev/null 2>"$tmp/err" || status=$?
  { echo "$version"; cat "$tmp/guard.log"; } >"$dir/yade/yade.log"
  if [ "$status" -ne 0 ]; then
    tail -n 30 "$tmp/err" >&2
    rm -rf "$tmp"
    echo "seed $k: YADE failed (exit $status), see $dir/yade/yade.log" >&2
    exit 1
  fi
  rm -rf "$tmp"
  echo "seed $k: ok ($(sed -n 's/^wall seconds: //p' "$dir/yade/yade.log") s)"
done
