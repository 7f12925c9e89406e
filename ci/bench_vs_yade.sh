#!/usr/bin/env bash
# Speed of rheodem against YADE on the paper's dense scene, measured in one invocation.
#
#   ci/bench_vs_yade.sh [STEPS]
#
# bench/paper_n1000: N = 1000, phi = 0.60, simple shear at gdot* = 1e-4, eps = 1e-3,
# keps = 5e4, frictionless, resolution 0, detection factor 2, MaxDist 2, dt = 0.15 t_rot.
# The same scene and number of steps run in `yade -j1`, `yade -j2`, rheodem on 1 and on 2
# threads; each engine's own wall time of the stepping loop is used (start-up excluded). Then
# rheodem alone on N = 250, 4000 and 32000 (scenes made by `rheodem pack`) for the cost per
# particle-step against N. The last line is
#   rheodem/yade-j1 speedup: 1 thread X.XX, 2 threads Y.YY
# Needs Debian's yade (apt-get install -y yade). Timings only; no test depends on them.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-400}
cargo build --release --locked -q
bin=target/release/rheodem
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scene_dir=$work/n1000
mkdir -p "$scene_dir"
cp bench/paper_n1000/initial.csv "$scene_dir/"
sed "s/^steps = .*/steps = $steps/; s/^record_every = .*/record_every = $steps/" bench/paper_n1000/scene.toml >"$scene_dir/scene.toml"

wall() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" "$1"; }
ms() { python3 -c "import sys; print(f'{1e3*float(sys.argv[1])/int(sys.argv[2]):.3f}')" "$1" "$2"; }

for j in 1 2; do
  python3 ci/yade_guard.py --timeout 1200 --log "$work/yade_j$j.log" -- \
    yade -n -j$j -x yade_scripts/run.py "$scene_dir/scene.toml" "$work/yade_j$j" >/dev/null
done
for t in 1 2; do
  RAYON_NUM_THREADS=$t $bin run "$scene_dir/scene.toml" --out "$work/rheodem_t$t" >/dev/null
done
y1=$(wall "$work/yade_j1/run.json"); y2=$(wall "$work/yade_j2/run.json")
r1=$(wall "$work/rheodem_t1/run.json"); r2=$(wall "$work/rheodem_t2/run.json")
inter=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['interactions_at_end'])" "$work/rheodem_t1/run.json")
echo "scene: N = 1000, phi = 0.60, $steps steps, $inter interactions at the end"
echo "yade -j1:          $(ms "$y1" "$steps") ms/step"
echo "yade -j2:          $(ms "$y2" "$steps") ms/step"
echo "rheodem 1 thread:  $(ms "$r1" "$steps") ms/step"
echo "rheodem 2 threads: $(ms "$r2" "$steps") ms/step"
if ! $bin compare "$work/yade_j1/timeseries.csv" "$work/rheodem_t1/timeseries.csv" --rtol 1e-6 >/dev/null; then
  echo "note: rheodem and yade timeseries differ beyond 1e-6 on this scene"
fi

echo "cost per particle-step (rheodem, 1 thread):"
for n in 250 1000 4000 32000; do
  s=$(( n >= 32000 ? 100 : (n >= 4000 ? 100 : 200) ))
  $bin pack --n $n --phi 0.6 --seed 1 --steps $s --record-every $s --out "$work/p$n" >/dev/null
  RAYON_NUM_THREADS=1 $bin run "$work/p$n/scene.toml" --out "$work/o$n" >/dev/null
  python3 - "$work/o$n/run.json" $n $s <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); n, s = int(sys.argv[2]), int(sys.argv[3])
w = r["wall_seconds"]
print(f"  N = {n:6d}: {1e3*w/s:9.3f} ms/step, {1e6*w/(s*n):6.3f} us/particle-step, "
      f"{1e9*w/(s*r['interactions_at_end']):6.1f} ns/interaction-step")
PY
done
python3 - "$y1" "$r1" "$r2" <<'PY'
import sys
y1, r1, r2 = map(float, sys.argv[1:])
print(f"rheodem 2 threads / 1 thread: {r1/r2:.2f}")
print(f"rheodem/yade-j1 speedup: 1 thread {y1/r1:.2f}, 2 threads {y1/r2:.2f}")
PY
