#!/usr/bin/env bash
# The test command (README, .ci/run): formatting and clippy (warnings are errors), build, run
# every test (the Python front's pytest too, in a fresh virtual environment), build the API
# documentation (warnings are errors), check that deliberate faults fail the parity tests
# (ci/mutants.sh), then the live YADE cross-check. Any failing step fails the whole command.
#
# The live part installs Debian's yade when it is missing (apt-get; root or sudo), regenerates
# every pair case with YADE into a scratch directory, runs the parity test against those fresh
# outputs, and checks that the live YADE outputs still equal the committed references bit for
# bit (a changed yade package would show here first). RHEODEM_SKIP_YADE=1 skips the live part.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)

cargo fmt --all -- --check
cargo build --release --locked
cargo clippy --release --locked --all-targets -- -D warnings
# A real VTK reader for tests/vtk.rs: meshio from PyPI, in a virtual environment of its own.
vtk_env="$PWD/target/vtk-reader"
if ! "$vtk_env/bin/python" -c "import meshio" 2>/dev/null; then
  python3 -m venv "$vtk_env"
  "$vtk_env/bin/pip" install -q meshio
fi
export RHEODEM_PYTHON="$vtk_env/bin/python"
# Tests that run YADE themselves (tests/yade_export.rs) wait for the live part below.
RHEODEM_LIVE_YADE_TESTS=0 cargo test --release --locked
# The Python front (python/, its own Cargo package): formatting and clippy, then built by maturin
# and tested with pytest in a fresh virtual environment. It shares target/ with the main crate.
echo "== Python front"
py_cargo=(env CARGO_TARGET_DIR="$PWD/target")
cargo fmt --manifest-path python/Cargo.toml -- --check
"${py_cargo[@]}" cargo clippy --release --locked --manifest-path python/Cargo.toml -- -D warnings
py_env="$PWD/target/py-env"
rm -rf "$py_env" target/wheels
python3 -m venv "$py_env"
"$py_env/bin/pip" install -q maturin numpy pytest
"${py_cargo[@]}" "$py_env/bin/maturin" build --release --locked -q -m python/Cargo.toml -o target/wheels \
  --interpreter "$py_env/bin/python"
"$py_env/bin/pip" install -q target/wheels/rheodem-*.whl
RHEODEM_BIN="$PWD/target/release/rheodem" "$py_env/bin/python" -m pytest -q python/tests
# The API documentation builds without a warning (a unit in brackets reads as a broken link).
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --locked -q
# The parity tests fail on deliberate faults (src/mutants.rs), and pass without one.
echo "== deliberate faults must fail the parity tests"
bash ci/mutants.sh

if [ "${RHEODEM_SKIP_YADE:-0}" = 1 ]; then
  echo "live YADE cross-check skipped (RHEODEM_SKIP_YADE=1)"
  exit 0
fi
if ! command -v yade >/dev/null 2>&1; then
  sudo=""; [ "$(id -u)" = 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq yade >/dev/null
fi
yade --version | head -n1

live=$(mktemp -d)
trap 'rm -rf "$live"' EXIT
echo "== live YADE: regenerating every pair case into $live"
ci/regen_references.sh "$live" | awk '{print} $1!="ok"{bad=1} END{exit bad}'
echo "== parity of rheodem with the live YADE outputs"
RHEODEM_PAIR_REFERENCE_DIR="$live" cargo test --release --locked --test pair_references
echo "== live YADE outputs against the committed references"
drift=0
for ref in reference/pair/*.yade.csv; do
  name=$(basename "$ref")
  if ! ./target/release/rheodem compare "$ref" "$live/$name" --rtol 0 >/dev/null; then
    echo "drift: $name differs from the committed reference"
    drift=1
  fi
done
[ $drift = 0 ] && echo "live YADE reproduces every committed pair reference bit for bit"

echo "== live YADE: run.py's stderr counting survives YADE logging under the interpreter lock"
python3 ci/yade_guard.py --timeout 120 --max-lines 10000 --stdout "$live/stderr_pump_check.out" -- \
  yade -n -x ci/stderr_pump_check.py >/dev/null 2>&1 || { cat "$live/stderr_pump_check.out"; echo "stderr_pump_check failed (a hang shows as exit 124)"; exit 1; }
grep "^stderr_pump_check:" "$live/stderr_pump_check.out"

echo "== live YADE: the two smallest many-body scenes, an aperiodic one and one with three materials"
small=(pair_boundary_shear chain3_shear open2_sediment_smooth r64_phi062_materials3_shear_compress)
ci/regen_small.sh "$live/small" "${small[@]/#/reference/small/}"
for s in "${small[@]}"; do
  RHEODEM_SMALL_REFERENCE_DIR="$live/small" cargo test --release --locked --test small_references -- "small::$s"
  if ! ./target/release/rheodem compare "reference/small/$s/yade/timeseries.csv" "$live/small/$s/yade/timeseries.csv" --rtol 0 >/dev/null; then
    echo "drift: reference/small/$s differs from live YADE"
    drift=1
  fi
done
echo "== live YADE: yade_scripts/export.py on YADE's lubrication examples, bad input, ScGeom6D"
cargo test --release --locked --test yade_export
echo "== live YADE: the protocol parity point"
for d in reference/protocol/*/; do
  name=$(basename "$d")
  mkdir -p "$live/protocol/$name"
  python3 ci/yade_guard.py --timeout 900 --log "$live/protocol/$name/yade.log" -- \
    yade -n -x yade_scripts/rheology.py "$d/derived.toml" "$live/protocol/$name/yade" >/dev/null
done
RHEODEM_PROTOCOL_REFERENCE_DIR="$live/protocol" cargo test --release --locked --test protocol_reference
echo "ci/test.sh: $(( $(date +%s) - start )) s"
exit $drift
