#!/usr/bin/env bash
# Start (or resume) mutation testing of one navzoo package in the background, at the lowest priority:
#   experiments/mutation/run.sh core            # log: mutants/core.log; pid: mutants/core.pid
#   experiments/mutation/run.sh core --wait     # the same in the foreground
# Packages: core, nav2d, estimators, wrappers (at most two at once, one per core, and never the same
# package twice: a start refuses otherwise).
# Resuming = running it again: mutants that already have a verdict are not re-run.
# When it ends, the summary (experiments/mutation/<package>.json, SCORES.md) is written.
set -euo pipefail
cd "$(dirname "$0")/../.."
pkg=${1:?usage: run.sh <core|nav2d|estimators|wrappers> [--wait]}
PY=${PY:-.venv/bin/python}
CHILDREN=${MUTMUT_CHILDREN:-1}
mkdir -p mutants
running=0
for pidfile in mutants/*.pid; do
  [ -e "$pidfile" ] || continue
  if kill -0 "$(cat "$pidfile")" 2>/dev/null; then
    running=$((running + 1))
    if [ "$pidfile" = "mutants/$pkg.pid" ] || [ "$running" -ge 2 ]; then
      echo "a mutation run is already going: $pidfile (pid $(cat "$pidfile")); at most two, one per package" >&2
      exit 1
    fi
  fi
done
job="$PY experiments/mutation/mutate.py $pkg run --max-children $CHILDREN; $PY experiments/mutation/mutate.py $pkg summary"
# one thread per torch / BLAS: a multi-threaded torch hangs in mutmut's forked workers, and the hang
# would be scored as a timeout (a kill)
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
if [ "${2:-}" = "--wait" ]; then
  nice -n 19 bash -c "$job"
else
  # its own process group: `kill -- -$(cat mutants/<package>.pid)` stops mutmut and its workers
  setsid nohup nice -n 19 bash -c "$job" > "mutants/$pkg.log" 2>&1 &
  echo $! > "mutants/$pkg.pid"
  echo "started $pkg: pid $(cat "mutants/$pkg.pid"), log mutants/$pkg.log"
fi
