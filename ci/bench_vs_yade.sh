#!/usr/bin/env bash
# Speed of rheodem against YADE on the paper's dense scene, measured in one invocation.
#
#   ci/bench_vs_yade.sh [STEPS] [REPEATS]
#
# bench/paper_n1000: N = 1000, phi = 0.60, simple shear at gdot* = 1e-4, eps = 1e-3,
# keps = 5e4, frictionless, resolution 0, detection factor 2, MaxDist 2, dt = 0.15 t_rot.
# The same scene and number of steps run in `yade -j1`, `yade -j2`, rheodem on 1 and on 2
# threads; each engine's own wall time of the stepping loop is used (start-up excluded). This
# machine is shared and noisy (the same run varies by 30%), so each of the four runs is repeated
# REPEATS times (default 8), interleaved, and the fastest of each is kept: the least disturbed
# estimate of each engine's own speed, taken the same way for YADE and for rheodem. Then
# rheodem alone on N = 250, 1000, 4000 and 32000 (scenes made by `rheodem pack`) for the cost
# per particle-step against N, in steady stepping: the first step (which builds the neighbour
# list and creates every interaction, and is printed apart) is taken out. Each round of the
# N = 1000 runs also runs `rheodem bench scaling` once: an ideal parallel loop (independent
# arithmetic in the pair loop's shape, nothing shared) on 1 and 2 threads, whose fastest ratio
# is printed beside rheodem's as the ceiling the machine allowed in those rounds. The last line
# is
#   rheodem/yade-j1 speedup: 1 thread X.XX, 2 threads Y.YY
# Needs Debian's yade (apt-get install -y yade). Timings only; no test depends on them.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-400}
repeats=${2:-8}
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

# best NAME WALL: keep the smaller of the recorded and the new wall time of NAME.
declare -A fastest
best() {
  if [[ -z ${fastest[$1]:-} ]] || python3 -c "import sys; sys.exit(float(sys.argv[1]) >= float(sys.argv[2]))" "$2" "${fastest[$1]}"; then
    fastest[$1]=$2
  fi
}
for rep in $(seq "$repeats"); do
  for j in 1 2; do
    python3 ci/yade_guard.py --timeout 1200 --log "$work/yade_j$j.log" -- \
      yade -n -j$j -x yade_scripts/run.py "$scene_dir/scene.toml" "$work/yade_j$j" >/dev/null
    best y$j "$(wall "$work/yade_j$j/run.json")"
  done
  for t in 1 2; do
    RAYON_NUM_THREADS=$t $bin run "$scene_dir/scene.toml" --out "$work/rheodem_t$t" --force >/dev/null
    best r$t "$(wall "$work/rheodem_t$t/run.json")"
  done
  # The ideal loop in the same rounds as the engines, so that it meets the same noise.
  ideal=$($bin bench scaling --repeats 1 | head -n1)
  best i1 "$(sed -E 's/.*1 thread ([0-9.]+) ms.*/\1/' <<<"$ideal")"
  best i2 "$(sed -E 's/.*2 threads ([0-9.]+) ms.*/\1/' <<<"$ideal")"
done
y1=${fastest[y1]}; y2=${fastest[y2]}; r1=${fastest[r1]}; r2=${fastest[r2]}
inter=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['interactions_at_end'])" "$work/rheodem_t1/run.json")
echo "scene: N = 1000, phi = 0.60, $steps steps, $inter interactions at the end (fastest of $repeats runs each)"
echo "yade -j1:          $(ms "$y1" "$steps") ms/step"
echo "yade -j2:          $(ms "$y2" "$steps") ms/step"
echo "rheodem 1 thread:  $(ms "$r1" "$steps") ms/step"
echo "rheodem 2 threads: $(ms "$r2" "$steps") ms/step"
if ! $bin compare "$work/yade_j1/timeseries.csv" "$work/rheodem_t1/timeseries.csv" --rtol 1e-6 >/dev/null; then
  echo "note: rheodem and yade timeseries differ beyond 1e-6 on this scene"
fi

echo "cost per particle-step (rheodem, 1 thread):"
echo "  (steady stepping: the wall time after the first step, which builds the neighbour list and"
echo "  creates every interaction, over the remaining steps)"
for n in 250 1000 4000 32000; do
  s=$(( n >= 32000 ? 30 : (n >= 4000 ? 100 : (n >= 1000 ? 400 : 1000)) ))
  $bin pack --n $n --phi 0.6 --seed 1 --steps $s --record-every $s --out "$work/p$n" >/dev/null
  for rep in $(seq "$repeats"); do
    RAYON_NUM_THREADS=1 $bin run "$work/p$n/scene.toml" --out "$work/o$n/$rep" >/dev/null
  done
  python3 - "$work/o$n" $n $s "$work/cost.txt" <<'PY'
import json, pathlib, sys
runs = [json.load(open(f)) for f in pathlib.Path(sys.argv[1]).glob("*/run.json")]
n, s = int(sys.argv[2]), int(sys.argv[3])
r = min(runs, key=lambda r: r["wall_seconds"] - r["first_step_seconds"])
first = r["first_step_seconds"]
w = (r["wall_seconds"] - first) / (s - 1)
print(f"  N = {n:6d}: {1e3*w:9.3f} ms/step, {1e6*w/n:6.3f} us/particle-step, "
      f"{1e9*w/r['interactions_at_end']:6.1f} ns/interaction-step (first step {1e3*first:.0f} ms)")
with open(sys.argv[4], "a") as f:
    f.write(f"{n} {1e6*w/n}\n")
PY
done
python3 - "$work/cost.txt" <<'PY'
import sys
cost = [tuple(map(float, line.split())) for line in open(sys.argv[1])]
lo, hi = min(cost, key=lambda c: c[1]), max(cost, key=lambda c: c[1])
mid = (lo[1] + hi[1]) / 2
print(f"  spread: {lo[1]:.3f} (N = {lo[0]:.0f}) to {hi[1]:.3f} us (N = {hi[0]:.0f}), "
      f"max/min {hi[1]/lo[1]:.2f}: within +-{100*(hi[1]-mid)/mid:.0f}% of the middle of the range, "
      f"the largest {100*(hi[1]/lo[1]-1):.0f}% above the smallest")
PY
python3 - "$y1" "$r1" "$r2" "${fastest[i1]}" "${fastest[i2]}" <<'PY'
import sys
y1, r1, r2, i1, i2 = map(float, sys.argv[1:])
print(f"ideal parallel loop 2 threads / 1 thread: {i1/i2:.2f} "
      f"(`rheodem bench scaling`, in the same rounds: what the second core gives at best now)")
print(f"rheodem 2 threads / 1 thread: {r1/r2:.2f}")
print(f"rheodem/yade-j1 speedup: 1 thread {y1/r1:.2f}, 2 threads {y1/r2:.2f}")
PY
