#!/usr/bin/env bash
# The MPI tests (docs/mpi.md): `dem2d-mpi` under mpirun on 1, 2, 3 and 4 ranks (3 and 4
# oversubscribed on a 2-core machine) must print the state hash of the same steps run serially
# (`--serial`), bit for bit, on the paper's collapse cut to 1 s, the settling bed of 1e5 discs
# and the cascade (an inlet inserting discs: sources) cut to 2 s, the chute (periodic along x)
# cut to 0.025 s, the Lees–Edwards shear benchmark of 1e4 discs for 3000 steps (81 builds) and
# the bed pressed by a servo lid cut to 0.2 s (on 2 and 3 ranks); and the collapse checkpointed on 3 ranks and
# resumed on 2 must end as the straight run.
#
#   bash scripts/mpi_test.sh [BIN]     (BIN: a dem2d-mpi built with --features mpi;
#                                       default target/release/dem2d-mpi)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/dem2d-mpi}
[ -x "$bin" ] || { echo "$bin not found: cargo build --release -p dem2d-mpi --features mpi" >&2; exit 1; }
command -v mpirun >/dev/null || { echo "mpirun not found: apt-get install openmpi-bin libopenmpi-dev" >&2; exit 1; }
mpirun=(mpirun --oversubscribe)
[ "$(id -u)" = 0 ] && mpirun+=(--allow-run-as-root)
failed=0
check() {
    local name=$1; shift
    local ref got np
    ref=$("$bin" "$@" --serial | grep '^state-hash:')
    echo "$name: serial $ref"
    for np in ${NPS:-1 2 3 4}; do
        got=$("${mpirun[@]}" -np "$np" "$bin" "$@" | grep '^state-hash:' || true)
        if [ "$got" = "$ref" ]; then
            echo "$name: -np $np $got"
        else
            echo "$name: -np $np gave '${got:-no hash}', serial '$ref'" >&2
            failed=1
        fi
    done
}
check "collapse to 1 s" run scenarios/collapse.toml --set time.end=1
check "settling bed 1e5" bench --case settling --particles 100000
check "cascade to 2 s" run scenarios/cascade.toml --set time.end=2
check "chute (periodic x) to 0.025 s" run scenarios/chute.toml --set time.end=0.025
check "Lees-Edwards shear 1e4, 3000 steps" bench --case shear --particles 10000 --steps 3000
# The lid meets the bed at 0.16 s; on 2 and 3 ranks only (25 000 steps: -np 4 takes long here).
NPS="2 3" check "servo lid to 0.2 s" run scenarios/press.toml --set time.end=0.2
# Checkpointed on 3 ranks at 0.5 s, resumed from the file on 2 ranks to 1 s: the straight run.
ckpt=$(mktemp -d)
"${mpirun[@]}" -np 3 "$bin" run scenarios/collapse.toml --set time.end=0.5 --checkpoint "$ckpt" >/dev/null
file=$(ls "$ckpt"/checkpoint_*.bin | head -n 1)
got=$("${mpirun[@]}" -np 2 "$bin" run scenarios/collapse.toml --set time.end=1 --from "$file" | grep '^state-hash:' || true)
ref=$("$bin" run scenarios/collapse.toml --set time.end=1 --serial | grep '^state-hash:')
rm -rf "$ckpt"
if [ "$got" = "$ref" ]; then
    echo "checkpoint on 3 ranks, resumed on 2: $got"
else
    echo "checkpoint on 3 ranks, resumed on 2: '${got:-no hash}', straight '$ref'" >&2
    failed=1
fi
exit $failed
