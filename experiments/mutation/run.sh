#!/usr/bin/env bash
# Start (or resume) mutation testing of one navzoo package in the background, at the lowest priority:
#   experiments/mutation/run.sh core            # log: mutants/core.log; pid: mutants/core.pid
#   experiments/mutation/run.sh core --wait     # the same in the foreground
# Packages: core, nav2d, estimators, wrappers (one at a time: a second start refuses while one runs).
# Resuming = running it again: mutants that already have a verdict are not re-run.
# When it ends, the summary (experiments/mutation/<package>.json, SCORES.md) is written.
set -euo pipefail
cd "$(dirname "$0")/../.."
pkg=${1:?usage: run.sh <core|nav2d|estimators|wrappers> [--wait]}
PY=${PY:-.venv/bin/python}
CHILDREN=${MUTMUT_CHILDREN:-1}
mkdir -p mutants
for pidfile in mutants/*.pid; do
  [ -e "$pidfile" ] || continue
  if kill -0 "$(cat "$pidfile")" 2>/dev/null; then
    echo "a mutation run is already going: $pidfile (pid $(cat "$pidfile")); one package at a time" >&2
    exit 1
  fi
done
job="$PY experiments/mutation/mutate.py $pkg run --max-children $CHILDREN; $PY experiments/mutation/mutate.py $pkg summary"
if [ "${2:-}" = "--wait" ]; then
  nice -n 19 bash -c "$job"
else
  nohup nice -n 19 bash -c "$job" > "mutants/$pkg.log" 2>&1 &
  echo $! > "mutants/$pkg.pid"
  echo "started $pkg: pid $(cat "mutants/$pkg.pid"), log mutants/$pkg.log"
fi
