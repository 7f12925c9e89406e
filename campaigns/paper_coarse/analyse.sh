#!/usr/bin/env bash
# The paper's analysis on the campaign's committed points, from any clone:
#
#   bash campaigns/paper_coarse/analyse.sh
#
# 1. `rheodem collect` on each part folder that has points (N = 1000's finite_size among them) (flowcurves.csv, costs.csv rebuilt
#    from the committed summary.json files alone);
# 2. analysis/flowcurves.csv: both parts' state points in one file (φ, then γ̇*);
# 3. the fits: `fit scaling --scan` (Eq. (5), jackknife errors, χ²/DOF against γ̇*_max),
#    `fit exponents` (the rate-exponent map), `fit sgr` with φc(0) from the scaling fit and its
#    prediction; each as JSON (or, where the data cannot carry the fit yet, the one-line reason
#    in NAME.error.txt);
# 4. the figures (PNG; `--format svg` on the same commands for vector ones): viscosities (Fig. 1), friction (Fig. 2), scaling collapse
#    (Figs. 3-4), exponent maps (Fig. 5), SGR collapse and prediction;
# 5. analysis/leapfrog_steps.csv: per point, the steps YADE's leapfrog (rheodem's default
#    integrator, bit for bit YADE's) would take for its shear (`rheodem prepare`, nothing run),
#    for the cost table;
# 6. docs/reproducing-the-paper.md, written from all of the above by report.py.
#
# Commit analysis/ and the page together: tests/paper_campaign.rs checks that the committed
# fits are what `rheodem fit` gives on the committed points and that the page shows them.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --locked -q
bin=target/release/rheodem
camp=campaigns/paper_coarse
out=$camp/analysis
mkdir -p "$out"
rm -f "$out"/*.error.txt

# The N = 250 parts go into the analysis; the N = 1000 check (finite_size) is compared with
# them point by point on the page.
parts=()
for part in high_rate low_rate finite_size; do
  dir=$camp/${part}_points
  if compgen -G "$dir/*/summary.json" > /dev/null; then
    "$bin" collect "$dir" > /dev/null
    [ "$part" = finite_size ] || parts+=("$dir")
  fi
done
[ ${#parts[@]} -gt 0 ] || { echo "analyse.sh: no point of the campaign is done yet" >&2; exit 1; }

# One flow-curve file: the header once, then every part's rows, sorted by φ then γ̇*.
python3 - "$out/flowcurves.csv" "${parts[@]/%//flowcurves.csv}" <<'EOF'
import csv, sys
out, files = sys.argv[1], sys.argv[2:]
header, rows = None, []
for f in files:
    with open(f, newline="") as fh:
        r = csv.reader(fh)
        h = next(r)
        if header is None:
            header = h
        elif h != header:
            sys.exit(f"analyse.sh: {f} has other columns than {files[0]}")
        rows += list(r)
rows.sort(key=lambda row: (float(row[0]), float(row[1])))
with open(out, "w", newline="") as fh:
    w = csv.writer(fh, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
EOF
fc=$out/flowcurves.csv

# A fit or figure the data cannot carry yet leaves its reason (NAME.error.txt), not a stale
# result. `fit NAME.json cmd...` keeps the command's standard output as NAME.json; `draw NAME
# cmd...` discards it (the figure files are the result).
fit() {
  local name=$1; shift
  local err
  if ! err=$("$@" 2>&1 > "$out/$name.tmp"); then
    rm -f "$out/$name.tmp"
    failed "$name" "$err"
    return 1
  fi
  mv "$out/$name.tmp" "$out/$name"
}
draw() {
  local name=$1; shift
  local err
  if ! err=$("$@" 2>&1 > /dev/null); then
    failed "$name" "$err"
    return 1
  fi
}
failed() {
  echo "$2" | tail -1 | sed 's/^error: //' > "$out/$1.error.txt"
  echo "analyse.sh: $1: $(cat "$out/$1.error.txt")"
}

rm -f "$out"/scaling.json "$out"/exponents.json "$out"/sgr.json "$out"/sgr_prediction.csv \
  "$out"/exponents_map.csv "$out"/fig*.png "$out"/fig*.svg
fit scaling.json "$bin" fit scaling "$fc" --scan --json || true
fit exponents.json "$bin" fit exponents "$fc" --json -o "$out/exponents_map.csv" || true
if [ ! -f "$out/scaling.json" ]; then
  failed sgr.json "the SGR fit takes φc(0) from the scaling fit, which the points cannot carry yet"
  failed fig3_collapse "it takes its exponents from the scaling fit"
else
  fit sgr.json "$bin" fit sgr "$fc" --scaling "$out/scaling.json" \
    --predict "$out/sgr_prediction.csv" --json || true
fi
phi_c=0.6404
phi_c_source="paper's"
# The fit's phi_c only once it is determined (jackknife error below 0.01): on part of the
# points the fit converges with phi_c uncertain by 0.06-0.2, and a line drawn there
# would read as a result.
if [ -f "$out/scaling.json" ]; then
  read -r fit_phi_c fit_err < <(python3 -c "import json; d = json.load(open('$out/scaling.json')); print(f\"{d['phi_c']:.4f} {d.get('phi_c_err', float('inf')):.2g}\")")
  if python3 -c "import sys; sys.exit(0 if float('$fit_err') < 0.01 else 1)"; then
    phi_c=$fit_phi_c
    phi_c_source="scaling fit"
  else
    phi_c_source="paper's"
  fi
fi
draw fig1_viscosity "$bin" plot viscosity "$fc" -o "$out/fig1_viscosity" --format png --phi-c "$phi_c" --phi-c-source "$phi_c_source" || true
draw fig2_friction "$bin" plot friction "$fc" -o "$out/fig2_friction" --format png --phi-c "$phi_c" --phi-c-source "$phi_c_source" || true
if [ -f "$out/scaling.json" ]; then
  draw fig3_collapse "$bin" plot collapse "$fc" -o "$out/fig3_collapse" --format png \
    --scaling "$out/scaling.json" --title "rheodem, N = 250: the coarse set" || true
fi
draw fig5_exponents "$bin" plot exponents "$fc" -o "$out/fig5_exponents" --format png --phi-c "$phi_c" || true
if [ -f "$out/sgr.json" ]; then
  draw fig6_sgr_collapse "$bin" plot sgr-collapse "$fc" -o "$out/fig6_sgr_collapse" --format png \
    --sgr "$out/sgr.json" || true
  draw fig7_sgr_predict "$bin" plot sgr-predict "$fc" -o "$out/fig7_sgr_predict" --format png \
    --sgr "$out/sgr.json" || true
fi

# The leapfrog's shear steps per point: the same suspension with YADE's integrator, prepared.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "phi,gdot_star,leapfrog_dt,leapfrog_shear_steps" > "$out/leapfrog_steps.csv"
for dir in "${parts[@]}"; do
  for s in "$dir"/*/suspension.toml; do
    sed 's/^integrator = .*/integrator = "leapfrog"/' "$s" > "$tmp/s.toml"
    "$bin" prepare -o "$tmp/p" "$tmp/s.toml" > /dev/null
    python3 - "$s" "$tmp/p/derived.toml" >> "$out/leapfrog_steps.csv" <<'EOF'
import sys, tomllib
s = tomllib.load(open(sys.argv[1], "rb"))["suspension"]
d = open(sys.argv[2]).read().splitlines()
val = lambda k: next(l.split("=", 1)[1].strip() for l in d if l.startswith(k + " ="))
print(f"{s['phi']},{s['gdot_star']},{val('dt')},{val('steps')}")
EOF
  done
done
python3 - "$out/leapfrog_steps.csv" <<'EOF'
import sys
f = sys.argv[1]
head, *rows = open(f).read().splitlines()
rows.sort(key=lambda r: tuple(float(x) for x in r.split(",")[:2]))
open(f, "w").write("\n".join([head] + rows) + "\n")
EOF

python3 "$camp/report.py"
echo "analyse.sh: wrote $out/ and docs/reproducing-the-paper.md"
