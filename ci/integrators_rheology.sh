#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-2.0-or-later
# The implicit integrator against YADE's leapfrog at the rheology reference points, with
# replicas: every point of reference/rheology/*/suspension.toml (or of the glob POINTS) is run with seeds 1..SEEDS
# (default 3) for both integrators, each with dt = dt_factor x its binding time scale
# (leapfrog: 0.15 t_rot, YADE's stable choice; implicit: IMPLICIT_DT_FACTOR x t_contact,
# default 0.15), one thread per run, JOBS (default 2) runs at once.
#
#   ci/integrators_rheology.sh OUTDIR
#
# Writes OUTDIR/NAME/INTEGRATOR_sSEED/ (suspension.toml and the run's outputs), then
# OUTDIR/runs.csv (one row per run: steady eta_tau, eta_p, mu, Z with their single-run SEM,
# steps, dt, wall seconds) and OUTDIR/summary.md (replica means, the gap between the two
# integrators in combined replica standard errors, and the cost per point), via
# ci/integrators_summary.py. Commit runs.csv and summary.md to reference/rheology/integrators/.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: ci/integrators_rheology.sh OUTDIR}
seeds=${SEEDS:-3}
jobs=${JOBS:-2}
imp=${IMPLICIT_DT_FACTOR:-0.15}
# Which integrators (INTEGRATORS="coupled" runs only the coupled one; its compression is the
# leapfrog's, at 0.15 x the leapfrog's binding time, and its shear's dt grows from there).
integrators=${INTEGRATORS:-leapfrog implicit}
# A copy of the binary, so that rebuilding while this runs (an hour) changes nothing.
cargo build --release --locked --quiet
mkdir -p "$out"
cp "${CARGO_TARGET_DIR:-target}/release/rheodem" "$out/rheodem"
bin=$PWD/$out/rheodem
case $out in /*) bin=$out/rheodem ;; esac
mkdir -p "$out"
list=$out/jobs.txt
: > "$list"
# Which points (POINTS, a glob of suspension files; default the rheology reference points).
points=${POINTS:-reference/rheology/*/suspension.toml}
for src in $points; do
  name=$(basename "$(dirname "$src")")
  for seed in $(seq 1 "$seeds"); do
    for integ in $integrators; do
      d=$out/$name/${integ}_s$seed
      mkdir -p "$d"
      factor=0.15
      [ "$integ" = implicit ] && factor=$imp
      # Same file, with the seed, the dt factor and the integrator replaced.
      sed -e "s/^seed = .*/seed = $seed/" -e "s/^dt_factor = .*/dt_factor = $factor\nintegrator = \"$integ\"/" \
        "$src" > "$d/suspension.toml"
      grep -q "^integrator = \"$integ\"" "$d/suspension.toml" || { echo "no dt_factor line in $src" >&2; exit 2; }
      [ -f "$d/summary.json" ] || echo "$d" >> "$list"
    done
  done
done
echo "$(wc -l < "$list") runs to do, $jobs at a time" >&2
# Longest first (leapfrog), so that the pool drains evenly.
sort -r "$list" | xargs -P "$jobs" -I{} sh -c \
  'RAYON_NUM_THREADS=1 "$0" run {}/suspension.toml --out {} --quiet > {}/stdout.txt 2>&1 || echo "FAILED: {}" >&2' "$bin"
# Without leapfrog runs of its own, the committed leapfrog replicas are the comparison.
case " $integrators " in
  *" leapfrog "*) python3 ci/integrators_summary.py "$out" ;;
  *) python3 ci/integrators_summary.py "$out" --leapfrog reference/rheology/integrators/runs.csv ;;
esac
