#!/usr/bin/env bash
# Export YADE's own lubrication examples with yade_scripts/export.py and run them with YADE.
#
#   ci/regen_yade_examples.sh [OUTDIR]
#
# For each example reference/yade_examples/NAME (the script NAME.py as Debian ships it, and the
# yade-batch parameter table params.table when there is one), in a scratch working directory
# (the scripts write their own data files into it, which are deleted):
#   1. yade -n -x yade_scripts/export.py NAME.py OUTDIR/NAME --steps 1000 --trajectory-every 111
#      (YADE_BATCH=params.table:2 when NAME has a table, as yade-batch would set it)
#      -> OUTDIR/NAME/{scene.toml,particles.csv,pyrunners.txt,notes.txt}, export.log
#   2. yade -n -x yade_scripts/run.py OUTDIR/NAME/scene.toml OUTDIR/NAME/yade
#      -> OUTDIR/NAME/yade/{timeseries.csv,trajectory.csv,run.json}, yade.log
#   3. the same on a copy whose positions were moved by 1e-13 a (ci/perturb_scene.py, a the
#      example's radius), and ci/divergence.py of the two runs
#      -> OUTDIR/NAME/divergence.csv, divergence_stress.csv (YADE's own sensitivity to round-off)
# Then SimpleShear_lubrication's compression -> shear switch, run as the original script (its
# PyRunner switches O.cell.velGrad) by its run_shear.py for 3000 iterations, and four copies
# moved by 1e-13 a (seeds default, 1, 2, 3): OUTDIR/SimpleShear_lubrication/shear/{yade.json,
# yade_positions.csv,twin0..3.json}, what python/tests/test_simple_shear_switch.py holds
# rheodem to. Then checkLubrication and checkLubricationWithRoughness (YADE's checks of the
# law) are exported the same way, without --steps (their O.run(100000) is the run):
# OUTDIR/NAME/{scene.toml,...}.
# OUTDIR defaults to reference/yade_examples (in place). Every YADE run goes through
# ci/yade_guard.py. Prints "ok NAME" or "failed NAME" per example; exits 1 if any failed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
out=${1:-reference/yade_examples}
mkdir -p "$out"
out=$(cd "$out" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
guard() { "$py" "$root/ci/yade_guard.py" --timeout "${YADE_TIMEOUT:-900}" "$@"; }
# The length unit of each example (its sphere radius), for the 1e-13 a perturbation.
declare -A radius=([shearFlowTwoSpheres]=1e-3 [SimpleShear_lubrication]=0.1)
bad=0
for name in shearFlowTwoSpheres SimpleShear_lubrication; do
  src="$root/reference/yade_examples/$name"
  dst="$out/$name"
  mkdir -p "$dst"
  work=$(mktemp -d)
  batch=""
  [ -f "$src/params.table" ] && batch="$src/params.table:2"
  if (cd "$work" && env ${batch:+YADE_BATCH="$batch"} "$py" "$root/ci/yade_guard.py" --timeout "${YADE_TIMEOUT:-900}" --log "$dst/export.log" --stdout "$work/export.out" -- \
        yade -n -x "$root/yade_scripts/export.py" "$src/$name.py" "$dst" --steps 1000 --trajectory-every 111) &&
     guard --log "$dst/yade.log" -- yade -n -x "$root/yade_scripts/run.py" "$dst/scene.toml" "$dst/yade" &&
     "$py" "$root/ci/perturb_scene.py" "$dst" "$work/twin_scene" --a "${radius[$name]}" >/dev/null &&
     guard --log "$work/twin.log" -- yade -n -x "$root/yade_scripts/run.py" "$work/twin_scene/scene.toml" "$work/twin" &&
     "$py" "$root/ci/divergence.py" "$dst/yade" "$work/twin" "$dst"; then
    # Paths relative to the repository in what is committed.
    sed -i "s|$root/||g" "$dst/export.log" "$dst/yade.log" "$dst/yade/run.json"
    echo "ok $name"
  else
    echo "failed $name (logs in $dst/*.log)"
    bad=1
  fi
  rm -rf "$work"
done
# The compression -> shear switch, as the original script runs it, and its perturbed copies.
src="$root/reference/yade_examples/SimpleShear_lubrication"
dst="$out/SimpleShear_lubrication/shear"
mkdir -p "$dst"
work=$(mktemp -d)
ok=1
(cd "$work" && guard --log "$work/base.log" -- yade -n -x "$src/run_shear.py" "$src/SimpleShear_lubrication.py" \
  3000 "$dst/yade.json" --positions "$dst/yade_positions.csv") || ok=0
for k in 0 1 2 3; do
  [ $ok = 1 ] || break
  seed=()
  [ $k = 0 ] || seed=(--seed $k)
  (cd "$work" && guard --log "$work/twin$k.log" -- yade -n -x "$src/run_shear.py" "$src/SimpleShear_lubrication.py" \
    3000 "$dst/twin$k.json" --perturb 1e-13 --a 0.1 "${seed[@]}" --against "$dst/yade_positions.csv") || ok=0
done
if [ $ok = 1 ]; then
  sed -i "s|$root/||g" "$dst"/*.json
  echo "ok SimpleShear_lubrication/shear"
else
  echo "failed SimpleShear_lubrication/shear (logs in $work)"
  bad=1
fi
[ $ok = 1 ] && rm -rf "$work"

# YADE's checks of the law: the export only (python/tests/test_yade_checks.py runs it with the
# script's check()).
for name in checkLubrication checkLubricationWithRoughness; do
  src="$root/reference/yade_examples/$name"
  dst="$out/$name"
  mkdir -p "$dst"
  work=$(mktemp -d)
  if (cd "$work" && guard --log "$dst/export.log" -- yade -n -x "$root/yade_scripts/export.py" "$src/$name.py" "$dst"); then
    sed -i "s|$root/||g" "$dst/export.log"
    echo "ok $name"
  else
    echo "failed $name (log in $dst/export.log)"
    bad=1
  fi
  rm -rf "$work"
done
exit $bad
