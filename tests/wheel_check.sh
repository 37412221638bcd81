#!/usr/bin/env bash
# `make wheel-check`: nmsgen as a user gets it. Builds the wheel from a copy of the source tree,
# installs it into a fresh virtual environment outside the repository and, from a directory
# outside the repository, compiles a bundled model through the Python API, runs
# `nmsgen generate` on every bundled spec (under another hash seed; the output must be
# byte-identical to generated/) and `nmsgen reproduce zajac-gordon`. Any failure (a missing template or spec, a module loaded from
# the source tree instead of the wheel) exits non-zero.
#
# Usage: tests/wheel_check.sh [SOURCE_DIRECTORY]   (default: this repository; PYTHON picks the
# interpreter for the virtual environment, default python3)
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
SOURCE="$(cd "${1:-$ROOT}" && pwd)"
PYTHON="${PYTHON:-python3}"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/nmsgen-wheel-check.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT

step() { printf '\n== wheel-check: %s\n' "$*"; }

# Build from a clean copy: an in-tree build would reuse stale files from build/ and hide a file
# the packaging forgets.
step "copy the source tree"
mkdir "$WORK/source"
tar -C "$SOURCE" -c --exclude=.git --exclude='.venv*' --exclude=build --exclude=out \
    --exclude='*.egg-info' --exclude=.nmsgen-cache --exclude=__pycache__ --exclude='*.log' . \
    | tar -C "$WORK/source" -x
cp -R "$SOURCE/generated" "$WORK/expected"

step "fresh virtual environment in $WORK/venv"
"$PYTHON" -m venv "$WORK/venv"
VENV_PYTHON="$WORK/venv/bin/python"
"$VENV_PYTHON" -m pip install --quiet --upgrade pip

step "build the wheel"
"$VENV_PYTHON" -m pip wheel --quiet --no-deps --wheel-dir "$WORK/dist" "$WORK/source"
WHEEL="$(ls "$WORK"/dist/nmsgen-*.whl)"
echo "$WHEEL"

step "install the wheel"
"$VENV_PYTHON" -m pip install --quiet "$WHEEL"
rm -rf "$WORK/source"  # nothing may come from the source tree from here on

mkdir "$WORK/run"
cd "$WORK/run"

step "Python API: compile and evaluate a bundled model"
"$VENV_PYTHON" - "$WORK/venv" <<'EOF'
import sys
from pathlib import Path

import numpy as np

import nmsgen
from nmsgen.models import bundled_spec

venv = Path(sys.argv[1]).resolve()
package = Path(nmsgen.__file__).resolve()
if venv not in package.parents:
    sys.exit(f"nmsgen imported from {package}, not from the wheel in {venv}")
model = nmsgen.build(bundled_spec("chapter_arm"))
x0 = np.array(model.initial_state)
rates = np.asarray(model.forward_dynamics(x0, np.zeros(len(model.inputs)))).ravel()
if rates.shape != x0.shape or not np.all(np.isfinite(rates)):
    sys.exit(f"forward dynamics at the initial state: {rates}")
print(f"chapter_arm compiled from {package.parent}: {model.n_states} states, finite dynamics")
EOF

step "the OpenSim side of compare-opensim is in the wheel (run by path, never imported)"
"$VENV_PYTHON" -c 'from importlib import resources
script = resources.files("nmsgen.comparison").joinpath("opensim_scripts", "opensim_side.py")
assert script.is_file(), script
print(script)'

step "nmsgen generate, every bundled spec"
SPECS="$("$VENV_PYTHON" -c 'from nmsgen.models import bundled_names, bundled_spec
print("\n".join(str(bundled_spec(name)) for name in bundled_names()))')"
for spec in $SPECS; do
    PYTHONHASHSEED=12345 "$WORK/venv/bin/nmsgen" generate "$spec" -o generated
done
test -s generated/chapter_arm.py
test -s generated/.nmsgen-manifest.json   # nmsgen records what it wrote (not under git)
diff -r -x .nmsgen-manifest.json generated "$WORK/expected"
echo "generated/ is byte-identical to the source tree's generated/"

step "nmsgen reproduce zajac-gordon"
"$WORK/venv/bin/nmsgen" reproduce zajac-gordon -o zajac-gordon > reproduce.log
test -s zajac-gordon/zajac_gordon.md
ls zajac-gordon/*.png zajac-gordon/*.svg > /dev/null
tail -n 1 reproduce.log

step "passed"
