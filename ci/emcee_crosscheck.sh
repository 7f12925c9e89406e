#!/usr/bin/env bash
# Recompute ci/data/emcee_crosscheck.json (or OUT) with emcee and pyblock in a throw-away venv.
#
#   bash ci/emcee_crosscheck.sh [OUT.json]
#
# Needs python3 with venv and PyPI (pandas only because pyblock imports it on load). Versions are pinned so that a rerun reproduces the committed
# file; git diff afterwards shows any change.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${RHEODEM_STATS_VENV:-/tmp/rheodem-stats-venv}
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
fi
"$venv/bin/pip" install -q emcee==3.1.6 numpy==2.4.6 pyblock==0.6 pandas==3.1.2
"$venv/bin/python" ci/emcee_crosscheck.py "$@"
