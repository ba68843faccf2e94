#!/usr/bin/env bash
# Run some tests against one mutant (does a new test kill it?), without a mutmut run:
#   experiments/mutation/probe.sh estimators navzoo.estimators.attitude.ekf.x__cov3__mutmut_7 tests/estimators/test_x.py
# exit 0: the tests pass with the mutant (it survives them); non-zero: killed. Leave the mutant name
# empty ('') to run the tests against the unmutated copy. Safe beside a running run.sh of the package:
# it reads mutants/<package>/navzoo (mutmut's trampolined copy) and writes nothing there.
set -euo pipefail
cd "$(dirname "$0")/../.."
pkg=${1:?usage: probe.sh <package> <mutant name> <pytest args...>}
mutant=${2?usage: probe.sh <package> <mutant name> <pytest args...>}
shift 2
[ -d "mutants/$pkg/navzoo" ] || { echo "no mutants/$pkg/navzoo: run experiments/mutation/run.sh $pkg first" >&2; exit 2; }
shim="mutants/$pkg.probe"
mkdir -p "$shim"
ln -sfn "../$pkg/navzoo" "$shim/navzoo"
# pytest's entry script (not python -m pytest, which puts the checkout first on sys.path) and
# --import-mode=append, so that the shim's navzoo shadows the checkout's
MUTANT_UNDER_TEST="$mutant" PYTHONPATH="$PWD/$shim" OMP_NUM_THREADS=1 \
  .venv/bin/pytest -q -x -p no:randomly -p no:cacheprovider --import-mode=append "$@"
