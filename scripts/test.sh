#!/usr/bin/env bash
# The tests of dem2d, Rust and Python together (what CI runs, after fmt and clippy):
#   1. cargo test --workspace (needs only Rust);
#   2. a virtual environment (.venv, or $DEM2D_VENV) with maturin, pytest and numpy from PyPI;
#   3. the Python module built into it (maturin develop, profile `ci`: optimised, quick to
#      compile), linted (clippy -D warnings), and its tests (pytest crates/python/tests) run
#      against the `dem2d` binary of step 1;
#   4. where Open MPI is installed (`mpirun` on the PATH; Debian: openmpi-bin libopenmpi-dev
#      libclang-dev, which .ci/run installs), `dem2d-mpi` and `dem2d` built with `--features
#      mpi` and scripts/mpi_test.sh run under mpirun on 1–4 ranks (docs/mpi.md); skipped with a
#      note otherwise, or with DEM2D_MPI_TESTS=0.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

echo "== cargo test --workspace"
cargo test --workspace

echo "== Python environment"
venv=${DEM2D_VENV:-$root/.venv}
python=${PYTHON:-python3}
command -v "$python" >/dev/null || { echo "$python is required for the Python tests" >&2; exit 1; }
[ -x "$venv/bin/python" ] || "$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check "maturin>=1.5,<2" pytest numpy

echo "== build the Python module (maturin develop --profile ci)"
VIRTUAL_ENV=$venv PATH="$venv/bin:$PATH" CARGO_TARGET_DIR=$root/target \
    maturin develop --quiet --manifest-path crates/python/Cargo.toml --profile ci

echo "== cargo clippy of the Python module (outside the workspace, needs the interpreter)"
PYO3_PYTHON=$venv/bin/python CARGO_TARGET_DIR=$root/target \
    cargo clippy --quiet --manifest-path crates/python/Cargo.toml --profile ci -- -D warnings

echo "== pytest crates/python/tests"
DEM2D_BIN=$root/target/debug/dem2d "$venv/bin/python" -m pytest -q crates/python/tests

if [ "${DEM2D_MPI_TESTS:-1}" = 0 ]; then
    echo "== MPI tests skipped (DEM2D_MPI_TESTS=0)"
elif command -v mpirun >/dev/null; then
    echo "== MPI tests: dem2d-mpi and dem2d run under mpirun on 1-4 ranks (docs/mpi.md)"
    # The test profile (optimised): its dependencies were built by step 1. (This replaces
    # target/debug/dem2d, which the steps above used, by its build with the feature.)
    cargo build --profile test -p dem2d-mpi -p dem2d-cli --features dem2d-mpi/mpi,dem2d-cli/mpi
    bash scripts/mpi_test.sh target/debug/dem2d-mpi target/debug/dem2d
else
    echo "== MPI tests skipped: mpirun not found (apt-get install openmpi-bin libopenmpi-dev libclang-dev)"
fi
